// SPDX-License-Identifier: BSD-3-Clause
// Fault-injection suite: the onboard stack (launch/stack.launch: frames, wrench estimator, impedance controller,
// allocator, surface estimator) in one nodelet manager on sim time, one fault per process. test/fault_injection.test.in
// is instantiated once per fault by test/CMakeLists.txt and names the fault in the private parameter ~fault; this node
// runs the TEST of that name (and FaultSelection.IsKnown, which fails for a name no TEST has).
//
// This node plays the plant, in lockstep at 250 Hz of sim time: it owns /clock (from 100 s) and per sample
// publishes /clock t, a level hover at p = (0, 0, 1) with zero (body-frame) twist stamped t, and waits up to
// 1 s of wall time for the command/actuators stamped t (advancing anyway when none comes). Faults are injected
// on the stack's inputs (odometry, command/wrench, command/trajectory, command/pose, wrench_estimate), by
// changing what the plant publishes (no odometry, frozen or lagging stamps, the clock jumping back, a flood),
// by unloading a nodelet through the manager, by dynamic_reconfigure, or by launching with a bad vehicle file.
//
// Every case checks every command/actuators message (6 finite angles within the tilt limits, 12 finite speeds
// within the rotor speed limits of config/vehicle.yaml, read here; stamps strictly increasing), every
// command/wrench and wrench_estimate the stack publishes (finite), and, where the flight goes on, that it comes
// back to normal: each fresh sample answered by a command that is not the failsafe one, controller diagnostics
// not ERROR. The physics of a check (vertical force sum_g thrust_g cos(tilt_g), roll torque) is computed here
// from the vehicle file, not by the stack's allocator or forward model. Diagnostics keys follow the stack's
// counter scheme `<input>_<what>`; a missing key reads as -1 and a failed check prints the whole status.
// No assertion depends on wall time except generous waits for messages. The harness (the plant, the monitors,
// the fixture) is test/fault_injection_harness.h; the ToF camera's faults are in test/fault_injection_tof.cpp.
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>

#include "fault_injection_harness.h"

namespace omav_inspection {
namespace fault_test {
TEST(FaultSelection, IsKnown) {
  std::string known;
  for (const auto& n : faultRegistry()) known += " " + n;
  EXPECT_EQ(faultRegistry().count(g_fault), 1u) << "~fault '" << g_fault << "' is not a fault of this suite:" << known;
}

namespace {

// 1. A wrench of 1.7e308 in every component, in place of the controller's command of one sample.
FAULT_TEST(huge_wrench) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  Vec6 huge;
  huge.setConstant(1.7e308);
  h_->tick();  // the sample's clock, no odometry: the injected wrench is its only command
  const std::int64_t t = h_->now();
  h_->publishWrench(huge, t);
  waitFor([&] { return h_->actuators.answered(t); }, 3.0);
  EXPECT_TRUE(h_->actuators.answered(t)) << "no actuators for the huge wrench (the allocator must scale it back)";
  expectCountAtLeast(Nodelet::kAllocator, "request_limited", 1);
  expectNormalFlight(50, "after the huge wrench");
}

// 2. A wrench with NaN in place of the controller's command of one sample.
FAULT_TEST(nan_wrench) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  Vec6 bad = h_->hover();
  bad[0] = kNaN;
  h_->tick();
  const std::int64_t t = h_->now();
  h_->publishWrench(bad, t);
  spinFor(0.3);
  EXPECT_FALSE(h_->actuators.answered(t)) << "a NaN wrench produced actuators: " << describe(*h_->actuators.at(t));
  expectCountAtLeast(Nodelet::kAllocator, "wrench_invalid", 1);
  expectNormalFlight(50, "after the NaN wrench");
}

// 3. One odometry sample with a linear twist of 1e307 m/s, another with an angular rate of 1e200 rad/s.
FAULT_TEST(huge_twist) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  const std::int64_t t1 = h_->stepIdle([](nav_msgs::Odometry& m) { m.twist.twist.linear.x = 1e307; }, 0.1);
  h_->step();
  h_->step();
  const std::int64_t t2 = h_->stepIdle([](nav_msgs::Odometry& m) { m.twist.twist.angular.x = 1e200; }, 0.1);
  EXPECT_TRUE(h_->commands.at(t1).empty()) << "the 1e307 m/s sample produced a command";
  EXPECT_TRUE(h_->commands.at(t2).empty()) << "the 1e200 rad/s sample produced a command";
  expectCountAtLeast(Nodelet::kEstimator, "odometry_invalid", 2);
  expectCountAtLeast(Nodelet::kController, "odometry_invalid", 2);
  fly(1.5);
  std::size_t checked = 0, over = 0;
  std::optional<StampedWrench> first_over;
  for (const auto& e : h_->estimates.all()) {
    if (e.stamp_ns < t2 + kS_ns) continue;
    ++checked;
    if (!(e.force.norm() < 5.0)) {
      ++over;
      if (!first_over) first_over = e;
    }
  }
  EXPECT_GE(checked, 50u) << "too few wrench_estimate messages one second after the fault";
  EXPECT_EQ(over, 0u) << over << " of " << checked << " estimates 1 s after the fault with |force| >= 5 N; the first "
                      << (first_over ? describe(*first_over) : std::string());
  expectNormalFlight(25, "after the huge twists");
}

// 4. One odometry sample with a twist of 1e30 m/s: dropped, and the estimate is not poisoned for the next 2 s.
FAULT_TEST(poison_twist) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  const std::int64_t t = h_->stepIdle([](nav_msgs::Odometry& m) { m.twist.twist.linear.x = 1e30; }, 0.1);
  EXPECT_TRUE(h_->commands.at(t).empty()) << "the 1e30 m/s sample produced a command";
  fly(2.1);
  expectCountAtLeast(Nodelet::kEstimator, "odometry_invalid", 1);
  expectCountAtLeast(Nodelet::kController, "odometry_invalid", 1);
  std::size_t checked = 0, over = 0;
  std::optional<StampedWrench> first_over;
  for (const auto& e : h_->estimates.all()) {
    if (e.stamp_ns <= t || e.stamp_ns > t + 2 * kS_ns) continue;
    ++checked;
    if (!(e.force.norm() < 5.0)) {
      ++over;
      if (!first_over) first_over = e;
    }
  }
  EXPECT_GE(checked, 250u) << "too few wrench_estimate messages in the 2 s after the fault";
  EXPECT_EQ(over, 0u) << over << " of " << checked << " estimates in the 2 s after the fault with |force| >= 5 N; "
                      << "the first " << (first_over ? describe(*first_over) : std::string());
  expectNormalFlight(25, "after the poisoned twist");
}

// The vertical force of every actuators message stamped after t_ns lies within rel * m g of m g.
void expectVerticalNearWeight(const Harness& h, std::int64_t t_ns, double rel, const std::string& what) {
  std::size_t checked = 0, off = 0;
  std::string first;
  for (const auto& a : h.actuators.all()) {
    if (nsOf(a.header.stamp) <= t_ns) continue;
    ++checked;
    const double fz = wrenchOf(a, h.vehicle).vertical();
    if (!(std::abs(fz - h.vehicle.mg()) <= rel * h.vehicle.mg())) {
      if (off == 0) first = "vertical force " + std::to_string(fz) + " N for " + describe(a);
      ++off;
    }
  }
  EXPECT_GE(checked, 25u) << what << ": too few actuators messages";
  EXPECT_EQ(off, 0u) << what << ": " << off << " of " << checked
                     << " actuators messages with a vertical force off m g = " << h.vehicle.mg() << " N by more than "
                     << 100.0 * rel << " %; the first: " << first;
}

// 5. A trajectory with v = 1e300 m/s, then one with a = 1e308 m/s^2: refused, the previous reference kept.
FAULT_TEST(absurd_trajectory) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  const std::int64_t t0 = h_->now();
  h_->publishTrajectory(Vec3(0.0, 0.0, 1.0), Vec3(1e300, 0.0, 0.0), Vec3::Zero());
  for (int k = 0; k < 10; ++k) h_->step();
  h_->publishTrajectory(Vec3(0.0, 0.0, 1.0), Vec3::Zero(), Vec3(1e308, 0.0, 0.0));
  expectCountAtLeast(Nodelet::kController, "reference_invalid", 2);
  fly(0.3);
  expectNormalFlight(50, "hover after the absurd trajectories");
  expectVerticalNearWeight(*h_, t0, 0.10, "hover after the absurd trajectories");
}

// 6. Fz = 1e160 N right after a normal answer: every rotor at its maximum speed, the groups upright.
FAULT_TEST(huge_fz) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  const std::int64_t t = answeredSample();
  ASSERT_TRUE(h_->answeredNormally(t));
  Vec6 w = Vec6::Zero();
  w[2] = 1e160;
  const Actuators* a = injectWrenchAfter(t, w);
  ASSERT_NE(a, nullptr) << "no actuators for Fz = 1e160 N";
  ASSERT_EQ(a->angular_velocities.size(), 12u);
  ASSERT_EQ(a->angles.size(), 6u);
  for (int i = 0; i < 12; ++i)
    EXPECT_NEAR(a->angular_velocities[i], h_->vehicle.speed_max_rad_s, 1.0) << "rotor " << i << ": " << describe(*a);
  for (int g = 0; g < 6; ++g) EXPECT_LT(std::abs(a->angles[g]), 0.05) << "group " << g << ": " << describe(*a);
  expectNormalFlight(50, "after Fz = 1e160 N");
}

// 7. A pose reference 1e154 m away: outside the 1000 m envelope, refused; the hover kept.
FAULT_TEST(far_reference) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  const std::int64_t t0 = h_->now();
  const std::size_t from = h_->commands.count();
  h_->publishPose(Vec3(1e154, 0.0, 1.0));
  expectCountAtLeast(Nodelet::kController, "reference_invalid", 1);
  expectNormalFlight(50, "hover after the far reference");
  expectVerticalNearWeight(*h_, t0, 0.10, "hover after the far reference");
  double worst = 0.0;
  for (std::size_t i = from; i < h_->commands.count(); ++i)
    worst = std::max(worst, h_->commands.all()[i].force.head<2>().norm());
  EXPECT_LT(worst, 1.0) << "horizontal command force up to " << worst << " N after the refused reference";
}

// 8. A pose reference 999 m away (inside the envelope): the controller saturates, the allocator holds the weight
//    share of each command first (its Fz at level attitude, at most m g). This plant does not move, so the
//    momentum observer reads the unanswered sideways thrust as an external force and the controller's Fz
//    drifts by a few % of m g: the check is against each command's own weight share.
FAULT_TEST(jump_1km) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  const std::int64_t t0 = h_->now();
  const std::size_t from = h_->commands.count();
  h_->publishPose(Vec3(999.0, 0.0, 1.0));
  fly(1.0);
  expectNormalFlight(25, "flight toward the far reference");
  double max_fx = 0.0;
  for (std::size_t i = from; i < h_->commands.count(); ++i) max_fx = std::max(max_fx, h_->commands.all()[i].force.x());
  EXPECT_GT(max_fx, 10.0) << "the controller did not pull toward the reference 999 m away";
  std::size_t checked = 0, below = 0;
  double min_fz = std::numeric_limits<double>::infinity();
  std::string first;
  // The weight share is what the command asks along world up (level here: its Fz), at most m g: the
  // actuators must give at least that, whatever the saturation does to the rest.
  for (const auto& a : h_->actuators.all()) {
    if (nsOf(a.header.stamp) <= t0) continue;
    const auto commands = h_->commands.at(nsOf(a.header.stamp));
    if (commands.empty()) continue;
    ++checked;
    const double required = std::min(commands.back().force.z(), h_->vehicle.mg());
    const double fz = wrenchOf(a, h_->vehicle).vertical();
    min_fz = std::min(min_fz, fz);
    if (!(fz >= required - 1e-6) || !(required >= 0.9 * h_->vehicle.mg())) {
      if (below == 0)
        first = "vertical force " + std::to_string(fz) + " N for a command of Fz " + std::to_string(required) +
                " N: " + describe(a);
      ++below;
    }
  }
  std::cout << "[fault jump_1km] commanded Fx up to " << max_fx << " N; vertical force at least " << min_fz
            << " N (m g = " << h_->vehicle.mg() << " N)\n";
  EXPECT_GE(checked, 200u);
  EXPECT_EQ(below, 0u) << below << " of " << checked
                       << " actuators messages after the jump below the weight share min(Fz, m g = " << h_->vehicle.mg()
                       << " N) of their command (or a command below 0.9 m g); the first: " << first;
}

// 9. [0, 0, m g, 20 N m, 0, 0] right after a normal answer (beyond the roll authority): weight first, and a
//    positive roll torque.
FAULT_TEST(roll_20nm) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  const std::int64_t t = answeredSample();
  ASSERT_TRUE(h_->answeredNormally(t));
  const BodyWrench hover = wrenchOf(*h_->actuators.at(t), h_->vehicle);
  Vec6 w = h_->hover();
  w[3] = 20.0;
  const Actuators* a = injectWrenchAfter(t, w);
  ASSERT_NE(a, nullptr) << "no actuators for the 20 N m roll request";
  const BodyWrench b = wrenchOf(*a, h_->vehicle);
  EXPECT_GE(b.vertical(), 0.99 * h_->vehicle.mg()) << "weight not held first: " << describe(*a);
  EXPECT_GT(b.torque.x(), 0.5) << "no positive roll torque (hover gives " << hover.torque.x()
                               << " N m): " << describe(*a);
  std::cout << "[fault roll_20nm] achieved force " << b.force.transpose() << " N, torque " << b.torque.transpose()
            << " N m\n";
  expectNormalFlight(50, "after the roll request");
}

// 10. Odometry stops for 0.5 s: the failsafe engages once within 0.15 s, level descent; released by 5 fresh
//     samples, no flapping.
FAULT_TEST(odometry_dropout) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  const std::int64_t t_last = answeredSample();
  const std::size_t from = h_->commands.count();
  for (int k = 0; k < 125; ++k) h_->tick();
  spinFor(0.05);
  const std::size_t to = h_->commands.count();
  const Status error = firstErrorAfter(t_last);
  EXPECT_TRUE(error.valid) << "no ERROR report during the dropout; the controller: "
                           << h_->diagnostics.latest(Nodelet::kController).describe();
  if (error.valid) {
    EXPECT_LE(error.stamp_ns - t_last, 150 * kMs_ns)
        << "ERROR only " << timeText(error.stamp_ns - t_last) << " after the last sample: " << error.describe();
    EXPECT_EQ(error.count("failsafe_engagements"), 1) << error.describe();
  }
  expectEngagedAndStayed(from, to, "dropout");
  const Episode e = episode(from, to);
  EXPECT_EQ(e.normal, 0u) << "normal commands without odometry";
  // The failsafe must reach the motors, not only command/wrench: every failsafe command was allocated, and
  // its actuators give 0.9 m g of vertical force (level, tilts settled after a few samples).
  // (the allocator's answer to the last one may still be on its way on a loaded machine: waited for, 2 s at most;
  // seen once under ctest -j2: 24 of 25 after the 50 ms spin)
  waitFor(
      [&] {
        for (std::size_t i = from; i < to; ++i) {
          const StampedWrench& c = h_->commands.all()[i];
          if (h_->isFailsafe(c) && h_->actuators.at(c.stamp_ns) == nullptr) return false;
        }
        return true;
      },
      2.0);
  std::size_t allocated = 0, failsafe = 0;
  double last_vertical = 0.0;
  for (std::size_t i = from; i < to; ++i) {
    const StampedWrench& c = h_->commands.all()[i];
    if (!h_->isFailsafe(c)) continue;
    ++failsafe;
    const Actuators* a = h_->actuators.at(c.stamp_ns);
    if (a == nullptr) continue;
    ++allocated;
    last_vertical = wrenchOf(*a, h_->vehicle).vertical();
  }
  EXPECT_GT(failsafe, 10u);
  EXPECT_EQ(allocated, failsafe) << "failsafe commands that never reached command/actuators";
  EXPECT_NEAR(last_vertical, 0.9 * h_->vehicle.mg(), 0.01 * h_->vehicle.mg()) << "the last failsafe's vertical force";
  const int first = resume();
  EXPECT_EQ(first, h_->controller.recovery_samples)
      << "the first fresh sample answered normally after the dropout (0: none of 30)";
  expectNormalFlight(25, "after the dropout");
  expectEngagements(1, "after the dropout");
  bool check_aggregated = false;
  ros::NodeHandle("~").param("check_aggregated", check_aggregated, false);
  if (!check_aggregated) return;
  // With the aggregator (vehicle.launch): the controller is grouped under /Control, ERROR while the failsafe
  // holds, below ERROR again once it is released; the other groups are there.
  expectNormalFlight(100, "while the aggregated diagnostics catch up");  // 0.4 s: several aggregator periods
  ASSERT_GT(h_->aggregated.messages(), 0u) << "no /diagnostics_agg: the aggregator is not running";
  const auto& control = h_->aggregated.levels("/Control");
  ASSERT_FALSE(control.empty()) << "no /Control group; groups: " << h_->aggregated.names();
  const bool error_in_dropout = std::any_of(control.begin(), control.end(), [&](const auto& sample) {
    return sample.first > t_last && sample.second == kError;
  });
  EXPECT_TRUE(error_in_dropout) << "/Control never ERROR during the dropout";
  EXPECT_LT(control.back().second, kError) << "/Control still ERROR after the failsafe's release";
  // each nodelet under its group (an analyzer publishes its group even when nothing matches it)
  for (const char* member : {"/Control/impedance_controller", "/Estimation/wrench_estimator", "/Actuation/allocator",
                             "/Perception/surface_estimator", "/Planning/surface_planner"})
    EXPECT_NE(h_->aggregated.names().find(member), std::string::npos)
        << member << " not aggregated; statuses: " << h_->aggregated.names();
}

// 11. 20 NaN odometry samples, then 0.3 s without odometry, then normal ones.
FAULT_TEST(nan_burst_then_dropout) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  const std::size_t from = h_->commands.count();
  for (int k = 0; k < 20; ++k) h_->stepIdle([](nav_msgs::Odometry& m) { m.pose.pose.position.x = kNaN; }, 0.005);
  for (int k = 0; k < 75; ++k) h_->tick();
  spinFor(0.05);
  expectEngagedAndStayed(from, h_->commands.count(), "NaN burst and dropout");
  const int first = resume();
  EXPECT_EQ(first, h_->controller.recovery_samples) << "the first fresh sample answered normally (0: none of 30)";
  expectCountAtLeast(Nodelet::kController, "odometry_invalid", 10);
  expectCountAtLeast(Nodelet::kEstimator, "odometry_invalid", 10);
  expectNormalFlight(25, "after the NaN burst");
  expectEngagements(1, "after the NaN burst");
}

// 12. The wrench estimator unloaded while odometry goes on: the failsafe engages once and stays engaged.
FAULT_TEST(estimator_dead) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  nodelet::NodeletUnload srv;
  srv.request.name = "/wrench_estimator";
  const std::string service = "/" + h_->manager + "/unload_nodelet";
  ASSERT_TRUE(ros::service::call(service, srv)) << service << " failed";
  ASSERT_TRUE(srv.response.success) << service << " refused to unload /wrench_estimator";
  const std::int64_t t_unload = h_->now();
  const std::size_t from = h_->commands.count();
  const StepFn fresh = [&] { h_->stepIdle(); };
  Status error;
  EXPECT_TRUE(awaitStatus(
      Nodelet::kController, [](const Status& s) { return s.level == kError; }, 0.5, &error, fresh))
      << "no ERROR after the estimator died: " << error.describe();
  for (int k = 0; k < 250; ++k) h_->stepIdle();  // 1 s of fresh odometry without an estimator
  spinFor(0.05);
  expectEngagedAndStayed(from, h_->commands.count(), "estimator dead");
  const Status end = settledStatus(Nodelet::kController, fresh);
  EXPECT_EQ(end.level, kError) << "not ERROR any more although the estimator is gone: " << end.describe();
  EXPECT_EQ(end.count("failsafe_engagements"), 1) << end.describe();
  bool seen_error = false;
  for (const auto& s : h_->diagnostics.history(Nodelet::kController)) {
    if (s.stamp_ns <= t_unload) continue;
    if (s.level == kError) seen_error = true;
    if (seen_error && s.level != kError) {
      ADD_FAILURE() << "the controller left ERROR while the estimator is gone: " << s.describe();
      break;
    }
  }
}

// 13. A trajectory streamed at 50 Hz (0.5 m/s along x), then stopped: a reference timeout, WARN.
FAULT_TEST(stale_reference) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  const std::int64_t t_start = h_->now();
  for (int k = 0; k < 250; ++k) {
    if (k % 5 == 0) {
      const double s = secondsOf(h_->now() + kSample_ns - t_start);  // stamped with the coming sample's clock
      h_->step([&](nav_msgs::Odometry&) {
        h_->publishTrajectory(Vec3(0.5 * s, 0.0, 1.0), Vec3(0.5, 0.0, 0.0), Vec3::Zero());
      });
    } else {
      h_->step();
    }
  }
  const Status before = settledStatus(Nodelet::kController);
  EXPECT_EQ(before.count("reference_timeouts"), 0) << "while the reference streams: " << before.describe();
  const std::int64_t t_stop = h_->now();
  const double limit_s = h_->controller.reference_timeout_s + 0.1;
  Status timeout;
  EXPECT_TRUE(awaitStatus(
      Nodelet::kController, [](const Status& s) { return s.count("reference_timeouts") >= 1; }, limit_s + 0.2,
      &timeout))
      << "no reference timeout reported: " << timeout.describe();
  if (timeout.valid && timeout.count("reference_timeouts") >= 1) {
    EXPECT_LE(timeout.stamp_ns - t_stop, static_cast<std::int64_t>(limit_s * 1e9))
        << "reference timeout reported " << timeText(timeout.stamp_ns - t_stop) << " after the last point";
    EXPECT_EQ(timeout.level, kWarn) << "the reference timeout is a WARN: " << timeout.describe();
  }
  expectNoErrorReport(t_start, "stale reference");
  std::vector<std::int64_t> stamps;
  const std::int64_t end = t_stop + static_cast<std::int64_t>(1e9 * (limit_s + 0.3));
  while (h_->now() < end) stamps.push_back(h_->step());
  std::size_t missed = 0;
  for (const auto t : stamps) missed += h_->answeredNormally(t) ? 0 : 1;
  EXPECT_EQ(missed, 0u) << missed << " samples not answered normally after the reference stopped; the controller: "
                        << h_->diagnostics.latest(Nodelet::kController).describe();
}

// 14. Inputs in the wrong frame: odometry in "map", an estimate in "tool", a wrench in "world", a pose in
//     "base_link": each counted, none produces a command.
FAULT_TEST(wrong_frame) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  const std::int64_t t_map = h_->stepIdle([](nav_msgs::Odometry& m) { m.header.frame_id = "map"; }, 0.2);
  EXPECT_FALSE(h_->actuators.answered(t_map)) << "odometry in 'map' produced actuators";
  EXPECT_TRUE(h_->commands.at(t_map).empty()) << "odometry in 'map' produced a command";

  const std::int64_t t = answeredSample();
  ASSERT_TRUE(h_->answeredNormally(t));
  const std::size_t commands_at_t = h_->commands.at(t).size();
  h_->publishEstimate(Vec6::Zero(), t, "tool");
  spinFor(0.2);
  EXPECT_EQ(h_->commands.at(t).size(), commands_at_t) << "an estimate in 'tool' produced a command";

  h_->publishWrench(h_->hover(), t + kMs_ns, "world");
  spinFor(0.2);
  EXPECT_FALSE(h_->actuators.answered(t + kMs_ns)) << "a wrench in 'world' produced actuators";

  const std::size_t from = h_->commands.count();
  h_->publishPose(Vec3(5.0, 0.0, 1.0), "base_link");
  fly(0.3);
  double worst = 0.0;
  for (std::size_t i = from; i < h_->commands.count(); ++i)
    worst = std::max(worst, h_->commands.all()[i].force.head<2>().norm());
  EXPECT_LT(worst, 1.0) << "a pose in 'base_link' was taken as the reference: horizontal command " << worst << " N";

  expectCountAtLeast(Nodelet::kEstimator, "odometry_frame", 1);
  expectCountAtLeast(Nodelet::kController, "odometry_frame", 1);
  expectCountAtLeast(Nodelet::kController, "estimate_frame", 1);
  expectCountAtLeast(Nodelet::kController, "reference_frame", 1);
  expectCountAtLeast(Nodelet::kAllocator, "wrench_frame", 1);
  expectNormalFlight(25, "after the mis-framed inputs");
}

// 15. After 2 s the clock and the stamps jump back by 1.5 s (a bag loop): every nodelet restarts, the flight
//     resumes within 0.1 s in the new timeline.
FAULT_TEST(time_backwards) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  while (h_->now() < kStart_ns + 2 * kS_ns) h_->step();
  ASSERT_TRUE(h_->answeredNormally(h_->now()));
  std::array<std::size_t, 3> from{};
  for (const Nodelet n : kNodelets) from[static_cast<int>(n)] = h_->diagnostics.history(n).size();
  h_->jumpBack(1500 * kMs_ns);
  const std::int64_t t_jump = h_->now();
  std::vector<std::int64_t> stamps;
  for (int k = 0; k < 125; ++k) stamps.push_back(h_->step());
  spinFor(0.05);
  std::size_t first = 0;
  while (first < stamps.size() && !h_->answeredNormally(stamps[first])) ++first;
  ASSERT_LT(first, stamps.size()) << "no sample answered normally in the 0.5 s after the jump";
  EXPECT_LE(stamps[first] - t_jump, 100 * kMs_ns)
      << "the first normal answer after the jump came " << timeText(stamps[first] - t_jump) << " after it";
  std::size_t missed = 0;
  for (std::size_t k = first; k < stamps.size(); ++k) missed += h_->answeredNormally(stamps[k]) ? 0 : 1;
  EXPECT_EQ(missed, 0u) << missed << " samples after the first answer in the new timeline not answered normally; "
                        << "the controller: " << h_->diagnostics.latest(Nodelet::kController).describe();
  // The nodelets' diagnostics timers may wait for the old timeline's next report time (up to 1.5 s).
  for (const Nodelet n : kNodelets) {
    const auto reported = [&] {
      const auto& history = h_->diagnostics.history(n);
      for (std::size_t i = from[static_cast<int>(n)]; i < history.size(); ++i)
        if (history[i].count("time_resets") >= 1) return true;
      return false;
    };
    const std::int64_t end = h_->now() + 2500 * kMs_ns;
    while (!reported() && h_->now() < end) h_->step();
    EXPECT_TRUE(reported()) << nameOf(n) << ": time_resets >= 1 not reported; " << h_->diagnostics.latest(n).describe();
  }
  expectNormalFlight(25, "in the new timeline");
}

// 16. One odometry sample stamped 1 s ahead of the clock: counted, and it does not block the following samples.
FAULT_TEST(odometry_future) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  const std::int64_t t0 = h_->now();
  const std::int64_t t = answeredSample();
  h_->publishOdometry(h_->odometry(t + kS_ns));
  spinFor(0.1);
  EXPECT_FALSE(h_->actuators.answered(t + kS_ns)) << "the future sample was answered";
  expectNormalFlight(100, "after the future sample");
  expectCountAtLeast(Nodelet::kEstimator, "odometry_future", 1);
  expectCountAtLeast(Nodelet::kController, "odometry_future", 1);
  expectEngagements(0, "after the future sample");
  expectNoErrorReport(t0, "future sample");
}

// 17. Odometry keeps coming at 250 Hz but with one frozen stamp for 0.5 s.
FAULT_TEST(frozen_stamps) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  const std::int64_t t_frozen = answeredSample();
  const std::size_t from = h_->commands.count();
  for (int k = 0; k < 125; ++k) h_->stepIdle([&](nav_msgs::Odometry& m) { m.header.stamp = stampOf(t_frozen); });
  spinFor(0.05);
  expectEngagedAndStayed(from, h_->commands.count(), "frozen stamps");
  const Episode e = episode(from, h_->commands.count());
  EXPECT_EQ(e.normal, 0u) << "normal commands for the repeated stamp " << timeText(t_frozen);
  expectCountAtLeast(Nodelet::kController, "odometry_repeated", 60);
  expectCountAtLeast(Nodelet::kEstimator, "odometry_repeated", 60);
  // The harness's own steps after the frozen ones may already count toward recovery (the exact count of
  // recovery_samples is odometry_dropout's): released within 30 fresh samples.
  const int first = resume();
  EXPECT_GT(first, 0) << "no fresh sample of 30 answered normally: the failsafe never released";
  expectNormalFlight(25, "after the frozen stamps");
  expectEngagements(1, "after the frozen stamps");
}

// 17b. A bag or a simulator restarted near t = 0: the clock jumps back to 0.5 s and one odometry stamp repeats
//      there. The surface planner once subtracted 1 s from such a stamp as a ros::Time, which throws below 0 and
//      took the whole manager down; now it is a repeated stamp like any other: dropped, and the flight goes on.
FAULT_TEST(early_clock) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  answeredSample();
  h_->jumpBack(h_->now() - 500 * kMs_ns);
  for (int k = 0; k < 50; ++k) h_->step();  // the new timeline: 0.5 .. 0.7 s
  const std::int64_t t = answeredSample();
  h_->stepIdle([&](nav_msgs::Odometry& m) { m.header.stamp = stampOf(t); });  // repeated, before t = 1 s
  spinFor(0.05);
  expectNormalFlight(25, "after a repeated stamp before t = 1 s");
}

// 18. Odometry stamps lag the clock by 0.2 s for 0.5 s.
FAULT_TEST(stamp_lag) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  answeredSample();
  const std::size_t from = h_->commands.count();
  for (int k = 0; k < 125; ++k)
    h_->stepIdle([&](nav_msgs::Odometry& m) { m.header.stamp = stampOf(h_->now() - 200 * kMs_ns); });
  spinFor(0.05);
  expectEngagedAndStayed(from, h_->commands.count(), "lagging stamps");
  expectCountAtLeast(Nodelet::kController, "odometry_late", 25);
  expectCountAtLeast(Nodelet::kEstimator, "odometry_late", 25);
  const int first = resume();  // as for frozen stamps: released within 30 fresh samples
  EXPECT_GT(first, 0) << "no fresh sample of 30 answered normally: the failsafe never released";
  expectNormalFlight(25, "after the lagging stamps");
  expectEngagements(1, "after the lagging stamps");
}

// 19. 5 kHz of valid, fresh odometry for 0.5 s: no failsafe, and the chain answers each normal sample after it.
FAULT_TEST(odometry_flood) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  const std::int64_t t0 = h_->now();
  const std::size_t from = h_->commands.count();
  for (int k = 0; k < 125; ++k) {
    const std::int64_t previous = h_->now();
    h_->stepIdle(
        [&](nav_msgs::Odometry& m) {
          for (int i = 1; i < 20; ++i) h_->publishOdometry(h_->odometry(previous + i * 200'000));
          m.header.stamp = stampOf(previous + kSample_ns);  // the 20th, at the clock
        },
        0.004);
  }
  const std::int64_t t = h_->step();
  waitFor([&] { return h_->answeredNormally(t); }, 1.0);
  EXPECT_TRUE(h_->answeredNormally(t))
      << "the first normal sample after the flood not answered within 1 s of wall time";
  expectNormalFlight(50, "after the flood");
  const Episode e = episode(from, h_->commands.count());
  EXPECT_EQ(e.failsafe, 0u) << "failsafe commands during or after the flood";
  expectEngagements(0, "after the flood");
  expectNoErrorReport(t0, "flood");
}

// A rotor declared failed in hover (issue 16), by the allocator's ~set_rotor_failed, as the ESC driver would: an
// index that is no rotor is refused and changes nothing; rotor 2 (group 1) failed, every later command gives it
// exactly 0 while the others stay within their limits; the eleven rotors hold the weight with no torque, the
// partner's uncancelled drag included (the physics computed here from the vehicle file, rotor by rotor); the
// partner carries its group's 7.77 N alone, sqrt(7.76625 / 1e-5) = 881 rad/s by hand; diagnostics WARN naming
// the rotor; healthy again, both rotors of the group back at one speed.
FAULT_TEST(rotor_out) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  SetRotorFailed call;
  call.request.rotor = 12;
  call.request.failed = true;
  ASSERT_TRUE(ros::service::call("allocator/set_rotor_failed", call)) << "allocator/set_rotor_failed did not answer";
  EXPECT_FALSE(call.response.success) << "rotor 12 is no rotor: " << call.response.message;
  EXPECT_NE(call.response.message.find("12"), std::string::npos) << call.response.message;
  expectNormalFlight(10, "after a refused declaration");

  const std::int64_t before = answeredSample();
  call.request.rotor = 2;
  ASSERT_TRUE(ros::service::call("allocator/set_rotor_failed", call));
  ASSERT_TRUE(call.response.success) << call.response.message;
  h_->actuators.stopRotor(2, before);
  expectNormalFlight(50, "on eleven rotors");
  const std::int64_t t = answeredSample();
  const Actuators* a = h_->actuators.at(t);
  ASSERT_NE(a, nullptr);
  const BodyWrench b = wrenchOf(*a, h_->vehicle);
  const std::vector<StampedWrench> commands = h_->commands.at(t);
  ASSERT_FALSE(commands.empty()) << "no command/wrench for the sample";
  const StampedWrench command = commands.front();
  EXPECT_EQ(a->angular_velocities[2], 0.0) << describe(*a);
  // the command is the hover wrench less what the estimator makes of this plant's motionless odometry (a few %)
  EXPECT_NEAR(a->angular_velocities[3], 881.3, 0.05 * 881.3) << "the partner alone: " << describe(*a);
  EXPECT_NEAR(b.vertical(), h_->vehicle.mg(), 0.05 * h_->vehicle.mg()) << "weight not held: " << describe(*a);
  EXPECT_LT((b.force - command.force).norm(), 1e-3)
      << "force " << b.force.transpose() << " N for the command " << describe(command) << ": " << describe(*a);
  EXPECT_LT((b.torque - command.torque).norm(), 1e-3)
      << "torque " << b.torque.transpose() << " N m for the command " << describe(command)
      << " (the partner's drag alone is 0.12 N m of yaw): " << describe(*a);
  std::cout << "[fault rotor_out] rotor 3 at " << a->angular_velocities[3] << " rad/s, force " << b.force.transpose()
            << " N, torque " << b.torque.transpose() << " N m\n";
  Status status;
  EXPECT_TRUE(awaitStatus(
      Nodelet::kAllocator, [](const Status& s) { return s.level == kWarn && s.text("failed_rotors") == "2"; }, 1.5,
      &status))
      << "allocator: " << status.describe();
  EXPECT_GE(status.count("failure_declarations"), 1);

  const std::int64_t restored = answeredSample();
  call.request.failed = false;
  ASSERT_TRUE(ros::service::call("allocator/set_rotor_failed", call));
  ASSERT_TRUE(call.response.success) << call.response.message;
  h_->actuators.restoreRotor(2, restored);
  expectNormalFlight(50, "healthy again");
  const Actuators* back = h_->actuators.at(answeredSample());
  ASSERT_NE(back, nullptr);
  EXPECT_EQ(back->angular_velocities[2], back->angular_velocities[3]) << describe(*back);
}

// 20. The stack launched with a vehicle file whose rotor_spin_direction is [1e30, -1]: every nodelet that reads
//     it (the flight nodelets and the surface estimator) refuses it (ERROR, "refused"), nothing reaches the
//     actuators and no surface estimate is published.
FAULT_TEST(invalid_params_at_load) {
  h_->publishClock();
  const auto all_reported = [&] {
    for (const Nodelet n : kAllNodelets)
      if (h_->diagnostics.history(n).size() < 2) return false;
    return true;
  };
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(30.0);
  while (!all_reported() && ros::WallTime::now() < give_up && ros::ok()) h_->stepIdle({}, 0.01);
  while (h_->now() < kStart_ns + 2 * kS_ns && ros::ok()) h_->stepIdle();
  spinFor(0.2);
  for (const Nodelet n : kAllNodelets) {
    const Status s = h_->diagnostics.latest(n);
    EXPECT_TRUE(s.valid) << nameOf(n) << ": no diagnostics";
    EXPECT_EQ(s.level, kError) << nameOf(n) << ": " << s.describe();
    EXPECT_NE(s.message.find("refused"), std::string::npos) << nameOf(n) << ": " << s.describe();
  }
  EXPECT_EQ(h_->actuators.count(), 0u) << "command/actuators from a stack that refused its vehicle: "
                                       << describe(h_->actuators.all().front());
  EXPECT_EQ(h_->commands.count(), 0u) << "command/wrench from a stack that refused its vehicle";
  EXPECT_EQ(h_->surfaces.count(), 0u) << "surface/estimate from a stack that refused its vehicle";
}

// 21. dynamic_reconfigure with a negative stiffness and an unknown frame: refused, old values in the reply, the
//     hover command unchanged.
FAULT_TEST(invalid_reconfigure) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  ASSERT_TRUE(waitFor([&] { return h_->config().has_value(); }, 5.0)) << "no impedance_controller/parameter_updates";
  const dynamic_reconfigure::Config old = *h_->config();
  const auto doubleOf = [](const dynamic_reconfigure::Config& c, const std::string& name) -> std::optional<double> {
    for (const auto& d : c.doubles)
      if (d.name == name) return d.value;
    return std::nullopt;
  };
  const auto stringOf = [](const dynamic_reconfigure::Config& c,
                           const std::string& name) -> std::optional<std::string> {
    for (const auto& s : c.strs)
      if (s.name == name) return s.value;
    return std::nullopt;
  };
  ASSERT_TRUE(doubleOf(old, "stiffness_translational_n_m").has_value());
  ASSERT_TRUE(stringOf(old, "frame").has_value());
  std::cout << "[fault invalid_reconfigure] in force: stiffness " << *doubleOf(old, "stiffness_translational_n_m")
            << " N/m, frame '" << *stringOf(old, "frame") << "'\n";

  const auto mean_vertical = [&](int samples, double* command_fz) {
    double fz = 0.0, cmd = 0.0;
    int n = 0;
    for (int k = 0; k < samples; ++k) {
      const std::int64_t t = h_->step();
      const Actuators* a = h_->actuators.at(t);
      const auto c = h_->commands.at(t);
      if (a == nullptr || c.empty()) continue;
      fz += wrenchOf(*a, h_->vehicle).vertical();
      cmd += c.front().force.z();
      ++n;
    }
    *command_fz = n > 0 ? cmd / n : kNaN;
    return n > 0 ? fz / n : kNaN;
  };
  double command_before = 0.0;
  const double before = mean_vertical(25, &command_before);

  const auto call = [&](const dynamic_reconfigure::Config& request, const std::string& what) {
    dynamic_reconfigure::Reconfigure srv;
    srv.request.config = request;
    ASSERT_TRUE(ros::service::call("impedance_controller/set_parameters", srv)) << what << ": call failed";
    EXPECT_EQ(doubleOf(srv.response.config, "stiffness_translational_n_m"),
              doubleOf(old, "stiffness_translational_n_m"))
        << what << ": the reply does not carry the stiffness in force";
    EXPECT_EQ(stringOf(srv.response.config, "frame"), stringOf(old, "frame"))
        << what << ": the reply does not carry the frame in force";
  };
  dynamic_reconfigure::Config stiffness, frame, both;
  dynamic_reconfigure::DoubleParameter k;
  k.name = "stiffness_translational_n_m";
  k.value = -5.0;
  dynamic_reconfigure::StrParameter s;
  s.name = "frame";
  s.value = "sideways";
  stiffness.doubles.push_back(k);
  frame.strs.push_back(s);
  both.doubles.push_back(k);
  both.strs.push_back(s);
  call(stiffness, "stiffness -5 N/m");
  call(frame, "frame 'sideways'");
  call(both, "stiffness -5 N/m and frame 'sideways'");

  double command_after = 0.0;
  const double after = mean_vertical(25, &command_after);
  EXPECT_NEAR(after, before, 0.01 * h_->vehicle.mg()) << "vertical force of the actuators before and after";
  EXPECT_NEAR(command_after, command_before, 0.01 * h_->vehicle.mg()) << "commanded Fz before and after";
  expectNormalFlight(25, "after the refused reconfigure");
}

}  // namespace
}  // namespace fault_test
}  // namespace omav_inspection

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "fault_injection");
  ros::NodeHandle nh;
  ros::NodeHandle("~").getParam("fault", omav_inspection::fault_test::g_fault);
  ::testing::GTEST_FLAG(filter) = "FaultSelection.IsKnown:*." + omav_inspection::fault_test::g_fault;
  return RUN_ALL_TESTS();
}
