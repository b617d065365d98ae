// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace omav_inspection {

constexpr int kNumGroups = 6;       // tilting double-rotor groups
constexpr int kRotorsPerGroup = 2;  // coaxial, counter-rotating
constexpr int kNumRotors = kNumGroups * kRotorsPerGroup;

using Vector3 = Eigen::Vector3d;
using Vector2 = Eigen::Vector2d;
using Matrix3 = Eigen::Matrix3d;
using Quaternion = Eigen::Quaterniond;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

// Stacked [force; torque], [N; N m]. The frame is in the variable's name.
using Wrench = Vector6;
// Stacked [linear; angular] velocity, [m/s; rad/s].
using Twist = Vector6;

using RotorSpeeds = Eigen::Matrix<double, kNumRotors, 1>;  // [rad/s], index 2*g + r (group g, rotor r)
using TiltAngles = Eigen::Matrix<double, kNumGroups, 1>;   // [rad], index g

// What the actuators are doing (or are told to do).
struct ActuatorState {
  RotorSpeeds rotor_speed_rad_s = RotorSpeeds::Zero();
  TiltAngles tilt_rad = TiltAngles::Zero();
};

inline Matrix3 skew(const Vector3& v) {
  Matrix3 S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

// Rotation vector of R (axis * angle), the SO(3) log map. Valid for angles in [0, pi].
Vector3 rotationLog(const Matrix3& R);

}  // namespace omav_inspection
