// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/allocation/forward_model.h"

#include <cmath>

namespace omav_inspection {

ForwardModel::ForwardModel(const VehicleModel& vehicle)
    : thrust_coefficient_(vehicle.thrust_coefficient_n_s2), drag_coefficient_(vehicle.drag_coefficient_nm_s2) {
  for (int g = 0; g < kNumGroups; ++g) {
    position_B_[g] = vehicle.groupPosition_B(g);
    tangential_B_[g] = vehicle.groupTangential_B(g);
  }
  for (int r = 0; r < kRotorsPerGroup; ++r) spin_[r] = vehicle.rotor_spin_direction[r];
}

Wrench ForwardModel::groupWrench(int g, double cos_tilt, double sin_tilt, double speed0_sq, double speed1_sq) const {
  const Vector3 axis_B = cos_tilt * Vector3::UnitZ() + sin_tilt * tangential_B_[g];  // d_g
  const Vector3 force_B = thrust_coefficient_ * (speed0_sq + speed1_sq) * axis_B;
  const double drag = -drag_coefficient_ * (spin_[0] * speed0_sq + spin_[1] * speed1_sq);
  Wrench w;
  w.head<3>() = force_B;
  w.tail<3>() = position_B_[g].cross(force_B) + drag * axis_B;
  return w;
}

Wrench ForwardModel::wrench(const ActuatorState& state) const {
  Wrench w = Wrench::Zero();
  for (int g = 0; g < kNumGroups; ++g) {
    const double tilt = state.tilt_rad[g];
    w += groupWrench(g, std::cos(tilt), std::sin(tilt), state.rotor_speed_rad_s[2 * g] * state.rotor_speed_rad_s[2 * g],
                     state.rotor_speed_rad_s[2 * g + 1] * state.rotor_speed_rad_s[2 * g + 1]);
  }
  return w;
}

Wrench forwardWrench(const VehicleModel& vehicle, const ActuatorState& state) {
  return ForwardModel(vehicle).wrench(state);
}

}  // namespace omav_inspection
