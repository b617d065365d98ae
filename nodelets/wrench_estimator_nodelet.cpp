// SPDX-License-Identifier: BSD-3-Clause
// Wrench estimator nodelet: odometry (sample k) + wrench_applied (sample k-1) -> wrench_estimate (stamp k).
#include <diagnostic_updater/diagnostic_updater.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <std_srvs/Trigger.h>

#include <array>
#include <memory>
#include <mutex>
#include <optional>

#include "omav_inspection/common/envelope.h"
#include "omav_inspection/common/yaml_reader.h"
#include "omav_inspection/estimation/wrench_estimator.h"
#include "param_loader.h"
#include "ros_conversions.h"

namespace omav_inspection {

class WrenchEstimatorNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    diagnostics_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());
    diagnostics_->setHardwareID("wrench_estimator");
    diagnostics_->add("wrench_estimator", this, &WrenchEstimatorNodelet::diagnose);
    diagnostics_timer_ =
        nh.createTimer(ros::Duration(0.05), [this](const ros::TimerEvent&) { diagnostics_->update(); });
    try {
      // ~vehicle_config, ~arm_pitch_deg (optional), ~controller_config (its `wrench_estimator` section).
      ParamLoader params(pnh);
      const std::string config = params.required<std::string>("controller_config", "path to controller.yaml");
      const VehicleModel vehicle = loadVehicle(params);
      const YAML::Node config_yaml = loadYamlFile(config, "controller config");
      estimator_ = std::make_unique<WrenchEstimator>(vehicle, wrenchEstimatorParamsFromYaml(config_yaml, config));
      estimator_->setEnvelope(envelopeFromYaml(config_yaml, config));
    } catch (const std::exception& e) {
      NODELET_FATAL("wrench_estimator: refusing to start: %s", e.what());
      refused_ = true;
      return;
    }
    estimate_pub_ = nh.advertise<geometry_msgs::WrenchStamped>("wrench_estimate", 100);
    applied_sub_ =
        nh.subscribe("wrench_applied", 4, &WrenchEstimatorNodelet::onApplied, this, ros::TransportHints().tcpNoDelay());
    odometry_sub_ =
        nh.subscribe("odometry", 4, &WrenchEstimatorNodelet::onOdometry, this, ros::TransportHints().tcpNoDelay());
    reset_srv_ = pnh.advertiseService("reset", &WrenchEstimatorNodelet::onReset, this);
    initialized_ = true;
  }

  void onApplied(const geometry_msgs::WrenchStamped::ConstPtr& msg) {
    if (!initialized_) return;
    const Wrench w = toWrench(msg->wrench);
    std::lock_guard<std::mutex> lock(mutex_);
    if (!w.allFinite() || msg->header.frame_id != kBodyFrame) {
      ++dropped_applied_;
      NODELET_WARN_THROTTLE(1.0, "wrench_estimator: dropped a non-finite or mis-framed wrench_applied");
      return;
    }
    applied_[applied_head_] = {msg->header.stamp, w};
    applied_head_ = (applied_head_ + 1) % applied_.size();
    if (held_ && msg->header.stamp == last_stamp_) {  // the wrench the held sample was waiting for
      const Held held = *held_;
      held_.reset();
      process(held.stamp, held.odometry);
    }
  }

  // The actuator wrench of the interval that ends at `stamp`: the one stamped with the previous odometry sample.
  bool appliedFor(const ros::Time& previous, Wrench* w) const {
    for (const auto& entry : applied_)
      if (entry.stamp == previous && !previous.isZero()) {
        *w = entry.wrench;
        return true;
      }
    return false;
  }

  void onOdometry(const nav_msgs::Odometry::ConstPtr& msg) {
    if (!initialized_) return;
    OdometryState odometry;
    const bool valid = fromMsg(*msg, &odometry);
    std::lock_guard<std::mutex> lock(mutex_);
    if (!valid) {
      ++dropped_odometry_;
      NODELET_WARN_THROTTLE(1.0, "wrench_estimator: dropped a non-finite or mis-framed odometry message");
      return;
    }
    if (msg->header.stamp == last_stamp_ && estimator_->initialized()) {
      // A re-published sample (the plant repeats its first one until the chain answers): answer it again,
      // unchanged, so a consumer that missed the first answer still gets it.
      publishEstimate(msg->header.stamp);
      return;
    }
    if (held_) {  // a newer sample came first: the held one's wrench_applied never will
      const Held held = *held_;
      held_.reset();
      process(held.stamp, held.odometry);
    }
    Wrench applied;
    if (msg->header.stamp > last_stamp_ && estimator_->initialized() && !appliedFor(last_stamp_, &applied)) {
      // The allocator publishes wrench_applied k before the plant can make odometry k+1, but the manager's
      // worker threads may deliver them in either order: hold this sample until wrench_applied k arrives (or
      // the next odometry shows it never will), so the estimate does not depend on thread timing.
      held_ = Held{msg->header.stamp, odometry};
      ++held_samples_;
      return;
    }
    process(msg->header.stamp, odometry);
  }

  // One sample through the observer, with the wrench_applied of the previous one (or a restart without it).
  void process(const ros::Time& stamp, const OdometryState& odometry) {
    if (stamp < last_stamp_) {  // bag loop / sim restart: start over
      estimator_->reset();
      ++time_resets_;
    }
    Wrench applied = Wrench::Zero();
    if (!appliedFor(last_stamp_, &applied) && estimator_->initialized()) {
      // No actuator prediction for the last interval (allocator silent): restart rather than integrate a guess.
      ++missing_applied_;
      estimator_->reset();
    }
    last_stamp_ = stamp;
    if (!estimator_->update(stamp.toSec(), odometry.q_WB, odometry.v_B, applied)) {
      ++dropped_odometry_;  // a twist or applied wrench outside the envelope (or a repeated stamp)
      NODELET_WARN_THROTTLE(1.0, "wrench_estimator: refused a sample outside the envelope (%lu dropped)",
                            dropped_odometry_);
      return;
    }
    publishEstimate(stamp);
  }

  void publishEstimate(const ros::Time& stamp) {
    auto out = boost::make_shared<geometry_msgs::WrenchStamped>();
    out->header.stamp = stamp;
    out->header.frame_id = kBodyFrame;
    out->wrench = toMsg(estimator_->estimate_B());
    estimate_pub_.publish(out);
  }

  bool onReset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    if (!initialized_) return false;
    std::lock_guard<std::mutex> lock(mutex_);
    estimator_->reset();
    res.success = true;
    res.message = "estimate reset to zero; the integral restarts at M v with the next sample";
    return true;
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!initialized_) {
      if (refused_)
        stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "refused its parameters: inert (see the FATAL log)");
      else
        stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "starting: loading parameters");
      return;
    }
    if (dropped_odometry_ + dropped_applied_ > 0)
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "dropped bad odometry or wrench_applied");
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "ok");
    stat.add("dropped_odometry", dropped_odometry_);
    stat.add("dropped_applied", dropped_applied_);
    stat.add("missing_applied", missing_applied_);
    stat.add("held_for_applied", held_samples_);  // odometry that arrived before its wrench_applied
    stat.add("time_resets", time_resets_);
    stat.add("restarts", estimator_->restartCount());
  }

  struct Applied {
    ros::Time stamp;
    Wrench wrench = Wrench::Zero();
  };
  bool initialized_ = false;
  bool refused_ = false;  // parameters refused at load: inert
  std::unique_ptr<WrenchEstimator> estimator_;
  std::unique_ptr<diagnostic_updater::Updater> diagnostics_;
  ros::Timer diagnostics_timer_;
  ros::Publisher estimate_pub_;
  ros::Subscriber applied_sub_, odometry_sub_;
  ros::ServiceServer reset_srv_;
  struct Held {
    ros::Time stamp;
    OdometryState odometry;
  };
  std::optional<Held> held_;  // an odometry sample waiting for the previous sample's wrench_applied
  std::array<Applied, 8> applied_{};
  std::size_t applied_head_ = 0;
  ros::Time last_stamp_;
  std::mutex mutex_;
  unsigned long dropped_odometry_ = 0, dropped_applied_ = 0, missing_applied_ = 0, time_resets_ = 0, held_samples_ = 0;
};

}  // namespace omav_inspection

PLUGINLIB_EXPORT_CLASS(omav_inspection::WrenchEstimatorNodelet, nodelet::Nodelet)
