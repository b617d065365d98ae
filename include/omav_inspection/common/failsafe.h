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
  double odometry_timeout_s = 0.1;  // [s] odometry older than this is stale (25 samples at 250 Hz)
  double thrust_fraction = 0.9;     // [-] of the weight m g: below 1 so the vehicle sinks, near 1 so slowly
  int recovery_samples = 5;         // [-] fresh samples in a row before normal commands resume (20 ms at 250 Hz)
  // Throws std::invalid_argument naming the field and value: timeout finite > 0, fraction in (0, 1),
  // recovery_samples in [1, 1000].
  void validate() const;
};

// When the controller may command, as a state machine of stamps (ROS-free; the nodelet only wires it).
//  - sample(t): a matched odometry + estimate sample at stamp t was turned into a command. It may go out if t
//    is not older than the last command sent (a repeat of the last stamp is answered again, as the start-up
//    of the lockstep chain needs; an older sample never is).
//  - tick(now): the watchdog. When the newest sample is older than odometry_timeout_s at `now` (odometry
//    stopped, or the estimator died: then no sample is matched), the failsafe engages. While it is engaged,
//    every tick sends a failsafe command, stamped never earlier than the last command (so the allocator
//    never sees time go backwards), and no sample is answered until recovery_samples fresh samples in a row
//    (each newer than the last command and than the sample before) have arrived; the last of them is
//    answered and releases it.
//  - reset(): time went backwards (a bag loop): forget the stamps.
class FailsafePolicy {
 public:
  explicit FailsafePolicy(const FailsafeParams& params);

  bool sample(double t_s);
  // True if a failsafe command must go out now, with its stamp in *stamp_s.
  bool tick(double now_s, double* stamp_s);
  void reset();

  bool engaged() const { return engaged_; }
  unsigned long engagements() const { return engagements_; }  // times it engaged since construction
  const FailsafeParams& params() const { return params_; }

 private:
  FailsafeParams params_;
  bool started_ = false;  // a sample has been answered
  bool engaged_ = false;
  double newest_sample_s_ = 0.0;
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
