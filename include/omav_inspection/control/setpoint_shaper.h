// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>

#include "omav_inspection/common/types.h"
#include "omav_inspection/control/impedance_controller.h"

namespace YAML {
class Node;
}

namespace omav_inspection {

// Limits of a shaped set-point change (controller.yaml, `setpoint_shaping`). A zero max_speed_m_s disables
// shaping: a new set point is then a step, as the impedance law alone answers it (the law's unit tests).
struct SetpointShaperParams {
  double max_speed_m_s = 0.5;            // [m/s] peak translational speed of a segment
  double max_acceleration_m_s2 = 0.5;    // [m/s^2] peak translational acceleration of a segment
  double max_rotation_rate_rad_s = 0.5;  // [rad/s] peak angular rate of a segment
  bool enabled() const { return max_speed_m_s > 0.0; }
  // Throws std::invalid_argument naming the field and value: finite; all zero (disabled) or all > 0.
  void validate() const;
};

// Reads controller.yaml's `setpoint_shaping` block; every problem in one std::invalid_argument naming `source`.
SetpointShaperParams setpointShaperParamsFromYaml(const YAML::Node& root, const std::string& source);

// Turns set-point steps (the take-off to the first hold pose, any command/pose jump) into a reference the
// vehicle can follow: a minimum-jerk (quintic) segment from the reference's current state (position, velocity,
// acceleration) to the new set point at rest, long enough that the segment's peak speed, acceleration and
// angular rate stay within the limits (checked on the segment itself, lengthened until they hold). The
// rotation follows the same kind of profile along the single rotation from the segment's start attitude to the
// target. A new set point mid-segment starts a new segment from the state sampled at that time, so position,
// velocity and acceleration stay continuous. Time is the caller's (the odometry stamps): no clock reads.
class SetpointShaper {
 public:
  explicit SetpointShaper(const SetpointShaperParams& params);

  // At rest at (p_W, q_WB) at time t_s, no segment.
  void reset(const Vector3& p_W, const Quaternion& q_WB, double t_s);
  // A new set point at time t_s (>= the last one; an earlier time is treated as t_s of the last call).
  void setTarget(const Vector3& p_W, const Quaternion& q_WB, double t_s);
  // The shaped reference at t_s: pose, velocity, acceleration (world), angular velocity/acceleration (world).
  ControlReference sample(double t_s) const;

  bool initialized() const { return initialized_; }
  double segmentEnd_s() const { return t0_s_ + duration_s_; }  // [s] when the current segment reaches rest
  const Vector3& target_p_W() const { return target_p_W_; }
  const Quaternion& target_q_WB() const { return q_target_; }
  const SetpointShaperParams& params() const { return params_; }

 private:
  // position p(tau) = sum c_i tau^i, tau in [0, T], per axis
  void fitPosition(const Vector3& p0, const Vector3& v0, const Vector3& a0, const Vector3& p1, double T);
  void samplePosition(double tau, Vector3* p, Vector3* v, Vector3* a) const;

  SetpointShaperParams params_;
  bool initialized_ = false;
  double t0_s_ = 0.0;                                                    // [s] start of the segment
  double last_set_s_ = 0.0;                                              // [s]
  double duration_s_ = 0.0;                                              // [s] 0: at rest at the target
  Eigen::Matrix<double, 3, 6> c_ = Eigen::Matrix<double, 3, 6>::Zero();  // quintic coefficients per axis
  Vector3 target_p_W_ = Vector3::Zero();
  Quaternion q_start_ = Quaternion::Identity();
  Quaternion q_target_ = Quaternion::Identity();
  Vector3 rotation_axis_W_ = Vector3::UnitZ();  // axis of q_target q_start^-1 in world
  double rotation_angle_rad_ = 0.0;
};

}  // namespace omav_inspection
