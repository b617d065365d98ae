// SPDX-License-Identifier: BSD-3-Clause
// SetpointShaper: the take-off and set-point jumps as minimum-jerk segments. Expected values come from outside
// the shaper: its velocity and acceleration are checked against central differences of its own positions and
// attitudes, the rest-to-rest duration against the minimum-jerk peak 1.875 d / T, the limits by sampling.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <string>

#include "omav_inspection/control/setpoint_shaper.h"
#include "test_helpers.h"

namespace omav_inspection {
namespace {

using test::near;
using test::refusal;

Quaternion yaw(double rad) { return Quaternion(Eigen::AngleAxisd(rad, Vector3::UnitZ())); }

// Peak speed, acceleration and angular rate over [t0, t1], and the largest mismatch between the shaper's
// velocity / acceleration / angular velocity and central differences of its own samples.
struct Survey {
  double v_peak = 0, a_peak = 0, w_peak = 0, v_mismatch = 0, a_mismatch = 0, w_mismatch = 0;
};
Survey survey(const SetpointShaper& s, double t0, double t1) {
  Survey out;
  const double h = 1e-4;
  for (double t = t0 + h; t < t1 - h; t += 0.004) {
    const ControlReference r = s.sample(t), before = s.sample(t - h), after = s.sample(t + h);
    out.v_peak = std::max(out.v_peak, r.v_W.norm());
    out.a_peak = std::max(out.a_peak, r.a_W.norm());
    out.w_peak = std::max(out.w_peak, r.omega_W.norm());
    out.v_mismatch = std::max(out.v_mismatch, (r.v_W - (after.p_W - before.p_W) / (2 * h)).norm());
    out.a_mismatch = std::max(out.a_mismatch, (r.a_W - (after.v_W - before.v_W) / (2 * h)).norm());
    // world angular velocity from the attitude: log(q(t+h) q(t-h)^-1) / 2h
    const Eigen::AngleAxisd turn(after.q_WB * before.q_WB.conjugate());
    out.w_mismatch = std::max(out.w_mismatch, (r.omega_W - turn.angle() * turn.axis() / (2 * h)).norm());
  }
  return out;
}

TEST(SetpointShaper, TakeOffIsOneMinimumJerkSegmentWithinTheLimits) {
  SetpointShaperParams p;  // 0.5 m/s, 0.5 m/s^2, 0.5 rad/s
  SetpointShaper s(p);
  s.reset(Vector3(0, 0, 0.2), yaw(0.0), 2.0);
  s.setTarget(Vector3(0, 0, 1.2), yaw(0.0), 2.0);
  // rest to rest over 1 m: the speed limit decides, T = 1.875 * 1 / 0.5 = 3.75 s (acceleration: sqrt(5.77 / 0.5)
  // = 3.40 s), so the peak speed is exactly the limit, at mid-segment
  EXPECT_NEAR(s.segmentEnd_s(), 2.0 + 3.75, 1e-9);
  EXPECT_NEAR(s.sample(2.0 + 3.75 / 2).v_W.z(), 0.5, 1e-9);
  EXPECT_NEAR(s.sample(2.0 + 3.75 / 2).p_W.z(), 0.7, 1e-9);  // half way by symmetry
  // boundary conditions: at rest at both ends, exactly at the target afterwards
  EXPECT_TRUE(near(s.sample(2.0).p_W, Vector3(0, 0, 0.2), 1e-12));
  EXPECT_TRUE(near(s.sample(2.0).v_W, Vector3::Zero(), 1e-12));
  EXPECT_TRUE(near(s.sample(5.75 - 1e-9).v_W, Vector3::Zero(), 1e-6));
  EXPECT_TRUE(near(s.sample(5.75 - 1e-9).a_W, Vector3::Zero(), 1e-6));
  EXPECT_TRUE(near(s.sample(9.0).p_W, Vector3(0, 0, 1.2), 0.0));
  EXPECT_TRUE(near(s.sample(1.0).p_W, Vector3(0, 0, 0.2), 1e-12));  // before the segment: its start
  const Survey v = survey(s, 2.0, 6.0);
  EXPECT_LE(v.v_peak, 0.5 + 1e-9);
  EXPECT_LE(v.a_peak, 0.5 + 1e-9);
  EXPECT_LT(v.v_mismatch, 1e-6);
  EXPECT_LT(v.a_mismatch, 1e-5);
}

TEST(SetpointShaper, ShortHopsAreLimitedByAccelerationAndTurnsByTheRate) {
  SetpointShaper s(SetpointShaperParams{});
  s.reset(Vector3::Zero(), yaw(0.0), 0.0);
  // 0.1 m: speed gives 0.375 s, acceleration sqrt(5.7735 * 0.1 / 0.5) = 1.0746 s, which decides
  s.setTarget(Vector3(0.1, 0, 0), yaw(0.0), 0.0);
  EXPECT_NEAR(s.segmentEnd_s(), std::sqrt(5.7735026918962576 * 0.1 / 0.5), 1e-9);
  // 1.5 rad of yaw at 0.5 rad/s: 1.875 * 1.5 / 0.5 = 5.625 s
  s.setTarget(Vector3(0.1, 0, 0), yaw(1.5), 10.0);
  EXPECT_NEAR(s.segmentEnd_s(), 10.0 + 5.625, 1e-9);
  const Survey v = survey(s, 10.0, 16.0);
  EXPECT_NEAR(v.w_peak, 0.5, 1e-3);
  EXPECT_LT(v.w_mismatch, 1e-5);
  EXPECT_NEAR(s.sample(10.0 + 5.625 / 2).q_WB.angularDistance(yaw(0.75)), 0.0, 1e-9);
  EXPECT_NEAR(s.sample(20.0).q_WB.angularDistance(yaw(1.5)), 0.0, 1e-12);
  // the shorter way round: from 1.5 rad to -2.5 rad is 2.28 rad through pi, not 4 rad
  s.setTarget(Vector3(0.1, 0, 0), yaw(-2.5), 20.0);
  EXPECT_NEAR(s.segmentEnd_s(), 20.0 + 1.875 * (2 * M_PI - 4.0) / 0.5, 1e-9);
}

TEST(SetpointShaper, ANewSetPointMidSegmentKeepsPositionVelocityAndAccelerationContinuous) {
  SetpointShaper s(SetpointShaperParams{});
  s.reset(Vector3::Zero(), yaw(0.0), 0.0);
  s.setTarget(Vector3(2, 0, 1), yaw(0.0), 0.0);
  const ControlReference before = s.sample(1.3);
  ASSERT_GT(before.v_W.norm(), 0.1);
  ASSERT_GT(before.a_W.norm(), 0.05);
  s.setTarget(Vector3(-1, 1, 1), yaw(0.0), 1.3);  // turn round mid-flight
  const ControlReference after = s.sample(1.3);
  EXPECT_TRUE(near(after.p_W, before.p_W, 1e-12));
  EXPECT_TRUE(near(after.v_W, before.v_W, 1e-12));
  EXPECT_TRUE(near(after.a_W, before.a_W, 1e-12));
  const Survey v = survey(s, 1.3, s.segmentEnd_s() + 0.5);
  EXPECT_LE(v.v_peak, 0.5 * 1.0001);
  EXPECT_LE(v.a_peak, 0.5 * 1.0001);
  EXPECT_LT(v.v_mismatch, 1e-6);
  EXPECT_TRUE(near(s.sample(s.segmentEnd_s() + 1.0).p_W, Vector3(-1, 1, 1), 0.0));
  // an older time than the last set point is the last set point's time: the reference never runs backwards
  const double end = s.segmentEnd_s();
  s.setTarget(Vector3(-1, 1, 1), yaw(0.0), 0.5);
  EXPECT_GE(s.segmentEnd_s(), 1.3);
  EXPECT_LE(s.segmentEnd_s(), end + 1e-9);
}

TEST(SetpointShaper, DisabledIsAStep) {
  SetpointShaperParams p;
  p.max_speed_m_s = p.max_acceleration_m_s2 = p.max_rotation_rate_rad_s = 0.0;
  SetpointShaper s(p);
  s.reset(Vector3::Zero(), yaw(0.0), 0.0);
  s.setTarget(Vector3(0, 0, 1), yaw(0.3), 1.0);
  EXPECT_TRUE(near(s.sample(1.0).p_W, Vector3(0, 0, 1), 0.0));
  EXPECT_NEAR(s.sample(1.0).q_WB.angularDistance(yaw(0.3)), 0.0, 1e-12);
  EXPECT_TRUE(near(s.sample(1.0).v_W, Vector3::Zero(), 0.0));
  // a target before any reset starts at rest there
  SetpointShaper fresh(SetpointShaperParams{});
  EXPECT_FALSE(fresh.initialized());
  fresh.setTarget(Vector3(1, 2, 3), yaw(0.0), 4.0);
  EXPECT_TRUE(near(fresh.sample(4.0).p_W, Vector3(1, 2, 3), 0.0));
}

TEST(SetpointShaper, ParametersAreRefusedNamingTheField) {
  const YAML::Node ok =
      YAML::Load("setpoint_shaping: {max_speed_m_s: 0.5, max_acceleration_m_s2: 0.5, max_rotation_rate_rad_s: 0.5}");
  EXPECT_NO_THROW(setpointShaperParamsFromYaml(ok, "controller.yaml"));
  const char* bad[][2] = {
      {"{max_speed_m_s: .nan, max_acceleration_m_s2: 0.5, max_rotation_rate_rad_s: 0.5}", "max_speed_m_s"},
      {"{max_speed_m_s: 0.5, max_acceleration_m_s2: 0.0, max_rotation_rate_rad_s: 0.5}", "max_acceleration_m_s2"},
      {"{max_speed_m_s: 0.0, max_acceleration_m_s2: 0.5, max_rotation_rate_rad_s: 0.0}", "max_acceleration_m_s2"},
      {"{max_speed_m_s: 50.0, max_acceleration_m_s2: 0.5, max_rotation_rate_rad_s: 0.5}", "max_speed_m_s = 50"},
      {"{max_speed_m_s: 0.5, max_acceleration_m_s2: 0.5, max_rotation_rate_rad_s: -1}", "max_rotation_rate_rad_s"},
      {"{max_speed_m_s: 0.5, max_acceleration_m_s2: 0.5}", "max_rotation_rate_rad_s"},
  };
  for (const auto& b : bad) {
    YAML::Node root;
    root["setpoint_shaping"] = YAML::Load(b[0]);
    const std::string msg = refusal([&] { setpointShaperParamsFromYaml(root, "controller.yaml"); });
    EXPECT_NE(msg.find(b[1]), std::string::npos) << b[0] << " -> " << msg;
    EXPECT_NE(msg.find("controller.yaml"), std::string::npos) << msg;
  }
}

}  // namespace
}  // namespace omav_inspection
