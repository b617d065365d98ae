// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "omav_inspection/common/types.h"
#include "omav_inspection/common/vehicle_model.h"

namespace omav_inspection {

// The terms of Eq. (1), M v_dot + C(v) v + g(R) = tau_a + tau_e, written in the body frame (base_link, at
// O_b, the centre of mass) with the stacked body twist v = [v_B; omega_B] that odometry provides:
//   M        = blockdiag(m I3, J)                       (J principal, the paper's assumption)
//   C(v) v   = [m omega_B x v_B; omega_B x J omega_B]   (body-frame linear velocity: the transport term
//                                                        m omega x v belongs here, Eq. (2) needs it too)
//   g(R_WB)  = [m R_WB^T (0, 0, +g); 0]                 (gravity points down, so on the left side of Eq. (1)
//                                                        the weight appears with a plus sign along +z_W)
// Shared by the wrench estimator (Eq. 2) and the impedance controller (Eq. 6) so both use one model.
// Pure functions of the state; no allocation.
class RigidBodyDynamics {
 public:
  // Takes mass, inertia and gravity from the vehicle; throws std::invalid_argument if one is not finite > 0.
  explicit RigidBodyDynamics(const VehicleModel& vehicle);

  const Matrix6& massMatrix() const { return M_; }     // M [kg; kg m^2]
  double mass_kg() const { return mass_kg_; }          // [kg]
  const Vector3& inertia_kg_m2() const { return J_; }  // [kg m^2] principal
  double gravity_m_s2() const { return gravity_m_s2_; }

  // M v [kg m/s; kg m^2/s]: the generalised momentum of Eq. (2).
  Vector6 momentum_B(const Twist& v_B) const;
  // C(v) v [N; N m].
  Wrench coriolis_B(const Twist& v_B) const;
  // g(R_WB) [N; N m].
  Wrench gravity_B(const Matrix3& R_WB) const;

 private:
  double mass_kg_;
  Vector3 J_;
  double gravity_m_s2_;
  Matrix6 M_;
};

}  // namespace omav_inspection
