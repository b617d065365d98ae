// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>

namespace YAML {
class Node;
}

namespace omav_inspection {

// What the controller does when its state estimate goes stale: a controller without state cannot hold a
// pose, so it commands a slow level descent, thrust_fraction m g along the last known world z and no torque,
// until odometry returns.
struct FailsafeParams {
  double odometry_timeout_s = 0.1;  // [s] no fresh odometry + estimate for this long: stale (25 samples at 250 Hz);
                                    // the timeout of the chain's InputWatchdogs
  double thrust_fraction = 0.9;     // [-] of the weight m g: below 1 so the vehicle sinks, near 1 so slowly
  int recovery_samples = 5;         // [-] fresh samples in a row before normal commands resume (20 ms at 250 Hz)
  // Throws std::invalid_argument naming the field and value: timeout finite > 0, fraction in (0, 1),
  // recovery_samples in [1, 1000].
  void validate() const;
};

// When the controller may command, and what, as a state machine of stamps (ROS-free; the nodelet only wires
// it, with the staleness of its inputs from InputWatchdog). Every command carries a stamp newer than the
// last one: a sample is answered at most once, and an old or repeated one never.
//  - sample(t, previous): a fresh, matched odometry + estimate sample at stamp t; `previous` is the stamp of
//    the fresh odometry sample before it (0 if none). Not engaged: kNormal (the computed command goes out),
//    or kNone if t is not newer than the last command. Engaged: matched samples of consecutive odometry
//    samples count toward recovery (a sample whose predecessor was not matched starts the count over); once
//    recovery_samples have, the next answerable one releases it (kNormal); before, an answerable one gets
//    the failsafe command (kFailsafe).
//  - failsafeFor(t, previous): an odometry sample t arrived while engaged: true if it is to be answered with
//    a failsafe command stamped t now — every one, so a lockstep plant is answered per sample, except the one
//    that may release the failsafe (recovery_samples - 1 counted up to `previous`): it waits for its estimate.
//  - tick(now, inputs_stale, odometry_stale): the timer. Engages when the inputs are stale (odometry
//    stopped, frozen or lagging stamps, the estimator died). While engaged and odometry is stale (no sample
//    to answer), true: a failsafe command goes out stamped max(now, last + 1 us). Staleness going away never
//    releases it: only fresh matched samples do, so it cannot flap with the timer.
//  - reset(): a new timeline (a bag loop): forget the stamps, keep the count of engagements.
class FailsafePolicy {
 public:
  enum class Answer { kNone, kFailsafe, kNormal };

  explicit FailsafePolicy(const FailsafeParams& params);

  Answer sample(double t_s, double previous_s);
  bool failsafeFor(double t_s, double previous_s);
  // True if a failsafe command must go out now, with its stamp in *stamp_s.
  bool tick(double now_s, bool inputs_stale, bool odometry_stale, double* stamp_s);
  void reset();

  bool engaged() const { return engaged_; }
  unsigned long engagements() const { return engagements_; }  // times it engaged since construction
  const FailsafeParams& params() const { return params_; }

 private:
  FailsafeParams params_;
  bool started_ = false;  // a sample has been answered
  bool engaged_ = false;
  double newest_sample_s_ = 0.0;  // the last matched sample (counted, while engaged)
  double last_command_s_ = 0.0;
  int fresh_in_a_row_ = 0;
  unsigned long engagements_ = 0;
};

// Reads FailsafeParams from the `failsafe` section of a controller config (config/controller.yaml):
//   failsafe:
//     odometry_timeout_s: 0.1   # [s]
//     thrust_fraction: 0.9      # [-] of m g
//     recovery_samples: 5       # [-]
// Every missing or malformed key is reported in one std::invalid_argument naming `source`; validated.
FailsafeParams failsafeParamsFromYaml(const YAML::Node& root, const std::string& source = "");

}  // namespace omav_inspection
