// SPDX-License-Identifier: BSD-3-Clause
// Message <-> core conversions and input checks shared by the nodelets (the ROS side of the seam).
#pragma once

#include <geometry_msgs/Point.h>
#include <geometry_msgs/WrenchStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>

#include <cmath>
#include <string>

#include "omav_inspection/Actuators.h"
#include "omav_inspection/common/types.h"

namespace omav_inspection {

// Frame names (README.md, "Frames and time").
constexpr const char* kWorldFrame = "world";
constexpr const char* kBodyFrame = "base_link";
constexpr const char* kToolFrame = "tool";
constexpr const char* kTofFrame = "tof";

// A point in whatever frame the caller's message says (markers, estimates).
inline geometry_msgs::Point toPoint(const Vector3& v) {
  geometry_msgs::Point p;
  p.x = v.x(), p.y = v.y(), p.z = v.z();
  return p;
}

inline Wrench toWrench(const geometry_msgs::Wrench& m) {
  Wrench w;
  w << m.force.x, m.force.y, m.force.z, m.torque.x, m.torque.y, m.torque.z;
  return w;
}

inline geometry_msgs::Wrench toMsg(const Wrench& w) {
  geometry_msgs::Wrench m;
  m.force.x = w[0];
  m.force.y = w[1];
  m.force.z = w[2];
  m.torque.x = w[3];
  m.torque.y = w[4];
  m.torque.z = w[5];
  return m;
}

inline void toMsg(const ActuatorState& s, Actuators* m) {
  m->angles.assign(s.tilt_rad.data(), s.tilt_rad.data() + kNumGroups);
  m->angular_velocities.assign(s.rotor_speed_rad_s.data(), s.rotor_speed_rad_s.data() + kNumRotors);
}

// Odometry as the stack uses it: world pose of base_link and its body-frame twist [v_B; omega_B].
struct OdometryState {
  Vector3 p_W = Vector3::Zero();
  Quaternion q_WB = Quaternion::Identity();  // normalised
  Twist v_B = Twist::Zero();
};

// What an input check found: a message is acted on only if kOk.
enum class MsgCheck { kOk, kFrame, kInvalid };

// kFrame unless the pose is world -> base_link (header.frame_id world, child_frame_id base_link); kInvalid
// unless the pose and twist are finite and the quaternion is not degenerate (it is normalised here).
inline MsgCheck checkedFromMsg(const nav_msgs::Odometry& m, OdometryState* s) {
  if (m.header.frame_id != kWorldFrame || m.child_frame_id != kBodyFrame) return MsgCheck::kFrame;
  const auto& p = m.pose.pose;
  const auto& t = m.twist.twist;
  s->p_W = Vector3(p.position.x, p.position.y, p.position.z);
  s->q_WB = Quaternion(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z);
  s->v_B << t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z;
  const double qn = s->q_WB.norm();
  if (!s->p_W.allFinite() || !s->v_B.allFinite() || !std::isfinite(qn) || qn < 0.5) return MsgCheck::kInvalid;
  s->q_WB.normalize();
  return MsgCheck::kOk;
}

inline bool fromMsg(const nav_msgs::Odometry& m, OdometryState* s) { return checkedFromMsg(m, s) == MsgCheck::kOk; }

// kFrame unless the wrench is in `frame`; kInvalid unless finite.
inline MsgCheck checkedFromMsg(const geometry_msgs::WrenchStamped& m, const char* frame, Wrench* w) {
  if (m.header.frame_id != frame) return MsgCheck::kFrame;
  *w = toWrench(m.wrench);
  return w->allFinite() ? MsgCheck::kOk : MsgCheck::kInvalid;
}

// The inverse: world pose of base_link and its body-frame twist as nav_msgs/Odometry (world -> base_link).
inline nav_msgs::Odometry toMsg(const OdometryState& s, const ros::Time& stamp) {
  nav_msgs::Odometry m;
  m.header.stamp = stamp;
  m.header.frame_id = kWorldFrame;
  m.child_frame_id = kBodyFrame;
  m.pose.pose.position.x = s.p_W.x();
  m.pose.pose.position.y = s.p_W.y();
  m.pose.pose.position.z = s.p_W.z();
  m.pose.pose.orientation.w = s.q_WB.w();
  m.pose.pose.orientation.x = s.q_WB.x();
  m.pose.pose.orientation.y = s.q_WB.y();
  m.pose.pose.orientation.z = s.q_WB.z();
  auto& t = m.twist.twist;
  t.linear.x = s.v_B[0], t.linear.y = s.v_B[1], t.linear.z = s.v_B[2];
  t.angular.x = s.v_B[3], t.angular.y = s.v_B[4], t.angular.z = s.v_B[5];
  return m;
}

// False (and the reason) unless the message has 6 finite angles and 12 finite, non-negative speeds.
inline bool fromMsg(const Actuators& m, ActuatorState* s, std::string* why) {
  if (m.angles.size() != static_cast<size_t>(kNumGroups) ||
      m.angular_velocities.size() != static_cast<size_t>(kNumRotors)) {
    *why = "wrong size: " + std::to_string(m.angles.size()) + " angles, " +
           std::to_string(m.angular_velocities.size()) + " speeds (need 6 and 12)";
    return false;
  }
  for (int g = 0; g < kNumGroups; ++g) s->tilt_rad[g] = m.angles[g];
  for (int i = 0; i < kNumRotors; ++i) s->rotor_speed_rad_s[i] = m.angular_velocities[i];
  if (!s->tilt_rad.allFinite() || !s->rotor_speed_rad_s.allFinite() || s->rotor_speed_rad_s.minCoeff() < 0.0) {
    *why = "non-finite or negative value";
    return false;
  }
  return true;
}

}  // namespace omav_inspection
