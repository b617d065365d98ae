// SPDX-License-Identifier: BSD-3-Clause
// Allocator nodelet: command/wrench (base_link) -> command/actuators + wrench_applied, same stamp.
#include <diagnostic_updater/diagnostic_updater.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>
#include <mutex>

#include "omav_inspection/allocation/actuator_predictor.h"
#include "omav_inspection/allocation/allocator.h"
#include "omav_inspection/common/yaml_reader.h"
#include "param_loader.h"
#include "ros_conversions.h"

namespace omav_inspection {

class AllocatorNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    diagnostics_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());
    diagnostics_->setHardwareID("allocator");
    diagnostics_->add("allocation", this, &AllocatorNodelet::diagnose);
    // Updater::update() throttles itself to ~diagnostic_period; this timer only gives it the chance.
    diagnostics_timer_ =
        nh.createTimer(ros::Duration(0.05), [this](const ros::TimerEvent&) { diagnostics_->update(); });
    try {
      loadParams(pnh);
    } catch (const std::exception& e) {
      NODELET_FATAL("allocator: refusing to start: %s", e.what());
      refused_ = true;
      return;  // inert: no publishers, so nothing reaches the actuators
    }
    actuators_pub_ = nh.advertise<Actuators>("command/actuators", 100);
    applied_pub_ = nh.advertise<geometry_msgs::WrenchStamped>("wrench_applied", 100);
    achieved_pub_ = pnh.advertise<geometry_msgs::WrenchStamped>("achieved", 1);
    wrench_sub_ =
        nh.subscribe("command/wrench", 1, &AllocatorNodelet::onWrench, this, ros::TransportHints().tcpNoDelay());
    initialized_ = true;
    NODELET_INFO("allocator: ready, arm pitch %.1f deg, group thrust %.2f..%.2f N",
                 vehicle_.tool_pitch_rad * 180.0 / M_PI, vehicle_.groupThrustMin_n(), vehicle_.groupThrustMax_n());
  }

  // ~vehicle_config, ~arm_pitch_deg (optional), ~controller_config (its `allocator` section).
  void loadParams(ros::NodeHandle& pnh) {
    ParamLoader params(pnh);
    const std::string config = params.required<std::string>("controller_config", "path to controller.yaml");
    for (const char* key : {"hold_force_n", "nominal_dt_s", "max_dt_s"})
      params.moved(key, std::string("it is allocator.") + key + " of controller_config");
    params.moved("frame_id", "commands are in base_link");
    vehicle_ = loadVehicle(params);
    params_ = allocatorParamsFromYaml(loadYamlFile(config, "controller config"), config);
    allocator_ = std::make_unique<Allocator>(vehicle_, params_);
    predictor_ = std::make_unique<ActuatorPredictor>(vehicle_);
    forward_ = std::make_unique<ForwardModel>(vehicle_);
    resetState();
  }

  void resetState() {
    allocator_->reset();
    ActuatorState idle;
    idle.rotor_speed_rad_s.setConstant(vehicle_.rotor_speed_min_rad_s);
    predictor_->reset(idle);
    last_stamp_ = ros::Time(0);
    last_actuators_.reset();
    last_applied_.reset();
  }

  void onWrench(const geometry_msgs::WrenchStamped::ConstPtr& msg) {
    if (!initialized_) return;
    const Wrench wrench_B = toWrench(msg->wrench);
    std::lock_guard<std::mutex> lock(mutex_);
    if (!wrench_B.allFinite()) {
      ++dropped_nonfinite_;
      NODELET_WARN_THROTTLE(1.0, "allocator: dropped a non-finite wrench (%lu so far)", dropped_nonfinite_);
      return;
    }
    if (msg->header.frame_id != kBodyFrame) {
      ++dropped_frame_;
      NODELET_WARN_THROTTLE(1.0, "allocator: dropped a wrench in frame '%s' (expected '%s')",
                            msg->header.frame_id.c_str(), kBodyFrame);
      return;
    }
    if (!last_stamp_.isZero() && msg->header.stamp == last_stamp_ && last_actuators_) {
      // The same sample again (plant start-up repeats its first one): repeat the answer, allocate nothing.
      applied_pub_.publish(last_applied_);
      actuators_pub_.publish(last_actuators_);
      return;
    }
    double dt = params_.nominal_dt_s;
    if (!last_stamp_.isZero()) {
      dt = (msg->header.stamp - last_stamp_).toSec();
      if (dt < 0.0) {  // time went backwards (bag loop, sim restart): start over, never integrate negative dt
        ++time_resets_;
        resetState();
        dt = params_.nominal_dt_s;
      } else if (dt > params_.max_dt_s) {
        dt = params_.max_dt_s;
      }
    }
    last_stamp_ = msg->header.stamp;

    const AllocationResult result = allocator_->allocate(wrench_B, dt);
    const ActuatorState& predicted = predictor_->step(result.command, dt);
    if (result.saturated()) ++saturated_;
    if (result.request_limited) ++limited_;
    last_force_scale_ = result.force_scale;
    last_torque_scale_ = result.torque_scale;

    auto actuators = boost::make_shared<Actuators>();
    actuators->header.stamp = msg->header.stamp;
    actuators->header.frame_id = kBodyFrame;
    toMsg(result.command, actuators.get());
    auto applied = boost::make_shared<geometry_msgs::WrenchStamped>();
    applied->header = actuators->header;
    applied->wrench = toMsg(forward_->wrench(predicted));
    // wrench_applied first: in lockstep the plant steps on command/actuators and its next odometry must not
    // overtake the wrench_applied the estimator integrates with.
    applied_pub_.publish(applied);
    actuators_pub_.publish(actuators);
    last_applied_ = applied;
    last_actuators_ = actuators;

    if (achieved_pub_.getNumSubscribers() > 0) {
      auto achieved = boost::make_shared<geometry_msgs::WrenchStamped>();
      achieved->header = actuators->header;
      achieved->wrench = toMsg(result.achieved_B);
      achieved_pub_.publish(achieved);
    }
    ++allocated_;
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!initialized_)
      if (refused_)
        stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "refused its parameters: inert (see the FATAL log)");
      else
        stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "starting: loading parameters");
    else if (dropped_nonfinite_ + dropped_frame_ > 0)
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "dropped bad wrench commands");
    else if (limited_ > 0)
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN,
                   "absurd wrench requests scaled back to the actuators' envelope");
    else if (last_force_scale_ < 1.0 || last_torque_scale_ < 1.0)
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "saturated: wrench desaturated");
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "ok");
    stat.add("allocated", allocated_);
    stat.add("dropped_nonfinite", dropped_nonfinite_);
    stat.add("dropped_frame", dropped_frame_);
    stat.add("saturated", saturated_);
    stat.add("request_limited", limited_);
    stat.add("time_resets", time_resets_);
    stat.add("last_force_scale", last_force_scale_);
    stat.add("last_torque_scale", last_torque_scale_);
  }

  bool initialized_ = false;
  bool refused_ = false;  // parameters refused at load: inert
  VehicleModel vehicle_;
  std::unique_ptr<Allocator> allocator_;
  std::unique_ptr<ActuatorPredictor> predictor_;
  std::unique_ptr<ForwardModel> forward_;
  std::unique_ptr<diagnostic_updater::Updater> diagnostics_;
  ros::Timer diagnostics_timer_;
  ros::Subscriber wrench_sub_;
  ros::Publisher actuators_pub_, applied_pub_, achieved_pub_;
  Allocator::Params params_;
  ros::Time last_stamp_;
  Actuators::ConstPtr last_actuators_;
  geometry_msgs::WrenchStamped::ConstPtr last_applied_;
  std::mutex mutex_;
  unsigned long allocated_ = 0, dropped_nonfinite_ = 0, dropped_frame_ = 0, saturated_ = 0, limited_ = 0,
                time_resets_ = 0;
  double last_force_scale_ = 1.0, last_torque_scale_ = 1.0;
};

}  // namespace omav_inspection

PLUGINLIB_EXPORT_CLASS(omav_inspection::AllocatorNodelet, nodelet::Nodelet)
