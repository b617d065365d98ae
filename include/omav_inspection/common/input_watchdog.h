// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>

namespace YAML {
class Node;
}

namespace omav_inspection {

// When a stamped input counts as fresh, for every input of the flight stack (odometry, wrench estimate,
// wrench_applied, command/wrench, reference). Times are seconds on the stack's clock (ROS time: sim time in
// simulation), so nothing here depends on wall time.
struct InputWatchdogParams {
  double max_future_s = 0.05;   // [s] a stamp further ahead of the clock than this is a fault (future)
  double max_age_s = 0.05;      // [s] a stamp further behind the clock than this is too old to act on (late)
  double timeout_s = 0.1;       // [s] no fresh sample received for this long (clock time): stale
  double period_s = 0.004;      // [s] the input's nominal period: stamp gaps beyond 1.5 periods count as missed
  double clock_reset_s = 0.01;  // [s] the clock going back by more than this is a new timeline (a bag loop)
  // Throws std::invalid_argument naming the field and value: every field finite and > 0.
  void validate() const;
};

// One input's freshness, as a state machine of (stamp, clock) pairs (ROS-free; the nodelets only wire it).
// offer(stamp, now) classifies a sample that passed the content checks:
//  - kFuture: ahead of the clock by more than max_future_s (it would block every later sample);
//  - kRepeated: the stamp of the last fresh sample again (frozen stamps, a re-published message);
//  - kOld: older than the last fresh sample (out of order, or a stray old message);
//  - kLate: behind the clock by more than max_age_s (a constant lag, a stalled queue);
// (the first that applies, in this order)
//  - kFresh: none of these; becomes the last fresh sample, its arrival time restarts the timeout.
// Only kFresh samples may be acted on. The clock going back by more than clock_reset_s (a bag loop, a
// simulation restart) starts a new timeline: offer() forgets the previous one first and reports it in
// *timeline_reset, so the caller restarts what it integrates. stale(now) holds until the first fresh sample
// and whenever none arrived for more than timeout_s of clock time (or the clock went back since). A stamp of
// 0 (ROS time "unset") is late.
class InputWatchdog {
 public:
  enum class Verdict { kFresh, kRepeated, kOld, kFuture, kLate };

  InputWatchdog(std::string name, const InputWatchdogParams& params);

  Verdict offer(double stamp_s, double now_s, bool* timeline_reset = nullptr);
  // A sample refused before offer() (non-finite, outside the envelope): counted only.
  void countInvalid() { ++invalid_; }
  void countFrame() { ++frame_; }

  bool received() const { return received_; }
  bool stale(double now_s) const;
  // Forget the timeline (keeps the counters).
  void reset();

  const std::string& name() const { return name_; }
  const InputWatchdogParams& params() const { return params_; }
  unsigned long fresh() const { return fresh_; }
  unsigned long invalid() const { return invalid_; }
  unsigned long frame() const { return frame_; }
  unsigned long repeated() const { return repeated_; }
  unsigned long old() const { return old_; }
  unsigned long future() const { return future_; }
  unsigned long late() const { return late_; }
  unsigned long missed() const { return missed_; }
  unsigned long timelineResets() const { return timeline_resets_; }
  unsigned long refused() const { return invalid_ + frame_ + repeated_ + old_ + future_ + late_; }

  // Calls add(key, value) for every counter, keys "<name>_<counter>" (the diagnostics of the nodelets).
  template <typename Add>
  void report(Add add) const {
    add(name_ + "_fresh", fresh_);
    add(name_ + "_invalid", invalid_);
    add(name_ + "_frame", frame_);
    add(name_ + "_repeated", repeated_);
    add(name_ + "_old", old_);
    add(name_ + "_future", future_);
    add(name_ + "_late", late_);
    add(name_ + "_missed", missed_);
  }

 private:
  std::string name_;
  InputWatchdogParams params_;
  bool received_ = false;      // a fresh sample in this timeline
  double last_stamp_s_ = 0.0;  // of the last fresh sample
  double last_fresh_now_s_ = 0.0;
  bool have_clock_ = false;
  double last_now_s_ = 0.0;
  unsigned long fresh_ = 0, invalid_ = 0, frame_ = 0, repeated_ = 0, old_ = 0, future_ = 0, late_ = 0, missed_ = 0,
                timeline_resets_ = 0;
};

// Reads the `inputs` section of a controller config (config/controller.yaml):
//   inputs:
//     max_future_s: 0.05          # [s] shared by every input
//     clock_reset_s: 0.01         # [s]
//     sample_max_age_s: 0.05      # [s] the 250 Hz chain's measurements (odometry, estimate, applied)
//     command_max_age_s: 0.1      # [s] command/wrench at the allocator (a sample's age plus the chain's)
//     sample_period_s: 0.004      # [s]
//     reference_timeout_s: 0.5    # [s] command/trajectory: stale after this; also its max age
//     reference_period_s: 0.2     # [s] the 5 Hz planner
// kSample gives the chain's watchdog (timeout_s = failsafe.odometry_timeout_s), kCommand the allocator's
// (command_max_age_s), kReference the trajectory's.
// Every missing or malformed key is reported in one std::invalid_argument naming `source`; validated.
enum class InputKind { kSample, kCommand, kReference };
InputWatchdogParams inputWatchdogParamsFromYaml(const YAML::Node& root, InputKind kind, const std::string& source = "");

}  // namespace omav_inspection
