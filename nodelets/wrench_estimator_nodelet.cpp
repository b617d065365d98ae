// SPDX-License-Identifier: BSD-3-Clause
// Wrench estimator nodelet: odometry (sample k) + wrench_applied (sample k-1) -> wrench_estimate (stamp k).
#include <diagnostic_updater/diagnostic_updater.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <std_srvs/Trigger.h>

#include <cstdio>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "diagnostics_timer.h"
#include "input_gate.h"
#include "omav_inspection/common/envelope.h"
#include "omav_inspection/common/input_watchdog.h"
#include "omav_inspection/common/yaml_reader.h"
#include "omav_inspection/estimation/wrench_estimator.h"
#include "param_loader.h"
#include "ros_conversions.h"
#include "stamped_ring.h"

namespace omav_inspection {

class WrenchEstimatorNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    pnh.setParam("wired", false);  // a restarted nodelet is not wired until it subscribes again
    diagnostics_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());
    diagnostics_->setHardwareID("wrench_estimator");
    diagnostics_->add("wrench_estimator", this, &WrenchEstimatorNodelet::diagnose);
    diagnostics_timer_ = createDiagnosticsTimer(nh, pnh, diagnostics_.get());
    try {
      // ~vehicle_config, ~arm_pitch_deg (optional), ~controller_config (its `wrench_estimator` section),
      // ~configuration (optional, default "paper"): which K_I of that section.
      ParamLoader params(pnh);
      const std::string config = params.required<std::string>("controller_config", "path to controller.yaml");
      configuration_ = params.optional<std::string>("configuration", kPaperEstimatorConfiguration);
      const VehicleModel vehicle = loadVehicle(params);
      const YAML::Node config_yaml = loadYamlFile(config, "controller config");
      const WrenchEstimator::Params estimator_params =
          wrenchEstimatorParamsFromYaml(config_yaml, config, configuration_);
      gain_per_s_ = estimator_params.gain_per_s;
      estimator_ = std::make_unique<WrenchEstimator>(vehicle, estimator_params);
      estimator_->setEnvelope(envelopeFromYaml(config_yaml, config));
      const InputWatchdogParams inputs = inputWatchdogParamsFromYaml(config_yaml, InputKind::kSample, config);
      odometry_watchdog_ = std::make_unique<InputWatchdog>("odometry", inputs);
      applied_watchdog_ = std::make_unique<InputWatchdog>("applied", inputs);
    } catch (const std::exception& e) {
      NODELET_FATAL("wrench_estimator: refusing to start: %s", e.what());
      refused_ = true;
      return;
    }
    estimate_pub_ = nh.advertise<geometry_msgs::WrenchStamped>("wrench_estimate", 100);
    reset_srv_ = pnh.advertiseService("reset", &WrenchEstimatorNodelet::onReset, this);
    initialized_ = true;
    // Queues of 10 samples (40 ms at 250 Hz), oldest dropped under a flood (counted by the stamp gaps);
    // odometry last: the plant starts the lockstep chain once every stage subscribes to it.
    applied_sub_ = nh.subscribe("wrench_applied", 10, &WrenchEstimatorNodelet::onApplied, this,
                                ros::TransportHints().tcpNoDelay());
    odometry_sub_ =
        nh.subscribe("odometry", 10, &WrenchEstimatorNodelet::onOdometry, this, ros::TransportHints().tcpNoDelay());
    markWired(pnh);
  }

  void onApplied(const geometry_msgs::WrenchStamped::ConstPtr& msg) {
    if (!initialized_) return;
    Wrench w;
    const MsgCheck check = checkedFromMsg(*msg, kBodyFrame, &w);
    std::lock_guard<std::mutex> lock(mutex_);
    bool new_timeline = false;
    const bool admitted = admit(*applied_watchdog_, check, msg->header.stamp, &new_timeline);
    if (new_timeline) applied_.clear();
    if (!admitted) {
      NODELET_WARN_THROTTLE(1.0,
                            "wrench_estimator: dropped a wrench_applied (%lu so far): non-finite, not in %s, "
                            "or its stamp repeated, old, ahead of or behind the clock",
                            applied_watchdog_->refused(), kBodyFrame);
      return;
    }
    applied_.push(msg->header.stamp, w);
    if (held_ && msg->header.stamp == last_stamp_) {  // the wrench the held sample was waiting for
      const Held held = *held_;
      held_.reset();
      process(held.stamp, held.odometry);
    }
  }

  // The actuator wrench of the interval that ends at `stamp`: the one stamped with the previous odometry sample.
  bool appliedFor(const ros::Time& previous, Wrench* w) const {
    const auto* entry = applied_.at(previous);
    if (entry != nullptr) *w = entry->value;
    return entry != nullptr;
  }

  void onOdometry(const nav_msgs::Odometry::ConstPtr& msg) {
    if (!initialized_) return;
    OdometryState odometry;
    const MsgCheck check = checkedFromMsg(*msg, &odometry);
    std::lock_guard<std::mutex> lock(mutex_);
    bool new_timeline = false;
    const bool admitted = admit(*odometry_watchdog_, check, msg->header.stamp, &new_timeline);
    // A new timeline is started even if this sample is refused (the last of the old one, late).
    if (new_timeline) {  // the clock went back (bag loop, sim restart): start over
      estimator_->reset();
      held_.reset();
      last_stamp_ = ros::Time(0);
      ++time_resets_;
    }
    if (!admitted) {
      NODELET_WARN_THROTTLE(1.0,
                            "wrench_estimator: dropped an odometry sample (%lu so far): non-finite, not "
                            "world -> base_link, or its stamp repeated, old, ahead of or behind the clock",
                            odometry_watchdog_->refused());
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
    Wrench applied = Wrench::Zero();
    if (!appliedFor(last_stamp_, &applied) && estimator_->initialized()) {
      // No actuator prediction for the last interval (allocator silent): restart rather than integrate a guess.
      ++missing_applied_;
      estimator_->reset();
    }
    if (!estimator_->update(stamp.toSec(), odometry.q_WB, odometry.v_B, applied)) {
      // A twist outside the physical envelope: skipped like a lost sample (the controller refuses it too, so
      // the next sample integrates from the last good one with its wrench_applied).
      odometry_watchdog_->countInvalid();
      NODELET_WARN_THROTTLE(1.0, "wrench_estimator: refused a sample outside the envelope (%lu so far)",
                            odometry_watchdog_->invalid());
      return;
    }
    last_stamp_ = stamp;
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
    if (odometry_watchdog_->refused() + applied_watchdog_->refused() > 0)
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN,
                   "dropped odometry or wrench_applied: bad content, frame or stamp (see the counters)");
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "ok");
    reportInput(*odometry_watchdog_, stat);
    reportInput(*applied_watchdog_, stat);
    stat.add("missing_applied", missing_applied_);
    stat.add("held_for_applied", held_samples_);  // odometry that arrived before its wrench_applied
    stat.add("time_resets", time_resets_);
    stat.add("restarts", estimator_->restartCount());
    stat.add("configuration", configuration_);
    char gains[96];
    std::snprintf(gains, sizeof(gains), "[%g, %g, %g, %g, %g, %g]", gain_per_s_[0], gain_per_s_[1], gain_per_s_[2],
                  gain_per_s_[3], gain_per_s_[4], gain_per_s_[5]);
    stat.add("gain_per_s", gains);  // [1/s] K_I
  }

  bool initialized_ = false;
  bool refused_ = false;  // parameters refused at load: inert
  std::unique_ptr<WrenchEstimator> estimator_;
  std::string configuration_;  // the K_I's name in controller.yaml
  Vector6 gain_per_s_ = Vector6::Zero();
  std::unique_ptr<InputWatchdog> odometry_watchdog_, applied_watchdog_;
  std::unique_ptr<diagnostic_updater::Updater> diagnostics_;
  ros::Timer diagnostics_timer_;
  ros::Publisher estimate_pub_;
  ros::Subscriber applied_sub_, odometry_sub_;
  ros::ServiceServer reset_srv_;
  struct Held {
    ros::Time stamp;
    OdometryState odometry;
  };
  std::optional<Held> held_;        // an odometry sample waiting for the previous sample's wrench_applied
  StampedRing<Wrench, 8> applied_;  // wrench_applied by stamp
  ros::Time last_stamp_;
  std::mutex mutex_;
  unsigned long missing_applied_ = 0, time_resets_ = 0, held_samples_ = 0;
};

}  // namespace omav_inspection

PLUGINLIB_EXPORT_CLASS(omav_inspection::WrenchEstimatorNodelet, nodelet::Nodelet)
