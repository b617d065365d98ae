// SPDX-License-Identifier: BSD-3-Clause
// command/pose and command/trajectory -> the controller's reference (the planner will produce the latter).
#pragma once

#include <geometry_msgs/Pose.h>
#include <trajectory_msgs/MultiDOFJointTrajectory.h>

#include <cmath>

#include "omav_inspection/control/impedance_controller.h"

namespace omav_inspection {

// False unless every value is finite and the quaternion is not degenerate (normalised here).
inline bool validReference(ControlReference* r) {
  const double qn = r->q_WB.norm();
  if (!r->p_W.allFinite() || !std::isfinite(qn) || qn < 0.5 || !r->v_W.allFinite() || !r->a_W.allFinite() ||
      !r->omega_W.allFinite() || !r->alpha_W.allFinite())
    return false;
  r->q_WB.normalize();
  return true;
}

// A pose held still: zero velocity and acceleration.
inline bool fromMsg(const geometry_msgs::Pose& pose, ControlReference* r) {
  *r = ControlReference();
  r->p_W = Vector3(pose.position.x, pose.position.y, pose.position.z);
  r->q_WB = Quaternion(pose.orientation.w, pose.orientation.x, pose.orientation.y, pose.orientation.z);
  return validReference(r);
}

// The first point of a trajectory (base_link pose, twist and acceleration in world); missing twist or
// acceleration arrays mean zero.
inline bool fromMsg(const trajectory_msgs::MultiDOFJointTrajectoryPoint& pt, ControlReference* r) {
  if (pt.transforms.empty()) return false;
  *r = ControlReference();
  const auto& t = pt.transforms[0];
  r->p_W = Vector3(t.translation.x, t.translation.y, t.translation.z);
  r->q_WB = Quaternion(t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z);
  if (!pt.velocities.empty()) {
    const auto& v = pt.velocities[0];
    r->v_W = Vector3(v.linear.x, v.linear.y, v.linear.z);
    r->omega_W = Vector3(v.angular.x, v.angular.y, v.angular.z);
  }
  if (!pt.accelerations.empty()) {
    const auto& a = pt.accelerations[0];
    r->a_W = Vector3(a.linear.x, a.linear.y, a.linear.z);
    r->alpha_W = Vector3(a.angular.x, a.angular.y, a.angular.z);
  }
  return validReference(r);
}

}  // namespace omav_inspection
