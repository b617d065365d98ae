// SPDX-License-Identifier: BSD-3-Clause
// The message conversions of nodelets/ (ros_conversions.h, reference_conversions.h, trajectory_conversions.h) on
// messages whose every field comes from the fuzzer: frames from the stack's names or arbitrary bytes, numbers
// mostly physical and sometimes absurd, arrays of any length up to 16, stamps anywhere in ROS time.
// Invariants: what a conversion accepts is finite, of the right frame and size, quaternions unit, rotor speeds
// non-negative, references inside the envelope; a refusal names a reason; an accepted trajectory builds, and its
// samples are finite at every time and equal the knots at their times.
#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "fuzz_input.h"
#include "omav_inspection/common/envelope.h"
#include "ros_conversions.h"
#include "trajectory_conversions.h"

using namespace omav_inspection;

namespace {

const Envelope& envelope() {
  static const Envelope e = envelopeFromYaml(YAML::LoadFile(fuzz::configPath("controller.yaml")), "controller.yaml");
  return e;
}

std::string frame(fuzz::Input& in) {
  static const char* const kFrames[] = {kWorldFrame, kBodyFrame, kToolFrame, kTofFrame, "", "World", "base_link "};
  const std::uint8_t tag = in.byte();
  if (tag < 224) return kFrames[tag % 7];
  std::string s(in.byte() % 12, '\0');
  for (char& c : s) c = static_cast<char>(in.byte());
  return s;
}

ros::Time stamp(fuzz::Input& in) {
  ros::Time t;
  t.sec = static_cast<std::uint32_t>(in.byte() | (in.byte() << 8) | (in.byte() << 16) | (in.byte() << 24));
  t.nsec = static_cast<std::uint32_t>(in.byte() | (in.byte() << 8) | (in.byte() << 16) | (in.byte() << 24));
  if (t.nsec >= 1000000000u) t.nsec %= 1000000000u;  // ros::Time normalises; a message could carry any
  return t;
}

void fill(fuzz::Input& in, geometry_msgs::Vector3& v, double scale) {
  v.x = in.value(scale), v.y = in.value(scale), v.z = in.value(scale);
}
void fill(fuzz::Input& in, geometry_msgs::Quaternion& q) {
  q.w = in.value(1.0), q.x = in.value(1.0), q.y = in.value(1.0), q.z = in.value(1.0);
}

bool unit(const Quaternion& q) { return std::abs(q.norm() - 1.0) < 1e-9; }

void odometry(fuzz::Input& in) {
  nav_msgs::Odometry m;
  m.header.frame_id = frame(in);
  m.child_frame_id = frame(in);
  m.pose.pose.position.x = in.value(100.0), m.pose.pose.position.y = in.value(100.0);
  m.pose.pose.position.z = in.value(100.0);
  fill(in, m.pose.pose.orientation);
  fill(in, m.twist.twist.linear, 10.0);
  fill(in, m.twist.twist.angular, 10.0);
  OdometryState s;
  const MsgCheck c = checkedFromMsg(m, &s);
  const bool framed = m.header.frame_id == kWorldFrame && m.child_frame_id == kBodyFrame;
  OMAV_FUZZ_CHECK((c == MsgCheck::kFrame) == !framed);
  if (c != MsgCheck::kOk) return;
  OMAV_FUZZ_CHECK(s.p_W.allFinite() && s.v_B.allFinite() && unit(s.q_WB));
  // the way back gives the same message numbers (the quaternion normalised)
  const nav_msgs::Odometry back = toMsg(s, m.header.stamp);
  OdometryState again;
  OMAV_FUZZ_CHECK(checkedFromMsg(back, &again) == MsgCheck::kOk);
  OMAV_FUZZ_CHECK(again.p_W == s.p_W && again.v_B == s.v_B && again.q_WB.coeffs().isApprox(s.q_WB.coeffs(), 1e-12));
}

void wrench(fuzz::Input& in) {
  geometry_msgs::WrenchStamped m;
  m.header.frame_id = frame(in);
  fill(in, m.wrench.force, 500.0);
  fill(in, m.wrench.torque, 100.0);
  Wrench w;
  const MsgCheck c = checkedFromMsg(m, kBodyFrame, &w);
  OMAV_FUZZ_CHECK((c == MsgCheck::kFrame) == (m.header.frame_id != kBodyFrame));
  if (c == MsgCheck::kOk) OMAV_FUZZ_CHECK(w.allFinite() && toWrench(toMsg(w)) == w);
}

void actuators(fuzz::Input& in) {
  Actuators m;
  m.angles.resize(in.byte() % 16);
  m.angular_velocities.resize(in.byte() % 16);
  for (double& a : m.angles) a = in.value(7.0);
  for (double& w : m.angular_velocities) w = in.value(1000.0);
  ActuatorState s;
  std::string why;
  const bool ok = fromMsg(m, &s, &why);
  if (m.angles.size() != 6u || m.angular_velocities.size() != 12u) OMAV_FUZZ_CHECK(!ok);
  if (!ok) {
    OMAV_FUZZ_CHECK(!why.empty());
    return;
  }
  OMAV_FUZZ_CHECK(s.tilt_rad.allFinite() && s.rotor_speed_rad_s.allFinite() && s.rotor_speed_rad_s.minCoeff() >= 0.0);
}

void pose(fuzz::Input& in) {
  geometry_msgs::Pose m;
  m.position.x = in.value(100.0), m.position.y = in.value(100.0), m.position.z = in.value(100.0);
  fill(in, m.orientation);
  ControlReference r;
  if (!fromMsg(m, &r)) return;
  OMAV_FUZZ_CHECK(r.p_W.allFinite() && unit(r.q_WB) && r.v_W.isZero() && r.a_W.isZero());
}

void trajectory(fuzz::Input& in) {
  trajectory_msgs::MultiDOFJointTrajectory m;
  m.header.stamp = stamp(in);
  ros::Duration t(in.byte() % 4, 0);
  m.points.resize(in.byte() % 9);
  for (auto& p : m.points) {
    const std::uint8_t step = in.byte();
    if (step < 200) {  // mostly increasing, sometimes anything
      t += ros::Duration(0, 1000000u * (1 + step % 100));
    } else {
      t.sec = static_cast<std::int32_t>(in.byte() | (in.byte() << 8) | (in.byte() << 16) | (in.byte() << 24));
      t.nsec = static_cast<std::int32_t>(in.byte() | (in.byte() << 8) | (in.byte() << 16) | (in.byte() << 24));
    }
    p.time_from_start = t;
    p.transforms.resize(in.byte() % 8 == 0 ? 0 : 1);
    for (auto& tf : p.transforms) {
      fill(in, tf.translation, 30.0);
      fill(in, tf.rotation);
    }
    p.velocities.resize(in.byte() % 3 == 0 ? 0 : 1);
    for (auto& v : p.velocities) fill(in, v.linear, 5.0), fill(in, v.angular, 5.0);
    p.accelerations.resize(in.byte() % 3 == 0 ? 0 : 1);
    for (auto& a : p.accelerations) fill(in, a.linear, 20.0), fill(in, a.angular, 50.0);
  }
  std::vector<TrajectoryKnot> knots;
  std::string problem;
  const bool ok = knotsFromMsg(m, envelope(), &knots, &problem);
  if (!ok) {
    OMAV_FUZZ_CHECK(!problem.empty());
    return;
  }
  OMAV_FUZZ_CHECK(knots.size() == m.points.size() && problem.empty());
  if (knots.empty()) return;
  for (const TrajectoryKnot& k : knots) OMAV_FUZZ_CHECK(withinEnvelope(envelope(), k.state) && unit(k.state.q_WB));
  const Trajectory traj(knots);  // knotsFromMsg validated it: must not throw
  for (const TrajectoryKnot& k : knots) {
    const ControlReference r = traj.sample(k.t_s);
    OMAV_FUZZ_CHECK((r.p_W - k.state.p_W).norm() <= 1e-6 * (1.0 + k.state.p_W.norm()));
  }
  for (int i = 0; i < 8; ++i) {
    const double at = knots.front().t_s - 0.5 + (knots.back().t_s - knots.front().t_s + 1.0) * in.byte() / 255.0;
    const ControlReference r = traj.sample(at);
    OMAV_FUZZ_CHECK(r.p_W.allFinite() && r.v_W.allFinite() && r.a_W.allFinite() && r.omega_W.allFinite() &&
                    r.alpha_W.allFinite() && unit(r.q_WB));
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Input in(data, size);
  while (!in.empty()) {
    switch (in.byte() % 5) {
      case 0:
        odometry(in);
        break;
      case 1:
        wrench(in);
        break;
      case 2:
        actuators(in);
        break;
      case 3:
        pose(in);
        break;
      default:
        trajectory(in);
        break;
    }
  }
  return 0;
}
