// SPDX-License-Identifier: BSD-3-Clause
// Allocator nodelet: command/wrench (base_link) -> command/actuators + wrench_applied, same stamp. The
// attitude of the odometry sample of the same stamp tells the desaturation where the weight is.
#include <diagnostic_updater/diagnostic_updater.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>

#include "diagnostics_timer.h"
#include "input_gate.h"
#include "omav_inspection/allocation/actuator_predictor.h"
#include "omav_inspection/allocation/allocator.h"
#include "omav_inspection/common/input_watchdog.h"
#include "omav_inspection/common/yaml_reader.h"
#include "param_loader.h"
#include "ros_conversions.h"
#include "stamped_ring.h"

namespace omav_inspection {

class AllocatorNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    pnh.setParam("wired", false);  // a restarted nodelet is not wired until it subscribes again
    diagnostics_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());
    diagnostics_->setHardwareID("allocator");
    diagnostics_->add("allocation", this, &AllocatorNodelet::diagnose);
    diagnostics_timer_ = createDiagnosticsTimer(nh, pnh, diagnostics_.get());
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
    initialized_ = true;
    // Queues of 10 samples (40 ms at 250 Hz): the chain never loses one of its own; a flood drops the
    // oldest (roscpp) and the stamp gaps count them (wrench_missed). Odometry last: the plant starts the
    // lockstep chain once every stage subscribes to it (plant_sim's min_odometry_subscribers).
    wrench_sub_ =
        nh.subscribe("command/wrench", 10, &AllocatorNodelet::onWrench, this, ros::TransportHints().tcpNoDelay());
    odometry_sub_ =
        nh.subscribe("odometry", 10, &AllocatorNodelet::onOdometry, this, ros::TransportHints().tcpNoDelay());
    markWired(pnh);
    NODELET_INFO("allocator: ready, arm pitch %.1f deg, group thrust %.2f..%.2f N",
                 vehicle_.tool_pitch_rad * 180.0 / M_PI, vehicle_.groupThrustMin_n(), vehicle_.groupThrustMax_n());
  }

  // ~vehicle_config, ~arm_pitch_deg (optional), ~controller_config (its `allocator` section), ~start_in_flight
  // (optional, default false: the vehicle starts on the ground with its rotors at idle; true: the stack is
  // engaged with the vehicle already hovering, as a pilot placed it, so the actuator predictor starts from the
  // model's hover command instead of idle and reports no phantom wrench while the real rotors are at speed).
  void loadParams(ros::NodeHandle& pnh) {
    ParamLoader params(pnh);
    const std::string config = params.required<std::string>("controller_config", "path to controller.yaml");
    for (const char* key : {"hold_force_n", "nominal_dt_s", "max_dt_s"})
      params.moved(key, std::string("it is allocator.") + key + " of controller_config");
    params.moved("frame_id", "commands are in base_link");
    start_in_flight_ = params.optional("start_in_flight", false);
    vehicle_ = loadVehicle(params);
    const YAML::Node config_yaml = loadYamlFile(config, "controller config");
    params_ = allocatorParamsFromYaml(config_yaml, config);
    watchdog_ = std::make_unique<InputWatchdog>("wrench",
                                                inputWatchdogParamsFromYaml(config_yaml, InputKind::kCommand, config));
    allocator_ = std::make_unique<Allocator>(vehicle_, params_);
    predictor_ = std::make_unique<ActuatorPredictor>(vehicle_);
    forward_ = std::make_unique<ForwardModel>(vehicle_);
    resetState();
  }

  void resetState() {
    allocator_->reset();
    ActuatorState start;  // idle, tilts at 0
    start.rotor_speed_rad_s.setConstant(vehicle_.rotor_speed_min_rad_s);
    if (start_in_flight_)  // the model's open-loop hover: every rotor at sqrt(m g / (12 k_f)), tilts 0
      start.rotor_speed_rad_s.setConstant(std::clamp(
          std::sqrt(vehicle_.mass_kg * vehicle_.gravity_m_s2 / (kNumRotors * vehicle_.thrust_coefficient_n_s2)),
          vehicle_.rotor_speed_min_rad_s, vehicle_.rotor_speed_max_rad_s));
    predictor_->reset(start);
    last_stamp_ = ros::Time(0);
    attitudes_.clear();
  }

  // The attitude only, for the desaturation's weight direction: world z in base_link, by stamp.
  void onOdometry(const nav_msgs::Odometry::ConstPtr& msg) {
    if (!initialized_) return;
    OdometryState odometry;
    if (!fromMsg(*msg, &odometry)) return;  // the estimator and the controller count bad odometry
    std::lock_guard<std::mutex> lock(mutex_);
    attitudes_.push(msg->header.stamp, odometry.q_WB.conjugate() * Vector3::UnitZ());
  }

  // The attitude of the sample stamped `stamp`, else the newest older one (a failsafe command), else level.
  Vector3 upFor(const ros::Time& stamp) {
    const auto* best = attitudes_.newestUpTo(stamp, /*strict=*/false);
    if (best == nullptr || best->stamp != stamp) ++attitude_unmatched_;
    return best == nullptr ? Vector3::UnitZ() : best->value;
  }

  void onWrench(const geometry_msgs::WrenchStamped::ConstPtr& msg) {
    if (!initialized_) return;
    Wrench wrench_B;
    const MsgCheck check = checkedFromMsg(*msg, kBodyFrame, &wrench_B);
    std::lock_guard<std::mutex> lock(mutex_);
    bool new_timeline = false;
    const bool admitted = admit(*watchdog_, check, msg->header.stamp, &new_timeline);
    // A new timeline is started even if this sample is refused (the last of the old one, late).
    if (new_timeline) {  // the clock went back (bag loop, sim restart): start over, never integrate negative dt
      ++time_resets_;
      resetState();
    }
    if (!admitted) {
      NODELET_WARN_THROTTLE(1.0,
                            "allocator: dropped a wrench command (%lu so far): non-finite, not in %s, or "
                            "its stamp repeated, old, ahead of or behind the clock",
                            watchdog_->refused(), kBodyFrame);
      return;
    }
    double dt = params_.nominal_dt_s;
    if (!last_stamp_.isZero()) dt = std::min((msg->header.stamp - last_stamp_).toSec(), params_.max_dt_s);
    last_stamp_ = msg->header.stamp;

    const AllocationResult result = allocator_->allocate(wrench_B, dt, upFor(msg->header.stamp));
    const ActuatorState& predicted = predictor_->step(result.command, dt);
    if (result.saturated()) ++saturated_;
    if (result.request_limited) ++limited_;
    last_weight_scale_ = result.weight_scale;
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
    else if (watchdog_->refused() > 0)
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN,
                   "dropped wrench commands: non-finite, mis-framed, or stamps repeated, old or off the clock");
    else if (limited_ > 0)
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN,
                   "absurd wrench requests scaled back to the actuators' envelope");
    else if (last_weight_scale_ < 1.0 || last_force_scale_ < 1.0 || last_torque_scale_ < 1.0)
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "saturated: wrench desaturated (weight, torque, rest)");
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "ok");
    if (!initialized_) return;
    stat.add("allocated", allocated_);
    reportInput(*watchdog_, stat);
    stat.add("attitude_unmatched", attitude_unmatched_);
    stat.add("saturated", saturated_);
    stat.add("request_limited", limited_);
    stat.add("time_resets", time_resets_);
    stat.add("last_weight_scale", last_weight_scale_);
    stat.add("last_force_scale", last_force_scale_);
    stat.add("last_torque_scale", last_torque_scale_);
  }

  bool initialized_ = false;
  bool refused_ = false;  // parameters refused at load: inert
  VehicleModel vehicle_;
  std::unique_ptr<Allocator> allocator_;
  std::unique_ptr<ActuatorPredictor> predictor_;
  bool start_in_flight_ = false;
  std::unique_ptr<ForwardModel> forward_;
  std::unique_ptr<diagnostic_updater::Updater> diagnostics_;
  ros::Timer diagnostics_timer_;
  ros::Subscriber wrench_sub_, odometry_sub_;
  ros::Publisher actuators_pub_, applied_pub_, achieved_pub_;
  Allocator::Params params_;
  std::unique_ptr<InputWatchdog> watchdog_;  // command/wrench
  ros::Time last_stamp_;
  StampedRing<Vector3, 16> attitudes_;  // world z in base_link, by odometry stamp
  std::mutex mutex_;
  unsigned long allocated_ = 0, saturated_ = 0, limited_ = 0, time_resets_ = 0, attitude_unmatched_ = 0;
  double last_weight_scale_ = 1.0, last_force_scale_ = 1.0, last_torque_scale_ = 1.0;
};

}  // namespace omav_inspection

PLUGINLIB_EXPORT_CLASS(omav_inspection::AllocatorNodelet, nodelet::Nodelet)
