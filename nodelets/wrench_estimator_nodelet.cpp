// SPDX-License-Identifier: BSD-3-Clause
// Wrench estimator nodelet: odometry (sample k) + wrench_applied (sample k-1) -> wrench_estimate (stamp k).
#include <diagnostic_updater/diagnostic_updater.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <std_srvs/Trigger.h>

#include <atomic>
#include <cstdio>
#include <deque>
#include <memory>
#include <mutex>
#include <string>

#include "chain_queue.h"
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
 public:
  // Its subscriptions first (chain_queue.h, "Lifetime"): those on a chain queue run on that queue's thread or the
  // plant's, which the nodelet framework does not stop; shutdown() waits for a callback that is running.
  ~WrenchEstimatorNodelet() override {
    applied_sub_.shutdown();
    odometry_sub_.shutdown();
  }

 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    pnh.setParam("wired", false);  // a restarted nodelet is not wired until it subscribes again
    diagnostics_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());
    diagnostics_->setHardwareID("wrench_estimator");
    diagnostics_->add("wrench_estimator", this, &WrenchEstimatorNodelet::diagnose);
    try {
      // ~vehicle_config, ~arm_pitch_deg (optional), ~controller_config (its `wrench_estimator` section),
      // ~configuration (optional, default "paper"): which K_I of that section; ~replay (optional, default false).
      ParamLoader params(pnh);
      const std::string config = params.required<std::string>("controller_config", "path to controller.yaml");
      configuration_ = params.optional<std::string>("configuration", kPaperEstimatorConfiguration);
      replay_ = params.optional("replay", false);
      const VehicleModel vehicle = loadVehicle(params);
      const YAML::Node config_yaml = loadYamlFile(config, "controller config");
      const WrenchEstimator::Params estimator_params =
          wrenchEstimatorParamsFromYaml(config_yaml, config, configuration_);
      gain_per_s_ = estimator_params.gain_per_s;
      estimator_ = std::make_unique<WrenchEstimator>(vehicle, estimator_params);
      estimator_->setEnvelope(envelopeFromYaml(config_yaml, config));
      InputWatchdogParams inputs = inputWatchdogParamsFromYaml(config_yaml, InputKind::kSample, config);
      if (replay_) {
        // Inputs from a bag (replay.launch): judged by their order only. The player's clock runs on wall time, so
        // a stall of this process would make recorded samples late and change the replay.
        inputs.max_age_s = kReplayHorizon_s;
        inputs.max_future_s = kReplayHorizon_s;
      }
      odometry_watchdog_ = std::make_unique<InputWatchdog>("odometry", inputs);
      applied_watchdog_ = std::make_unique<InputWatchdog>("applied", inputs);
    } catch (const std::exception& e) {
      NODELET_FATAL("wrench_estimator: refusing to start: %s", e.what());
      refused_ = true;
      diagnostics_timer_ = createDiagnosticsTimer(nh, pnh, diagnostics_.get());  // reports the refusal
      return;
    }
    // Queues of 10 samples (40 ms at 250 Hz), oldest dropped under a flood (counted by the stamp gaps); in a
    // replay 4000 (16 s at 250 Hz): a bag is not a flood, every sample counts. The replay's out-of-process reader
    // (scripts/replay.py) is slower than the chain, so there the estimate's outbox is as deep: roscpp drops the
    // oldest of a full one (a rate-1 replay lost 22 estimates to the default 100).
    const uint32_t queue = replay_ ? 4000 : 10;
    estimate_pub_ = nh.advertise<geometry_msgs::WrenchStamped>("wrench_estimate", replay_ ? queue : 100);
    reset_srv_ = pnh.advertiseService("reset", &WrenchEstimatorNodelet::onReset, this);
    initialized_ = true;
    // Odometry last: the plant starts the lockstep chain once every stage subscribes to it.
    chain_ = ChainQueue::acquire();  // the chain's own thread (chain_queue.h)
    ros::NodeHandle chain_nh = chain_->handle(nh);
    applied_sub_ = chain_nh.subscribe("wrench_applied", queue, &WrenchEstimatorNodelet::onApplied, this,
                                      ros::TransportHints().tcpNoDelay());
    odometry_sub_ = chain_nh.subscribe("odometry", queue, &WrenchEstimatorNodelet::onOdometry, this,
                                       ros::TransportHints().tcpNoDelay());
    markWired(pnh);
    // Only now: the manager's worker threads run this timer while onInit() still builds what diagnose() reads.
    diagnostics_timer_ = createDiagnosticsTimer(nh, pnh, diagnostics_.get());
  }

  void onApplied(const geometry_msgs::WrenchStamped::ConstPtr& msg) {
    if (!initialized_) return;
    Wrench w;
    const MsgCheck check = checkedFromMsg(*msg, kBodyFrame, &w);
    std::lock_guard<std::mutex> lock(mutex_);
    bool new_timeline = false;
    const bool admitted = admit(*applied_watchdog_, check, msg->header.stamp, &new_timeline);
    if (new_timeline) {
      applied_.clear();
      newest_applied_ = ros::Time(0);
      // Which stream saw the clock go back first: if the odometry has not yet, its own start-over must keep what
      // arrives here from now on (the new timeline's wrench_applied, which the next samples pair with).
      ahead_ = ahead_ == Ahead::kOdometry ? Ahead::kNone : Ahead::kApplied;
    }
    // Even a refused wrench_applied says that the ones stamped before it will not come: the held samples waiting
    // for them go on (each a restart), as they would if it had been lost.
    if (msg->header.stamp > newest_applied_) newest_applied_ = msg->header.stamp;
    if (!admitted) {
      drainHeld();
      NODELET_WARN_THROTTLE(1.0,
                            "wrench_estimator: dropped a wrench_applied (%lu so far): non-finite, not in %s, "
                            "or its stamp repeated, old, ahead of or behind the clock",
                            applied_watchdog_->refused(), kBodyFrame);
      return;
    }
    applied_.push(msg->header.stamp, w);
    drainHeld();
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
      held_.clear();
      if (ahead_ == Ahead::kApplied) {  // wrench_applied started the new timeline first: it holds the new one's
        ahead_ = Ahead::kNone;
      } else {  // what wrench_applied holds is the old timeline's
        applied_.clear();
        newest_applied_ = ros::Time(0);
        ahead_ = Ahead::kOdometry;
      }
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
    held_.push_back(Held{msg->header.stamp, odometry});
    if (!drainHeld()) ++held_samples_;
  }

  // The allocator publishes wrench_applied k before the plant can make odometry k+1, but they arrive on separate
  // connections (the manager's worker threads, a bag's player) in either order. A sample waits here, in stamp
  // order, until the wrench_applied of the sample before it arrives, so the estimate does not depend on arrival
  // order. It goes on without one (a restart) when that wrench cannot come any more: a newer wrench_applied
  // arrived (one connection keeps its order; a refused one counts), or, online, the next odometry sample arrived.
  // Online the wait is one sample: wrench_applied k-1 exists only if the controller had estimate k-1, so waiting
  // longer for a wrench that was never made stalls the whole chain (fault_odometry_flood did: 38 of 50 samples
  // unanswered after the flood). In a replay (~replay) nothing waits on the estimate: a sample waits up to
  // kReplayMaxHold_s of stamps, since a player at rate r reorders r times as many samples per stall.
  // Returns true if none waits.
  bool drainHeld() {
    while (!held_.empty()) {
      Wrench applied;
      const bool ready =
          !estimator_->initialized() || appliedFor(last_stamp_, &applied) || newest_applied_ > last_stamp_ ||
          (replay_ ? (held_.back().stamp - held_.front().stamp).toSec() > kReplayMaxHold_s : held_.size() > 1);
      if (!ready) return false;
      const Held held = held_.front();
      held_.pop_front();
      process(held.stamp, held.odometry);
    }
    return true;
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
    if (refused_) {  // the timer starts after onInit(): refused or initialized
      stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "refused its parameters: inert (see the FATAL log)");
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
    stat.add("replay", replay_);
    char gains[96];
    std::snprintf(gains, sizeof(gains), "[%g, %g, %g, %g, %g, %g]", gain_per_s_[0], gain_per_s_[1], gain_per_s_[2],
                  gain_per_s_[3], gain_per_s_[4], gain_per_s_[5]);
    stat.add("gain_per_s", gains);  // [1/s] K_I
  }

  std::atomic<bool> initialized_{false};  // set at the end of onInit(); read by callbacks on the worker threads
  bool refused_ = false;                  // parameters refused at load: inert
  bool replay_ = false;                   // inputs from a bag: deep queues, no clock checks (kReplayHorizon_s)
  static constexpr double kReplayHorizon_s = 1e6;  // [s] how far from the clock a replayed stamp may be
  std::unique_ptr<WrenchEstimator> estimator_;
  std::string configuration_;  // the K_I's name in controller.yaml
  Vector6 gain_per_s_ = Vector6::Zero();
  std::unique_ptr<InputWatchdog> odometry_watchdog_, applied_watchdog_;
  std::unique_ptr<diagnostic_updater::Updater> diagnostics_;
  ros::Timer diagnostics_timer_;
  ros::Publisher estimate_pub_;
  std::shared_ptr<ChainQueue> chain_;  // before the subscribers on it: they go first
  ros::Subscriber applied_sub_, odometry_sub_;
  ros::ServiceServer reset_srv_;
  struct Held {
    ros::Time stamp;
    OdometryState odometry;
  };
  static constexpr double kReplayMaxHold_s = 1.0;  // [s] of stamps a replayed sample waits for its wrench at most
  std::deque<Held> held_;                          // odometry waiting for the previous sample's wrench_applied
  StampedRing<Wrench, 512> applied_;               // wrench_applied by stamp (2 s at 250 Hz: a replay's hold and more)
  ros::Time newest_applied_;                       // the newest stamp of any wrench_applied, admitted or refused
  ros::Time last_stamp_;
  std::mutex mutex_;
  unsigned long missing_applied_ = 0, time_resets_ = 0, held_samples_ = 0;
  // After the clock went back, the stream (odometry or wrench_applied) that has started the new timeline while the
  // other has not: the two arrive on separate connections, and a wrench_applied of the new timeline that came
  // before the odometry's start-over was cleared with the old ones (make test-asan's timing: the second sample after
  // the jump went on without it, TimeGoingBackwardsRestartsTheObserver).
  enum class Ahead { kNone, kApplied, kOdometry };
  Ahead ahead_ = Ahead::kNone;
};

}  // namespace omav_inspection

PLUGINLIB_EXPORT_CLASS(omav_inspection::WrenchEstimatorNodelet, nodelet::Nodelet)
