// SPDX-License-Identifier: BSD-3-Clause
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "omav_inspection/allocation/actuator_predictor.h"
#include "omav_inspection/allocation/allocator.h"
#include "test_helpers.h"

using namespace omav_inspection;  // NOLINT: test file
using omav_inspection::test::near;
using omav_inspection::test::wrench;

namespace {

Allocator::Params staticParams() {
  Allocator::Params p;
  p.rate_limit = false;
  return p;
}

double groupThrust(const VehicleModel& v, const ActuatorState& s, int g) {
  return v.thrust_coefficient_n_s2 *
         (std::pow(s.rotor_speed_rad_s[2 * g], 2) + std::pow(s.rotor_speed_rad_s[2 * g + 1], 2));
}

// m g = 4.75 * 9.81 = 46.5975 N; per group 7.76625 N; per rotor 3.883125 N; w = sqrt(3.883125 / 1e-5) = 623.147 rad/s.
constexpr double kHoverGroupN = 7.76625;
constexpr double kHoverRotorSpeed = 623.147;

}  // namespace

TEST(Allocation, HoverIsVerticalWithEqualGroups) {
  const VehicleModel v;
  Allocator alloc(v, staticParams());
  const AllocationResult r = alloc.allocate(wrench(0, 0, 46.5975, 0, 0, 0), 0.004);
  for (int g = 0; g < kNumGroups; ++g) {
    EXPECT_NEAR(r.command.tilt_rad[g], 0.0, 1e-12) << "group " << g;
    EXPECT_NEAR(groupThrust(v, r.command, g), kHoverGroupN, 1e-9);
  }
  for (int i = 0; i < kNumRotors; ++i) EXPECT_NEAR(r.command.rotor_speed_rad_s[i], kHoverRotorSpeed, 1e-3);
  EXPECT_FALSE(r.saturated());
}

TEST(Allocation, PureYawTorqueTiltsEveryGroupEqually) {
  // Yaw can only come from lateral forces: each group's lateral l gives torque p_g x (l e_t) = 0.3 l z_b and
  // the six e_t cancel in force. tau_z = 1.8 N m -> 6 * 0.3 * l = 1.8 -> l = 1 N per group.
  // With hover: tilt = atan2(1, 7.76625) = 0.128055 rad, thrust = sqrt(7.76625^2 + 1) = 7.83037 N.
  const VehicleModel v;
  Allocator alloc(v, staticParams());
  const AllocationResult r = alloc.allocate(wrench(0, 0, 46.5975, 0, 0, 1.8), 0.004);
  for (int g = 0; g < kNumGroups; ++g) {
    EXPECT_NEAR(r.command.tilt_rad[g], 0.128055, 1e-5) << "group " << g;
    EXPECT_NEAR(groupThrust(v, r.command, g), 7.83037, 1e-4);
  }
  // Alone (no hover): every group lateral, tilt +90 deg, 1 N (above the 0.45 N idle thrust).
  alloc.reset();
  const AllocationResult yaw = alloc.allocate(wrench(0, 0, 0, 0, 0, 1.8), 0.004);
  for (int g = 0; g < kNumGroups; ++g) {
    EXPECT_NEAR(yaw.command.tilt_rad[g], M_PI / 2.0, 1e-9);
    EXPECT_NEAR(groupThrust(v, yaw.command, g), 1.0, 1e-9);
  }
}

TEST(Allocation, PureLateralForceByHand) {
  // F_x = 6 N at hover. Lateral forces l_g solve sum l_g e_t,g = (6, 0) and sum l_g = 0 (no yaw) with minimum
  // norm: l_g = lambda . e_t,g with sum e_t e_t^T = 3 I -> lambda = (2, 0), l_g = -2 sin(gamma_g).
  // gamma = 30, 90, ..., 330 deg -> l = (-1, -2, -1, 1, 2, 1) N; vertical stays 7.76625 N per group.
  const VehicleModel v;
  Allocator alloc(v, staticParams());
  const AllocationResult r = alloc.allocate(wrench(6, 0, 46.5975, 0, 0, 0), 0.004);
  const double lateral[kNumGroups] = {-1, -2, -1, 1, 2, 1};
  for (int g = 0; g < kNumGroups; ++g) {
    EXPECT_NEAR(r.command.tilt_rad[g], std::atan2(lateral[g], kHoverGroupN), 1e-9) << "group " << g;
    EXPECT_NEAR(groupThrust(v, r.command, g), std::hypot(lateral[g], kHoverGroupN), 1e-9);
  }
}

TEST(Allocation, RandomFeasibleWrenchesRoundTrip) {
  const VehicleModel v;
  Allocator alloc(v, staticParams());
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> force(-12.0, 12.0), torque(-2.5, 2.5);
  for (int i = 0; i < 1000; ++i) {
    const Wrench w = wrench(force(rng), force(rng), 46.5975 + force(rng), torque(rng), torque(rng), torque(rng));
    const AllocationResult r = alloc.allocate(w, 0.004);
    ASSERT_FALSE(r.saturated()) << "case " << i;
    EXPECT_TRUE(near(forwardWrench(v, r.command), w, 1e-9)) << "case " << i;
    EXPECT_TRUE(near(r.achieved_B, w, 1e-9)) << "case " << i;
  }
}

// Priority when infeasible: the weight share (the force along world up, at most m g = 46.5975 N), then the
// torque, then the rest of the force. Level vehicle: up is z_b.
TEST(Allocation, InfeasibleForceKeepsWeightThenTorqueAndLimits) {
  const VehicleModel v;
  Allocator alloc(v, staticParams());
  const Wrench w = wrench(80, -30, 60, 1.0, -0.5, 2.0);  // 106 N: far above what 6 x 20 N can give sideways
  const AllocationResult r = alloc.allocate(w, 0.004);
  ASSERT_TRUE(r.saturated());
  EXPECT_DOUBLE_EQ(r.weight_scale, 1.0);
  EXPECT_DOUBLE_EQ(r.torque_scale, 1.0);
  EXPECT_LT(r.force_scale, 1.0);
  EXPECT_GT(r.force_scale, 0.0);
  double max_group = 0.0;
  for (int g = 0; g < kNumGroups; ++g) {
    const double f = groupThrust(v, r.command, g);
    EXPECT_LE(f, v.groupThrustMax_n() + 1e-9);
    EXPECT_GE(f, v.groupThrustMin_n() - 1e-9);
    max_group = std::max(max_group, f);
  }
  for (int i = 0; i < kNumRotors; ++i) {
    EXPECT_LE(r.command.rotor_speed_rad_s[i], v.rotor_speed_max_rad_s + 1e-9);
    EXPECT_GE(r.command.rotor_speed_rad_s[i], v.rotor_speed_min_rad_s - 1e-9);
  }
  EXPECT_NEAR(max_group, v.groupThrustMax_n(), 1e-6);            // as much force as possible: one group at its limit
  EXPECT_TRUE(near(r.achieved_B.tail<3>(), w.tail<3>(), 1e-9));  // torque kept
  // Force: the weight share m g along z, plus the scaled rest (80, -30, 60 - m g); |rest| = 86.5 N is beyond
  // the 120 - 46.6 N the actuators have left, so the envelope shortened it first.
  const Vector3 weight(0, 0, 4.75 * 9.81);
  const Vector3 rest = w.head<3>() - weight;
  EXPECT_NEAR(r.envelope_force_scale, (120.0 - weight.z()) / rest.norm(), 1e-12);
  EXPECT_TRUE(near(r.achieved_B.head<3>(), weight + r.force_scale * r.envelope_force_scale * rest, 1e-9));
  EXPECT_GE(r.achieved_B[2], weight.z() - 1e-9);
}

// 50 N m of yaw with the weight held: each group keeps 46.5975 / 6 N vertical, the rest of its 20 N goes
// lateral: yaw = 6 x sqrt(20^2 - 7.766^2) x 0.3 m = 33.17 N m (it was 36 N m with no lift at all).
TEST(Allocation, InfeasibleTorqueIsScaledOnTopOfTheWeight) {
  const VehicleModel v;
  Allocator alloc(v, staticParams());
  const double weight = 4.75 * 9.81;
  const AllocationResult r = alloc.allocate(wrench(0, 0, weight, 0, 0, 50.0), 0.004);
  const double yaw_max = 6.0 * std::sqrt(20.0 * 20.0 - (weight / 6.0) * (weight / 6.0)) * 0.3;
  EXPECT_DOUBLE_EQ(r.weight_scale, 1.0);
  EXPECT_NEAR(r.envelope_torque_scale, 36.0 / 50.0, 1e-12) << "50 N m is beyond 6 f_max arm_length = 36 N m";
  EXPECT_NEAR(r.torque_scale, yaw_max / 36.0, 1e-9);
  EXPECT_NEAR(r.achieved_B[5], yaw_max, 1e-6);
  EXPECT_NEAR(r.achieved_B[2], weight, 1e-6);
  for (int g = 0; g < kNumGroups; ++g) EXPECT_LE(groupThrust(v, r.command, g), v.groupThrustMax_n() + 1e-9);
}

// Issue 8: 20 N m of roll (beyond the actuators with the weight held) dropped all force, the vehicle fell.
// Now the lift stays at m g, the roll torque is as large as fits, nothing else appears.
TEST(Allocation, TwentyNewtonMetresOfRollKeepTheLift) {
  const VehicleModel v;
  Allocator alloc(v, staticParams());
  const double weight = 4.75 * 9.81;
  const AllocationResult r = alloc.allocate(wrench(0, 0, weight, 20.0, 0, 0), 0.004);
  ASSERT_TRUE(r.saturated());
  EXPECT_DOUBLE_EQ(r.weight_scale, 1.0);
  EXPECT_GT(r.torque_scale, 0.3);
  EXPECT_LT(r.torque_scale, 1.0);
  EXPECT_NEAR(r.achieved_B[2], weight, 1e-6);
  EXPECT_NEAR(r.achieved_B[3], 20.0 * r.torque_scale, 1e-6);
  EXPECT_TRUE(near(Vector3(r.achieved_B[0], r.achieved_B[1], r.achieved_B[4]), Vector3::Zero(), 1e-6));
  EXPECT_NEAR(r.achieved_B[5], 0.0, 1e-6);
  // Vertical force from the command itself: sum of 2 k_f w^2 cos(tilt) over the groups.
  double vertical = 0.0;
  for (int g = 0; g < kNumGroups; ++g) vertical += groupThrust(v, r.command, g) * std::cos(r.command.tilt_rad[g]);
  EXPECT_NEAR(vertical, weight, 1e-6);
}

// A 1 km reference jump: the controller's position error is clamped, but its force (342 N sideways at
// 4.75 kg x 72 N/m x 1 m) is still far beyond the actuators; it desaturated to 31 N of lift. Now the lift is
// m g and the sideways force is what remains. Tilted vehicle: up_B is world z seen from a 20 deg roll.
TEST(Allocation, FarReferenceKeepsTheWeightAlongWorldUp) {
  const VehicleModel v;
  Allocator alloc(v, staticParams());
  const double weight = 4.75 * 9.81;
  const Vector3 up_B(0.0, std::sin(20.0 * M_PI / 180.0), std::cos(20.0 * M_PI / 180.0));  // R_WB^T e_z, roll 20 deg
  const Vector3 sideways = 342.0 * Vector3(1, 0, 0);
  const Wrench w = wrench(sideways.x() + weight * up_B.x(), weight * up_B.y(), weight * up_B.z(), 0, 0, 0);
  const AllocationResult r = alloc.allocate(w, 0.004, up_B);
  ASSERT_TRUE(r.saturated());
  EXPECT_DOUBLE_EQ(r.weight_scale, 1.0);
  EXPECT_NEAR(r.achieved_B.head<3>().dot(up_B), weight, 1e-6) << "lift along world up = m g";
  EXPECT_GT(r.achieved_B[0], 10.0) << "what remains goes toward the reference";
  // A non-finite attitude counts as level: the weight share is then the request's z component, kept.
  const AllocationResult level = alloc.allocate(w, 0.004, Vector3(NAN, 0, 1));
  EXPECT_TRUE(level.command.rotor_speed_rad_s.allFinite());
  EXPECT_NEAR(level.achieved_B[2], w[2], 1e-6);
}

// Review of issue 8: with the tilt rate limit on, a saturated 342 N sideways request held for 1 s tilts the
// groups to about +-1.17 rad; reversing it to -342 N made the groups swing back through zero while giving only
// v cos^2(tilt) of vertical force: 1.5 N of lift for 80 samples. Every sample must keep the weight share.
TEST(Allocation, SwingingBackAfterSaturationKeepsTheLift) {
  const VehicleModel v;
  Allocator alloc(v, Allocator::Params{});  // rate limited, as flown
  const double weight = 4.75 * 9.81;
  auto vertical = [&](const AllocationResult& r) {
    double fz = 0.0;  // sum of 2 k_f w^2 cos(tilt): from the command, not from the allocator's bookkeeping
    for (int g = 0; g < kNumGroups; ++g) fz += groupThrust(v, r.command, g) * std::cos(r.command.tilt_rad[g]);
    return fz;
  };
  double lowest = 1e9;
  for (int k = 0; k < 250; ++k)
    lowest = std::min(lowest, vertical(alloc.allocate(wrench(342, 0, weight, 0, 0, 0), 0.004)));
  double max_tilt = 0.0;
  for (int g = 0; g < kNumGroups; ++g) max_tilt = std::max(max_tilt, std::abs(alloc.tilt()[g]));
  EXPECT_GT(max_tilt, 1.0) << "the groups did not tilt far: the case is not exercised";
  for (int k = 0; k < 250; ++k)
    lowest = std::min(lowest, vertical(alloc.allocate(wrench(-342, 0, weight, 0, 0, 0), 0.004)));
  EXPECT_GE(lowest, weight - 1e-6) << "lift below the weight while the tilts moved";
  // The failsafe right after a saturation: 0.9 m g, no torque; the lift must be there at once.
  for (int k = 0; k < 250; ++k) alloc.allocate(wrench(342, 0, weight, 0, 0, 0), 0.004);
  for (int k = 0; k < 100; ++k)
    EXPECT_GE(vertical(alloc.allocate(wrench(0, 0, 0.9 * weight, 0, 0, 0), 0.004)), 0.9 * weight - 1e-6) << k;
}

// A dt the caller got wrong cannot lift the tilt rate limit (fuzz_allocator found that NaN, Inf or 1e308 did): a
// non-finite dt counts as nominal_dt_s, a negative one as 0, a long one as max_dt_s.
TEST(Allocation, AnAbsurdDtKeepsTheTiltRateLimit) {
  const VehicleModel v;
  const Allocator::Params p;
  const Wrench lateral = wrench(15.0, 0.0, 46.5975, 0, 0, 0);  // tilts the groups by up to ~0.6 rad
  struct Case {
    double dt_s, allowed_s;
  };
  for (const Case c : {Case{std::nan(""), p.nominal_dt_s}, Case{INFINITY, p.nominal_dt_s},
                       Case{-INFINITY, p.nominal_dt_s}, Case{1e308, p.max_dt_s}, Case{-1.0, 0.0}, Case{0.05, 0.05}}) {
    Allocator alloc(v, p);
    const AllocationResult r = alloc.allocate(lateral, c.dt_s);
    const double step = r.command.tilt_rad.cwiseAbs().maxCoeff();
    EXPECT_LE(step, v.tilt_rate_max_rad_s * c.allowed_s + 1e-12) << "dt " << c.dt_s;
    if (c.allowed_s > 0.0) {
      EXPECT_GT(step, 0.5 * v.tilt_rate_max_rad_s * c.allowed_s) << "dt " << c.dt_s;
    }
  }
}

TEST(Allocation, SweepThroughSignChangesNeverJumpsATilt) {
  const VehicleModel v;
  Allocator alloc(v, Allocator::Params{});
  const double dt = 0.004;
  const double max_step = v.tilt_rate_max_rad_s * dt + 1e-12;
  TiltAngles previous = alloc.tilt();
  // 1) lateral force circling twice; 2) F_x through zero; 3) thrust reversal (ceiling: groups flip past 90 deg).
  for (int k = 0; k < 6000; ++k) {
    Wrench w;
    if (k < 2000) {
      const double a = 4.0 * M_PI * k / 2000.0;
      w = wrench(15.0 * std::cos(a), 15.0 * std::sin(a), 46.5975, 0, 0, 0);
    } else if (k < 4000) {
      w = wrench(-15.0 + 30.0 * (k - 2000) / 2000.0, 0, 46.5975, 0, 0, 0.3);
    } else {
      w = wrench(1.0, 0.0, 46.5975 * std::cos(M_PI * (k - 4000) / 2000.0), 0, 0, 0);
    }
    const AllocationResult r = alloc.allocate(w, dt);
    // What the allocator reports as achieved is the forward model of what it commands (lagging tilts, clamps).
    ASSERT_TRUE(near(r.achieved_B, forwardWrench(v, r.command), 1e-9)) << "step " << k;
    for (int g = 0; g < kNumGroups; ++g) {
      ASSERT_LE(std::abs(r.command.tilt_rad[g] - previous[g]), max_step) << "step " << k << " group " << g;
      ASSERT_GE(r.command.tilt_rad[g], v.tilt_min_rad);
      ASSERT_LE(r.command.tilt_rad[g], v.tilt_max_rad);
    }
    previous = r.command.tilt_rad;
  }
  // The thrust-reversal phase ends pointing the groups "down" in the body frame, on target: the last request is
  // F_x = 1 N, F_z = m g cos(pi 1999/2000) = -46.5974 N, so (PureLateralForceByHand scaled to 1 N) each group's
  // vertical is F_z / 6 and its lateral -sin(gamma_g) / 3: cos(tilt) = -0.99977 or -0.99908, |tilt| near pi.
  const double last_vertical = 46.5975 * std::cos(M_PI * 1999.0 / 2000.0) / 6.0;
  for (int g = 0; g < kNumGroups; ++g) {
    const double lateral = -std::sin(v.groupAzimuth(g)) / 3.0;
    const double magnitude = std::hypot(last_vertical, lateral);
    EXPECT_NEAR(std::cos(previous[g]), last_vertical / magnitude, 1e-9) << "group " << g;
    EXPECT_NEAR(std::sin(previous[g]), lateral / magnitude, 1e-9) << "group " << g;
  }
  Wrench inverted = wrench(0, 0, -46.5975, 0, 0, 0);
  for (int k = 0; k < 500; ++k) alloc.allocate(inverted, dt);
  const AllocationResult r = alloc.allocate(inverted, dt);
  EXPECT_TRUE(near(r.achieved_B, inverted, 1e-6));
}

TEST(Allocation, NearZeroGroupForceHoldsTilt) {
  const VehicleModel v;
  Allocator alloc(v, staticParams());
  TiltAngles start = TiltAngles::Constant(0.7);
  alloc.reset(start);
  const AllocationResult r = alloc.allocate(Wrench::Zero(), 0.004);
  EXPECT_EQ(r.held_groups, kNumGroups);
  EXPECT_TRUE(near(r.command.tilt_rad, start, 0.0));
  for (int i = 0; i < kNumRotors; ++i) EXPECT_NEAR(r.command.rotor_speed_rad_s[i], v.rotor_speed_min_rad_s, 1e-9);
}

TEST(ActuatorPredictor, DelayThenFirstOrderLag) {
  VehicleModel v;
  v.command_delay_s = 0.004;
  v.rotor_time_constant_s = 0.03;
  ActuatorPredictor p(v);
  ActuatorState start;
  start.rotor_speed_rad_s.setConstant(500.0);
  p.reset(start);
  ActuatorState cmd = start;
  cmd.rotor_speed_rad_s.setConstant(600.0);
  cmd.tilt_rad.setConstant(0.012);  // one rate-limited step: 3 rad/s * 4 ms
  // Sample 0: the command is in flight (one sample of delay), nothing moves.
  EXPECT_DOUBLE_EQ(p.step(cmd, 0.004).rotor_speed_rad_s[0], 500.0);
  // Sample 1: the actuators follow it; midpoint of the interval: 500 + 100 (1 - e^{-0.002/0.03}) = 506.449.
  const ActuatorState& s1 = p.step(cmd, 0.004);
  EXPECT_NEAR(s1.rotor_speed_rad_s[0], 506.449, 1e-3);
  EXPECT_NEAR(s1.tilt_rad[0], 0.006, 1e-12);
  // After n more intervals of 4 ms the end state is 600 - 100 e^{-0.004 (n+1)/0.03}; check n = 9: e^{-4/3}.
  for (int k = 0; k < 9; ++k) p.step(cmd, 0.004);
  EXPECT_NEAR(p.state().rotor_speed_rad_s[5], 600.0 - 100.0 * std::exp(-0.04 / 0.03), 1e-9);
  EXPECT_NEAR(p.state().tilt_rad[3], 0.012, 1e-12);
}

// Issue 8's worst fault: one wrench of 1.7e308 in every component put NaN into later commands for good.
// Any request gives finite commands within the limits, and the next ordinary request is answered exactly as
// by an allocator that never saw the absurd one (nothing stored is poisoned).
TEST(Allocation, AbsurdRequestsGiveFiniteLimitedCommandsAndPoisonNothing) {
  const VehicleModel v;
  Allocator alloc(v, Allocator::Params());  // with the tilt rate limit, as in flight
  Allocator fresh(v, Allocator::Params());
  const double huge = 1.7e308, inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const Wrench& w :
       {wrench(huge, huge, huge, huge, huge, huge), wrench(-huge, 0, huge, 0, -huge, 0), wrench(0, 0, inf, 0, 0, 0),
        wrench(nan, 0, 46.6, 0, 0, 0), wrench(1e200, 1e-300, 0, 0, 0, 1)}) {
    const AllocationResult r = alloc.allocate(w, 0.004);
    EXPECT_TRUE(r.request_limited) << w.transpose();
    EXPECT_TRUE(r.command.tilt_rad.allFinite() && r.command.rotor_speed_rad_s.allFinite()) << w.transpose();
    EXPECT_GE(r.command.rotor_speed_rad_s.minCoeff(), v.rotor_speed_min_rad_s);
    EXPECT_LE(r.command.rotor_speed_rad_s.maxCoeff(), v.rotor_speed_max_rad_s);
    EXPECT_TRUE(r.achieved_B.allFinite());
    EXPECT_GE(r.force_scale, 0.0);
    EXPECT_LE(r.force_scale, 1.0);
  }
  // The tilts moved at the rate limit meanwhile; reset both to the same tilts and compare a hover request.
  fresh.reset(alloc.tilt());
  const AllocationResult after = alloc.allocate(wrench(0, 0, 46.5975, 0, 0, 0), 0.004);
  const AllocationResult clean = fresh.allocate(wrench(0, 0, 46.5975, 0, 0, 0), 0.004);
  EXPECT_FALSE(after.request_limited);
  EXPECT_EQ(after.command.tilt_rad, clean.command.tilt_rad);
  EXPECT_EQ(after.command.rotor_speed_rad_s, clean.command.rotor_speed_rad_s);
}

// A request for more lift than exists gives all of it: Fz = 1e160 is every group at 20 N, vertical (it gave
// idle rotors when the desaturation overflowed). 6 x 20 N = 120 N is also the envelope, so nothing is lost.
TEST(Allocation, HugeLiftGivesFullThrust) {
  const VehicleModel v;
  Allocator alloc(v, staticParams());
  const AllocationResult r = alloc.allocate(wrench(0, 0, 1e160, 0, 0, 0), 0.004);
  for (int g = 0; g < kNumGroups; ++g) {
    EXPECT_NEAR(r.command.tilt_rad[g], 0.0, 1e-12) << g;
    EXPECT_NEAR(groupThrust(v, r.command, g), 20.0, 1e-9) << g;  // max_group_thrust_n = 2 k_f 1000^2
  }
  EXPECT_TRUE(near(r.achieved_B, wrench(0, 0, 120.0, 0, 0, 0), 1e-9));
  // The fraction of the request beyond the weight share that is kept: (120 - m g) of 1e160 - m g.
  EXPECT_NEAR(r.envelope_force_scale, (120.0 - 4.75 * 9.81) / 1e160, 1e-170);
  EXPECT_NEAR(r.force_scale, 1.0, 1e-12) << "what the envelope left fits";
}

// A continuous roll winds the tilts: the body rolls at a steady rate under a constant world wrench (the weight
// plus a small lateral force), and four groups' force directions turn once per turn of roll. With 720 deg of
// travel a 720 deg roll from level takes them to the limit. There the allocator made each of them swing a full
// turn back while carrying its share — all four at once: 2 s of thrust pointing anywhere, the lift down to
// 20 % of m g. Now each unwinds early, one at a time, with its share handed to the others.
TEST(Allocation, ContinuousRollUnwindsWithoutLosingTheLift) {
  const VehicleModel v;
  Allocator alloc(v, Allocator::Params{});  // rate limited, as flown
  const double weight = v.mass_kg * v.gravity_m_s2;
  const double dt = 0.004;                  // [s] re-allocated every control sample
  const double roll_rate = 0.4;             // [rad/s] steady
  const Vector3 force_W(2.0, 2.0, weight);  // [N] weight + 2.8 N lateral, constant in world
  const int samples = static_cast<int>(std::ceil(4.0 * M_PI / roll_rate / dt));  // 720 deg
  // Bounds, from the independent forward model of what the actuators achieve:
  //  - lift (world z) >= 0.9 m g at every sample: what the failsafe itself commands for a controlled descent;
  //  - the force error |F_requested - F_achieved| integrated over the roll below one group's hover share (m g /
  //    6) idling for one unwind swing (2 pi / tilt_rate_max): 16.3 N s. One unwind done without handing over the
  //    share costs that much; the roll needs four.
  const double min_lift_n = 0.9 * weight;
  const double max_lost_impulse_n_s = (weight / kNumGroups) * (2.0 * M_PI / v.tilt_rate_max_rad_s);
  TiltAngles actual = TiltAngles::Zero();  // the servos: follow the command at tilt_rate_max
  double lowest_lift = 1e9, lost_impulse = 0.0, max_wound = 0.0;
  int unwinding_samples = 0;
  for (int k = 0; k <= samples; ++k) {
    const Matrix3 R_WB = Eigen::AngleAxisd(roll_rate * dt * k, Vector3::UnitX()).toRotationMatrix();
    Wrench w = Wrench::Zero();
    w.head<3>() = R_WB.transpose() * force_W;
    const AllocationResult r = alloc.allocate(w, dt, R_WB.transpose() * Vector3::UnitZ());
    unwinding_samples += r.unwinding_groups > 0;
    ActuatorState achieved = r.command;
    for (int g = 0; g < kNumGroups; ++g) {
      const double step = v.tilt_rate_max_rad_s * dt;
      actual[g] += std::clamp(r.command.tilt_rad[g] - actual[g], -step, step);
      ASSERT_GE(actual[g], v.tilt_min_rad) << "sample " << k << " group " << g;
      ASSERT_LE(actual[g], v.tilt_max_rad) << "sample " << k << " group " << g;
      max_wound = std::max(max_wound, std::abs(actual[g]));
    }
    achieved.tilt_rad = actual;
    const Vector3 achieved_W = R_WB * forwardWrench(v, achieved).head<3>();
    lowest_lift = std::min(lowest_lift, achieved_W.z());
    lost_impulse += (force_W - achieved_W).norm() * dt;
  }
  EXPECT_GT(max_wound, 1.5 * M_PI) << "the tilts did not wind: the case is not exercised";
  EXPECT_GT(unwinding_samples, 0) << "no group unwound";
  EXPECT_GE(lowest_lift, min_lift_n) << "lift below 0.9 m g while the tilts unwound";
  EXPECT_LE(lost_impulse, max_lost_impulse_n_s) << "[N s] force error over the roll";
  RecordProperty("lowest_lift_n", std::to_string(lowest_lift));
  RecordProperty("force_error_impulse_n_s", std::to_string(lost_impulse));
}
