// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "omav_inspection/types.h"
#include "omav_inspection/vehicle_model.h"

namespace omav_inspection {

using AllocationMatrix = Eigen::Matrix<double, 6, 2 * kNumGroups>;

// Body wrench [force; torque] at O_b in base_link produced by an actuator state: each rotor's thrust
// k_f w^2 along its group's thrust axis d_g (its offset along d_g adds no moment), and its drag torque
// -s k_d w^2 d_g (s = spin direction). This is the model the allocation inverts; the plant does not use it.
// The group geometry is precomputed once, so a call costs six sin/cos pairs.
class ForwardModel {
 public:
  explicit ForwardModel(const VehicleModel& vehicle);
  Wrench wrench(const ActuatorState& state) const;
  // One group's share, from its axis (cos, sin of the tilt) and its two rotors' squared speeds.
  Wrench groupWrench(int g, double cos_tilt, double sin_tilt, double speed0_sq, double speed1_sq) const;

 private:
  Vector3 position_B_[kNumGroups];
  Vector3 tangential_B_[kNumGroups];
  double thrust_coefficient_ = 0.0;
  double drag_coefficient_ = 0.0;
  double spin_[kRotorsPerGroup] = {0.0, 0.0};
};

// Convenience for one-off use (builds the geometry on every call).
Wrench forwardWrench(const VehicleModel& vehicle, const ActuatorState& state);

// Outcome of one allocation.
struct AllocationResult {
  ActuatorState command;                       // what goes to the actuators
  Wrench requested_B = Wrench::Zero();         // the wrench asked for
  Wrench achieved_B = Wrench::Zero();          // forwardWrench(command): what the command produces at rest
  double force_scale = 1.0;                    // fraction of the requested force kept by desaturation
  double torque_scale = 1.0;                   // fraction of the requested torque kept (< 1 only if torque alone is infeasible)
  int rate_limited_groups = 0;                 // groups whose tilt was clipped by the rate limit
  int held_groups = 0;                         // groups whose tilt was held (force near zero)
  bool saturated() const { return force_scale < 1.0 || torque_scale < 1.0; }
};

// Tilt-rotor allocation after Bodie 2018 / Kamel 2018: each group's force split into its vertical
// (along z_b) and lateral (along e_t,g) components makes the map to the body wrench a constant 6x12 matrix A,
// pseudo-inverted once (minimum sum of squared group forces). Per group, tilt = atan2(lateral, vertical) and
// the magnitude gives the two (equal) rotor speeds. Beyond the textbook version:
//  - group thrust and rotor speed limits always hold; an infeasible wrench keeps its torque and scales its
//    force by the largest feasible factor (closed form per group), torque is scaled only if it alone is
//    infeasible;
//  - each tilt is unwrapped to the equivalent angle nearest the current tilt inside the travel limits,
//    rate limited to tilt_rate_max * dt, and held where the group's force is below hold_force_n;
//  - a group whose tilt lags its target produces only the projection of its force on its actual axis.
class Allocator {
 public:
  struct Params {
    double hold_force_n = 0.3;  // [N] below this group force magnitude the tilt direction is undefined: hold it
    bool rate_limit = true;     // false: tilts jump to the solution (tests, static analysis)
    void validate() const;
  };

  Allocator(const VehicleModel& vehicle, const Params& params);

  // One allocation for `wrench_B` (base_link, at O_b). dt_s is the time since the previous call, used by the
  // tilt rate limit (ignored when rate_limit is false). Updates the internal tilt state. No allocation.
  AllocationResult allocate(const Wrench& wrench_B, double dt_s);

  // Sets the current tilts (e.g. from the actuator feedback or a restart).
  void reset(const TiltAngles& tilt_rad = TiltAngles::Zero());

  const AllocationMatrix& matrix() const { return A_; }
  const Eigen::Matrix<double, 2 * kNumGroups, 6>& pseudoInverse() const { return A_pinv_; }
  const TiltAngles& tilt() const { return tilt_rad_; }
  const VehicleModel& vehicle() const { return vehicle_; }

 private:
  double desaturateForce(const Eigen::Matrix<double, 2 * kNumGroups, 1>& u_torque,
                         const Eigen::Matrix<double, 2 * kNumGroups, 1>& u_force) const;
  double unwrapNearest(double target, double current) const;

  VehicleModel vehicle_;
  Params params_;
  ForwardModel forward_;
  AllocationMatrix A_;
  Eigen::Matrix<double, 2 * kNumGroups, 6> A_pinv_;
  TiltAngles tilt_rad_ = TiltAngles::Zero();
  double f_max_ = 0.0;  // [N] per group
  double f_min_ = 0.0;  // [N] per group (idle)
};

// Predicts what the actuators are doing, given what they were told: the command delay (whole samples),
// the first-order rotor speed response (exact discretisation) and the tilt rate limit. wrench_applied is
// forwardWrench(predicted state), so actuator lag is not mistaken for an external wrench.
class ActuatorPredictor {
 public:
  explicit ActuatorPredictor(const VehicleModel& vehicle);

  void reset(const ActuatorState& state);
  // Called once per control sample with the command just sent and dt_s = time since the previous sample.
  // Returns the predicted actuator state at the middle of the coming interval (until the next sample).
  const ActuatorState& step(const ActuatorState& command, double dt_s);
  const ActuatorState& predicted() const { return predicted_; }
  const ActuatorState& state() const { return state_; }  // at the end of the coming interval

 private:
  static constexpr int kMaxDelaySamples = 16;
  VehicleModel vehicle_;
  ActuatorState state_;
  ActuatorState predicted_;
  ActuatorState queue_[kMaxDelaySamples];
  int queue_len_ = 0;
  int queue_head_ = 0;
};

}  // namespace omav_inspection
