// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/common/rigid_body_dynamics.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace omav_inspection {
namespace {

void requirePositive(const std::string& field, double value) {
  if (std::isfinite(value) && value > 0.0) return;
  std::ostringstream s;
  s << "rigid body dynamics: " << field << " = " << value << " is invalid: must be finite and > 0";
  throw std::invalid_argument(s.str());
}

}  // namespace

RigidBodyDynamics::RigidBodyDynamics(const VehicleModel& vehicle)
    : mass_kg_(vehicle.mass_kg), J_(vehicle.inertia_kg_m2), gravity_m_s2_(vehicle.gravity_m_s2) {
  requirePositive("mass_kg", mass_kg_);
  requirePositive("inertia_kg_m2[0]", J_.x());
  requirePositive("inertia_kg_m2[1]", J_.y());
  requirePositive("inertia_kg_m2[2]", J_.z());
  requirePositive("gravity_m_s2", gravity_m_s2_);
  M_.setZero();
  M_.topLeftCorner<3, 3>() = mass_kg_ * Matrix3::Identity();  // Eq. (1): M = blockdiag(m I3, J)
  M_.bottomRightCorner<3, 3>() = J_.asDiagonal();
}

Vector6 RigidBodyDynamics::momentum_B(const Twist& v_B) const {
  Vector6 p;
  p.head<3>() = mass_kg_ * v_B.head<3>();        // Eq. (2): M v, linear
  p.tail<3>() = J_.cwiseProduct(v_B.tail<3>());  // Eq. (2): M v, angular
  return p;
}

Wrench RigidBodyDynamics::coriolis_B(const Twist& v_B) const {
  const Vector3 omega_B = v_B.tail<3>();
  Wrench c;
  c.head<3>() = mass_kg_ * omega_B.cross(v_B.head<3>());  // Eq. (1): C v, m omega x v_B
  c.tail<3>() = omega_B.cross(J_.cwiseProduct(omega_B));  // Eq. (1): C v, omega x J omega
  return c;
}

Wrench RigidBodyDynamics::gravity_B(const Matrix3& R_WB) const {
  Wrench g;
  g.head<3>() = mass_kg_ * (R_WB.transpose() * Vector3(0.0, 0.0, gravity_m_s2_));  // Eq. (1): g(R)
  g.tail<3>().setZero();  // O_b is the centre of mass: gravity exerts no torque about it
  return g;
}

}  // namespace omav_inspection
