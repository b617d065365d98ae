// SPDX-License-Identifier: BSD-3-Clause
// Allocation with a rotor declared failed (issue 16). Expected values are hand computations from the vehicle's
// numbers (config/vehicle.yaml defaults) and the rotor-by-rotor forward model (ForwardModel sums each rotor's
// thrust and drag torque itself; it does not use the allocation matrix), never the allocator's own matrix.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "omav_inspection/allocation/actuator_predictor.h"
#include "omav_inspection/allocation/allocator.h"
#include "test_helpers.h"

using namespace omav_inspection;  // NOLINT: test file
using omav_inspection::test::near;
using omav_inspection::test::wrench;

namespace {

// m g = 4.75 * 9.81 = 46.5975 N: 7.76625 N per group in hover.
constexpr double kWeightN = 46.5975;
constexpr double kHoverGroupN = 7.76625;
// One rotor alone: k_f w_max^2 = 1e-5 * 1000^2 = 10 N; idle k_f w_min^2 = 0.225 N.
constexpr double kRotorMaxN = 10.0;

Allocator::Params staticParams() {
  Allocator::Params p;
  p.rate_limit = false;
  return p;
}

Allocator::RotorSet failed(int rotor) {
  Allocator::RotorSet s;
  s.set(static_cast<std::size_t>(rotor));
  return s;
}

// An allocator with `rotor` declared failed.
Allocator withFailed(const VehicleModel& v, int rotor, const Allocator::Params& params = staticParams()) {
  Allocator alloc(v, params);
  alloc.setFailedRotors(failed(rotor));
  return alloc;
}

double groupThrust(const VehicleModel& v, const ActuatorState& s, int g) {
  return v.thrust_coefficient_n_s2 *
         (std::pow(s.rotor_speed_rad_s[2 * g], 2) + std::pow(s.rotor_speed_rad_s[2 * g + 1], 2));
}

// Every rotor within its limits, the failed one at 0, a group's healthy rotors at one speed, every group's thrust
// within what its healthy rotors can give.
void expectWithinLimits(const VehicleModel& v, const ActuatorState& c, int failed_rotor, const std::string& what) {
  for (int i = 0; i < kNumRotors; ++i) {
    ASSERT_TRUE(std::isfinite(c.rotor_speed_rad_s[i])) << what;
    if (i == failed_rotor) {
      EXPECT_EQ(c.rotor_speed_rad_s[i], 0.0) << what << ": the failed rotor is commanded 0";
    } else {
      EXPECT_GE(c.rotor_speed_rad_s[i], v.rotor_speed_min_rad_s - 1e-9) << what << " rotor " << i;
      EXPECT_LE(c.rotor_speed_rad_s[i], v.rotor_speed_max_rad_s + 1e-9) << what << " rotor " << i;
    }
  }
  for (int g = 0; g < kNumGroups; ++g) {
    ASSERT_TRUE(std::isfinite(c.tilt_rad[g])) << what;
    const bool degraded = failed_rotor / 2 == g;
    EXPECT_LE(groupThrust(v, c, g), (degraded ? kRotorMaxN : 20.0) + 1e-9) << what << " group " << g;
    if (!degraded) {
      EXPECT_EQ(c.rotor_speed_rad_s[2 * g], c.rotor_speed_rad_s[2 * g + 1]) << what << " group " << g;
    }
  }
}

}  // namespace

// Hover with each rotor failed in turn. By hand: the partner carries its group's share alone, 7.77 N at
// sqrt(7.76625 / 1e-5) = 881.3 rad/s; its drag torque, no longer cancelled, is -s k_d w^2 d_g = -s 1.6e-7 *
// 776625 = -s 0.1243 N m about z_b (tilt ~0), which lateral forces must cancel: sum 0.3 m * l_g = +s 0.1243 N m.
TEST(RotorOutAllocation, HoverWithEachRotorFailedInTurn) {
  const VehicleModel v;
  const ForwardModel forward(v);
  for (int rotor = 0; rotor < kNumRotors; ++rotor) {
    const std::string what = "rotor " + std::to_string(rotor) + " failed";
    Allocator alloc = withFailed(v, rotor);
    const Wrench hover = wrench(0, 0, kWeightN, 0, 0, 0);
    const AllocationResult r = alloc.allocate(hover, 0.004);
    expectWithinLimits(v, r.command, rotor, what);
    EXPECT_FALSE(r.saturated()) << what;
    EXPECT_TRUE(near(forward.wrench(r.command), hover, 1e-9)) << what << ": every axis, the drag torque included";
    const int g = rotor / 2, partner = rotor % 2 == 0 ? rotor + 1 : rotor - 1;
    EXPECT_NEAR(r.command.rotor_speed_rad_s[partner], 881.3, 0.02 * 881.3) << what;
    EXPECT_NEAR(groupThrust(v, r.command, g), kHoverGroupN, 0.03 * kHoverGroupN) << what;
    const double spin = v.rotor_spin_direction[static_cast<std::size_t>(partner % 2)];
    double lateral_yaw_nm = 0.0;  // sum 0.3 m * thrust_g sin(tilt_g): p_g x e_t,g = 0.3 z_b
    for (int k = 0; k < kNumGroups; ++k)
      lateral_yaw_nm += v.arm_length_m * groupThrust(v, r.command, k) * std::sin(r.command.tilt_rad[k]);
    EXPECT_NEAR(lateral_yaw_nm, spin * 0.1243, 0.03 * 0.1243) << what << ": the uncancelled drag is compensated";
  }
}

// Rotor 2 (group 1, azimuth 90 deg) failed, F_x = 24 N in hover. By hand, healthy: the lateral forces are
// l_g = -(F_x / 3) sin(gamma_g), l_1 = -8 N, so group 1 needs hypot(7.766, 8) = 11.15 N: within its 20 N, beyond
// the 10 N its partner can give. The partner goes to its limit, 10 N, and the other five groups take the rest:
// the wrench is achieved in every axis, nothing desaturated.
TEST(RotorOutAllocation, WhatThePartnerCannotGiveTheOtherGroupsTake) {
  const VehicleModel v;
  const ForwardModel forward(v);
  const Wrench request = wrench(24, 0, kWeightN, 0, 0, 0);
  Allocator healthy(v, staticParams());
  EXPECT_NEAR(groupThrust(v, healthy.allocate(request, 0.004).command, 1), std::hypot(kHoverGroupN, 8.0), 1e-6);
  Allocator alloc = withFailed(v, 2);
  const AllocationResult r = alloc.allocate(request, 0.004);
  expectWithinLimits(v, r.command, 2, "rotor 2, F_x 24 N");
  EXPECT_NEAR(groupThrust(v, r.command, 1), kRotorMaxN, 1e-6) << "the partner at its limit";
  EXPECT_EQ(r.redistributed_groups, 1);
  EXPECT_FALSE(r.saturated());
  EXPECT_TRUE(near(forward.wrench(r.command), request, 1e-6));
  EXPECT_TRUE(near(r.achieved_B, request, 1e-6));
}

// A lateral force and yaw with each rotor failed in turn: the forward model of the command is the request in
// every axis (6 N sideways and 0.5 N m of yaw are well inside the eleven rotors' envelope).
TEST(RotorOutAllocation, LateralForceWithEachRotorFailedInTurn) {
  const VehicleModel v;
  const ForwardModel forward(v);
  for (int rotor = 0; rotor < kNumRotors; ++rotor) {
    const std::string what = "rotor " + std::to_string(rotor) + " failed";
    Allocator alloc = withFailed(v, rotor);
    for (const Wrench& w : {wrench(6, 0, kWeightN, 0, 0, 0.5), wrench(0, -6, kWeightN, 0.3, 0, 0),
                            wrench(-4, 4, kWeightN + 5, 0, -0.3, -0.5)}) {
      const AllocationResult r = alloc.allocate(w, 0.004);
      expectWithinLimits(v, r.command, rotor, what);
      EXPECT_FALSE(r.saturated()) << what;
      EXPECT_TRUE(near(forward.wrench(r.command), w, 1e-6)) << what << " request " << w.transpose();
    }
  }
}

// Beyond the eleven rotors: the same priority as the healthy allocator. 150 N sideways keeps the weight and the
// (zero) torque, only the sideways force is cut; 20 N m of roll keeps the weight and cuts the roll.
TEST(RotorOutAllocation, AnInfeasibleRequestKeepsTheWeightFirst) {
  const VehicleModel v;
  const ForwardModel forward(v);
  for (int rotor : {0, 3, 7, 10}) {
    const std::string what = "rotor " + std::to_string(rotor) + " failed";
    Allocator alloc = withFailed(v, rotor);
    const AllocationResult side = alloc.allocate(wrench(150, 0, kWeightN, 0, 0, 0), 0.004);
    expectWithinLimits(v, side.command, rotor, what);
    EXPECT_TRUE(side.saturated()) << what;
    EXPECT_EQ(side.weight_scale, 1.0) << what;
    EXPECT_EQ(side.torque_scale, 1.0) << what;
    EXPECT_LT(side.force_scale, 1.0) << what;
    const Wrench got = forward.wrench(side.command);
    EXPECT_NEAR(got[2], kWeightN, 1e-3) << what << ": the weight is kept";
    EXPECT_GT(got[0], 20.0) << what << ": what is left of the sideways force";
    EXPECT_LT(got.tail<3>().norm(), 1e-3) << what << ": no torque appears";
    // the scale is of the rest after the envelope (6 f_max = 120 N of force, less the 46.6 N weight share)
    EXPECT_NEAR(side.envelope_force_scale, (120.0 - kWeightN) / 150.0, 1e-9) << what;
    EXPECT_NEAR(got[0], side.force_scale * (120.0 - kWeightN), 1e-3)
        << what << ": the reported scale is what was given";

    const AllocationResult roll = alloc.allocate(wrench(0, 0, kWeightN, 20, 0, 0), 0.004);
    expectWithinLimits(v, roll.command, rotor, what);
    EXPECT_EQ(roll.weight_scale, 1.0) << what;
    EXPECT_LT(roll.torque_scale, 1.0) << what;
    const Wrench r = forward.wrench(roll.command);
    EXPECT_NEAR(r[2], kWeightN, 1e-3) << what;
    EXPECT_NEAR(r[3], roll.torque_scale * 20.0, 1e-3) << what;
    EXPECT_GT(r[3], 5.0) << what << ": roll is given up to what fits";
  }
}

// A declaration the rest cannot carry (every rotor) is refused and changes nothing; healthy again is the
// healthy allocation exactly.
TEST(RotorOutAllocation, ARefusedDeclarationChangesNothingAndHealthyAgainIsExact) {
  const VehicleModel v;
  Allocator alloc(v, staticParams());
  Allocator reference(v, staticParams());
  const Wrench w = wrench(3, -2, kWeightN, 0.2, 0.1, -0.3);
  Allocator::RotorSet all;
  all.set();
  EXPECT_THROW(alloc.setFailedRotors(all), std::invalid_argument);
  EXPECT_TRUE(alloc.failedRotors().none());
  EXPECT_TRUE(near(alloc.allocate(w, 0.004).command.rotor_speed_rad_s,
                   reference.allocate(w, 0.004).command.rotor_speed_rad_s, 0.0));
  alloc.setFailedRotors(failed(5));
  EXPECT_EQ(alloc.groupThrustMax_n(2), kRotorMaxN);
  EXPECT_EQ(alloc.allocate(w, 0.004).command.rotor_speed_rad_s[5], 0.0);
  alloc.setFailedRotors(Allocator::RotorSet());
  const AllocationResult back = alloc.allocate(w, 0.004), ref = reference.allocate(w, 0.004);
  EXPECT_TRUE(near(back.command.rotor_speed_rad_s, ref.command.rotor_speed_rad_s, 0.0));
  EXPECT_TRUE(near(back.command.tilt_rad, ref.command.tilt_rad, 0.0));
}

// Random requests, feasible or not, with a random failed rotor, rate limited as in flight: limits always hold,
// and whatever is not desaturated is achieved in every axis once the tilts have arrived.
TEST(RotorOutAllocation, RandomRequestsStayWithinTheLimits) {
  const VehicleModel v;
  const ForwardModel forward(v);
  std::mt19937 rng(16);
  std::uniform_int_distribution<int> which(0, kNumRotors - 1);
  std::uniform_real_distribution<double> force(-30.0, 30.0), torque(-4.0, 4.0);
  int achieved = 0, unsaturated = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const int rotor = which(rng);
    Allocator alloc = withFailed(v, rotor, Allocator::Params());  // rate limited, as flown
    for (int i = 0; i < 300; ++i) {
      const Wrench w = wrench(force(rng), force(rng), kWeightN + force(rng), torque(rng), torque(rng), torque(rng));
      AllocationResult r;
      for (int k = 0; k < 300; ++k) r = alloc.allocate(w, 0.004);  // 1.2 s: 3.6 rad of tilt, more than a half turn
      expectWithinLimits(v, r.command, rotor, "rotor " + std::to_string(rotor));
      // Exact only where no group is limited: a tilt still on its way gives its projection, a group asked for less
      // than its idle thrust gives idle, a held or unwinding one is not where the request wants it.
      bool at_idle = false;
      for (int k = 0; k < kNumRotors; ++k) at_idle |= r.command.rotor_speed_rad_s[k] == v.rotor_speed_min_rad_s;
      if (r.saturated() || r.rate_limited_groups > 0 || r.held_groups > 0 || r.unwinding_groups > 0 || at_idle)
        continue;
      ++unsaturated;
      achieved += near(forward.wrench(r.command), w, 1e-6) ? 1 : 0;
    }
  }
  EXPECT_GT(unsaturated, 2400) << "most of these requests fit eleven rotors, unlimited";
  EXPECT_EQ(achieved, unsaturated) << "an unsaturated allocation gives the request";
}

// The predictor follows a failed rotor's 0 command down with the rotor time constant: wrench_applied stops
// counting its thrust as the plant's rotor spins down.
TEST(RotorOutAllocation, ThePredictorSpinsTheFailedRotorDown) {
  const VehicleModel v;
  ActuatorPredictor predictor(v);
  ActuatorState hover;
  hover.rotor_speed_rad_s.setConstant(623.147);
  predictor.reset(hover);
  ActuatorState command = hover;
  command.rotor_speed_rad_s[4] = 0.0;
  for (int k = 0; k < 26; ++k) predictor.step(command, 0.004);  // 4 ms delay, then 0.1 s = 3.33 tau
  // w(t) = 623.147 exp(-0.1 / 0.03) at the end of the interval = 22.2 rad/s
  EXPECT_NEAR(predictor.state().rotor_speed_rad_s[4], 623.147 * std::exp(-0.1 / 0.03), 0.5);
  EXPECT_NEAR(predictor.state().rotor_speed_rad_s[5], 623.147, 1e-9);
}
