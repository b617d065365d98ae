// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "omav_inspection/common/types.h"
#include "omav_inspection/common/vehicle_model.h"

namespace omav_inspection {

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

}  // namespace omav_inspection
