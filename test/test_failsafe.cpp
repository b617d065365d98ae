// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "omav_inspection/allocation/allocator.h"
#include "omav_inspection/common/envelope.h"
#include "omav_inspection/common/failsafe.h"
#include "test_helpers.h"

namespace omav_inspection {
namespace {

using test::refusal;
using test::sourcePath;
using test::wrench;

const std::string kControllerYaml = "config/controller.yaml";

YAML::Node controllerYaml() { return YAML::LoadFile(sourcePath(kControllerYaml)); }

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::string refusalOf(const FailsafeParams& p) {
  return refusal([&] { p.validate(); });
}
std::string refusalOf(const Allocator::Params& p) {
  return refusal([&] { p.validate(); });
}

TEST(Failsafe, DefaultsAndBoundariesAreAccepted) {
  FailsafeParams p;
  EXPECT_EQ(refusalOf(p), "");
  p.odometry_timeout_s = 1e-6;
  p.thrust_fraction = 0.999;
  EXPECT_EQ(refusalOf(p), "");
  p.thrust_fraction = 1e-3;
  EXPECT_EQ(refusalOf(p), "");
}

TEST(Failsafe, ValidateRefusesNamingFieldAndValue) {
  auto timeout = [](double t) {
    FailsafeParams p;
    p.odometry_timeout_s = t;
    return refusalOf(p);
  };
  auto fraction = [](double f) {
    FailsafeParams p;
    p.thrust_fraction = f;
    return refusalOf(p);
  };
  EXPECT_EQ(timeout(0.0), "failsafe: odometry_timeout_s = 0 is invalid: must be finite and > 0");
  EXPECT_TRUE(contains(timeout(-0.5), "odometry_timeout_s = -0.5")) << timeout(-0.5);
  EXPECT_TRUE(contains(timeout(NAN), "odometry_timeout_s = nan")) << timeout(NAN);
  EXPECT_TRUE(contains(timeout(INFINITY), "odometry_timeout_s = inf")) << timeout(INFINITY);
  EXPECT_EQ(fraction(1.0), "failsafe: thrust_fraction = 1 is invalid: must be in (0, 1)");  // would not descend
  EXPECT_TRUE(contains(fraction(0.0), "thrust_fraction = 0 ")) << fraction(0.0);            // would drop
  EXPECT_TRUE(contains(fraction(1.5), "thrust_fraction = 1.5")) << fraction(1.5);
  EXPECT_TRUE(contains(fraction(-0.2), "thrust_fraction = -0.2")) << fraction(-0.2);
  EXPECT_TRUE(contains(fraction(NAN), "thrust_fraction = nan")) << fraction(NAN);
}

TEST(Failsafe, ValidateReportsEveryRefusalAtOnce) {
  FailsafeParams p;
  p.odometry_timeout_s = 0.0;
  p.thrust_fraction = 1.0;
  EXPECT_EQ(refusalOf(p),
            "failsafe: odometry_timeout_s = 0 is invalid: must be finite and > 0; thrust_fraction = 1 is invalid: "
            "must be in (0, 1)");
}

TEST(Failsafe, ReadsTheControllerConfig) {
  const FailsafeParams p = failsafeParamsFromYaml(controllerYaml(), kControllerYaml);
  EXPECT_EQ(p.odometry_timeout_s, 0.1);  // failsafe.odometry_timeout_s
  EXPECT_EQ(p.thrust_fraction, 0.9);     // failsafe.thrust_fraction
  // the file's values equal the defaults: other values show the loader reads them
  YAML::Node root = controllerYaml();
  root["failsafe"]["odometry_timeout_s"] = 0.25;
  root["failsafe"]["thrust_fraction"] = 0.6;
  const FailsafeParams q = failsafeParamsFromYaml(root);
  EXPECT_EQ(q.odometry_timeout_s, 0.25);
  EXPECT_EQ(q.thrust_fraction, 0.6);
}

TEST(Failsafe, LoaderReportsEveryMissingKeyWithFullPathAndSource) {
  YAML::Node root = controllerYaml();
  root["failsafe"].remove("odometry_timeout_s");
  root["failsafe"]["thrust_fraction"] = "most";
  const std::string msg = refusal([&] { failsafeParamsFromYaml(root, kControllerYaml); });
  EXPECT_EQ(msg,
            "controller config (config/controller.yaml): missing or malformed keys: failsafe.odometry_timeout_s "
            "(missing or not a number); failsafe.thrust_fraction (not a number: 'most');");
  YAML::Node no_section = controllerYaml();
  no_section.remove("failsafe");
  const std::string none = refusal([&] { failsafeParamsFromYaml(no_section, "ctrl.yaml"); });
  EXPECT_TRUE(contains(none, "controller config (ctrl.yaml): ")) << none;
  EXPECT_TRUE(contains(none, "failsafe.odometry_timeout_s (missing")) << none;
  EXPECT_TRUE(contains(none, "failsafe.thrust_fraction (missing")) << none;
}

TEST(Failsafe, LoaderValidatesNamingTheSource) {
  YAML::Node root = controllerYaml();
  root["failsafe"]["thrust_fraction"] = 1.2;
  EXPECT_EQ(
      refusal([&] { failsafeParamsFromYaml(root, kControllerYaml); }),
      "controller config (config/controller.yaml): failsafe: thrust_fraction = 1.2 is invalid: must be in (0, 1)");
  root["failsafe"]["thrust_fraction"] = 0.9;
  root["failsafe"]["odometry_timeout_s"] = -1;
  const std::string msg = refusal([&] { failsafeParamsFromYaml(root); });
  EXPECT_EQ(msg.rfind("controller config: failsafe: odometry_timeout_s = -1 is invalid", 0), 0u) << msg;
}

TEST(AllocatorParams, ReadsTheControllerConfig) {
  const Allocator::Params p = allocatorParamsFromYaml(controllerYaml(), kControllerYaml);
  EXPECT_EQ(p.hold_force_n, 0.3);    // allocator.hold_force_n
  EXPECT_EQ(p.nominal_dt_s, 0.004);  // allocator.nominal_dt_s
  EXPECT_EQ(p.max_dt_s, 0.1);        // allocator.max_dt_s
  EXPECT_TRUE(p.rate_limit);         // always on when loaded
  YAML::Node root = controllerYaml();
  root["allocator"]["hold_force_n"] = 0.0;  // allowed: never hold
  root["allocator"]["nominal_dt_s"] = 0.002;
  root["allocator"]["max_dt_s"] = 0.05;
  const Allocator::Params q = allocatorParamsFromYaml(root);
  EXPECT_EQ(q.hold_force_n, 0.0);
  EXPECT_EQ(q.nominal_dt_s, 0.002);
  EXPECT_EQ(q.max_dt_s, 0.05);
}

TEST(AllocatorParams, ValidateRefusesNamingFieldAndValue) {
  Allocator::Params p;
  EXPECT_EQ(refusalOf(p), "");
  p.nominal_dt_s = p.max_dt_s;  // the boundary (0, max_dt_s] is closed above
  EXPECT_EQ(refusalOf(p), "");
  p = Allocator::Params();
  p.hold_force_n = -0.1;
  EXPECT_TRUE(contains(refusalOf(p), "allocator: hold_force_n = -0.1")) << refusalOf(p);
  p = Allocator::Params();
  p.hold_force_n = NAN;
  EXPECT_TRUE(contains(refusalOf(p), "hold_force_n = ")) << refusalOf(p);
  p = Allocator::Params();
  p.max_dt_s = 0.0;
  EXPECT_TRUE(contains(refusalOf(p), "allocator: max_dt_s = 0")) << refusalOf(p);
  p = Allocator::Params();
  p.max_dt_s = INFINITY;
  EXPECT_TRUE(contains(refusalOf(p), "max_dt_s = ")) << refusalOf(p);
  p = Allocator::Params();
  p.nominal_dt_s = 0.2;  // longer than max_dt_s = 0.1
  EXPECT_TRUE(contains(refusalOf(p), "allocator: nominal_dt_s = 0.2")) << refusalOf(p);
  p = Allocator::Params();
  p.nominal_dt_s = 0.0;
  EXPECT_TRUE(contains(refusalOf(p), "allocator: nominal_dt_s = 0")) << refusalOf(p);
}

TEST(AllocatorParams, ValidateReportsEveryRefusalAtOnce) {
  Allocator::Params p;
  p.hold_force_n = -1.0;
  p.max_dt_s = 0.0;  // nominal_dt_s = 0.004 is then beyond it too
  EXPECT_EQ(refusalOf(p),
            "allocator: hold_force_n = -1 is invalid: must be finite and >= 0; max_dt_s = 0 is invalid: must be "
            "finite and > 0; nominal_dt_s = 0.004 is invalid: must be in (0, max_dt_s]");
}

TEST(AllocatorParams, LoaderReportsEveryProblemWithTheSource) {
  YAML::Node root = controllerYaml();
  root["allocator"].remove("hold_force_n");
  root["allocator"].remove("max_dt_s");
  root["allocator"]["nominal_dt_s"] = YAML::Load("[0.004]");
  EXPECT_EQ(refusal([&] { allocatorParamsFromYaml(root, kControllerYaml); }),
            "controller config (config/controller.yaml): missing or malformed keys: allocator.hold_force_n (missing "
            "or not a number); allocator.nominal_dt_s (missing or not a number); allocator.max_dt_s (missing or not "
            "a number);");
  YAML::Node bad = controllerYaml();
  bad["allocator"]["nominal_dt_s"] = 0.5;  // > max_dt_s
  const std::string msg = refusal([&] { allocatorParamsFromYaml(bad, kControllerYaml); });
  EXPECT_EQ(msg.rfind("controller config (config/controller.yaml): allocator: nominal_dt_s = 0.5", 0), 0u) << msg;
}

TEST(Envelope, ReadsTheControllerConfigAndRefusesNonPositiveBounds) {
  const Envelope e = envelopeFromYaml(YAML::LoadFile(sourcePath("config/controller.yaml")), "controller.yaml");
  EXPECT_DOUBLE_EQ(e.position_m, 1000.0);
  EXPECT_DOUBLE_EQ(e.speed_m_s, 20.0);
  EXPECT_DOUBLE_EQ(e.rate_rad_s, 35.0);
  EXPECT_DOUBLE_EQ(e.acceleration_m_s2, 50.0);
  EXPECT_DOUBLE_EQ(e.angular_acceleration_rad_s2, 200.0);
  EXPECT_DOUBLE_EQ(e.force_n, 500.0);
  EXPECT_DOUBLE_EQ(e.torque_nm, 100.0);
  Envelope bad;
  bad.speed_m_s = 0.0;
  bad.torque_nm = std::numeric_limits<double>::infinity();
  const std::string what = refusal([&] { bad.validate(); });
  EXPECT_NE(what.find("speed_m_s = 0"), std::string::npos) << what;
  EXPECT_NE(what.find("torque_nm = inf"), std::string::npos) << what;
  // The checks are on norms: (12, 16, 0) m/s is 20 m/s, inside; (12, 16.1, 0) is not.
  EXPECT_TRUE(e.twist(Vector3(12, 16, 0), Vector3::Zero()));
  EXPECT_FALSE(e.twist(Vector3(12, 16.1, 0), Vector3::Zero()));
  EXPECT_FALSE(e.position(Vector3(600, 800.1, 0)));
  EXPECT_FALSE(e.wrench(wrench(300, 400.1, 0, 0, 0, 0)));
  EXPECT_FALSE(e.wrench(wrench(0, 0, std::numeric_limits<double>::quiet_NaN(), 0, 0, 0)));
}

// The policy by hand, 3 recovery samples, 250 Hz samples; staleness is the caller's (InputWatchdog), the
// second argument of sample/failsafeFor is the stamp of the odometry sample before.
TEST(FailsafePolicy, EngagesOnStaleInputsAnswersEachSampleOnceAndReleasesAfterFreshOnes) {
  using Answer = FailsafePolicy::Answer;
  FailsafeParams p;
  p.recovery_samples = 3;
  FailsafePolicy f(p);
  double stamp = -1.0;
  EXPECT_FALSE(f.tick(5.0, true, true, &stamp)) << "no failsafe before anything flew";
  EXPECT_EQ(f.sample(1.000, 0.0), Answer::kNormal);
  EXPECT_EQ(f.sample(1.000, 0.0), Answer::kNone) << "a repeated sample never produces a command";
  EXPECT_EQ(f.sample(1.004, 1.000), Answer::kNormal);
  EXPECT_EQ(f.sample(1.000, 0.996), Answer::kNone) << "an older sample never produces a command";
  EXPECT_FALSE(f.failsafeFor(1.008, 1.004)) << "not engaged";
  EXPECT_FALSE(f.tick(1.103, false, false, &stamp)) << "inputs fresh: no failsafe";
  EXPECT_EQ(f.engagements(), 0u);
  // Odometry stopped: engaged, and the timer answers (nothing else will).
  ASSERT_TRUE(f.tick(1.105, true, true, &stamp));
  EXPECT_TRUE(f.engaged());
  EXPECT_EQ(f.engagements(), 1u);
  EXPECT_DOUBLE_EQ(stamp, 1.105);
  // A clock that stands still or went behind the last command: the stamp still moves forward (by 1 us).
  ASSERT_TRUE(f.tick(1.105, true, true, &stamp));
  EXPECT_DOUBLE_EQ(stamp, 1.105 + 1e-6);
  ASSERT_TRUE(f.tick(1.000, true, true, &stamp));
  EXPECT_DOUBLE_EQ(stamp, 1.105 + 2e-6);
  // Odometry is back: the timer is silent, every odometry sample gets the failsafe at once, its estimate
  // only counts; the sample that can release it waits for its estimate and gets the normal command.
  EXPECT_FALSE(f.tick(1.200, true, false, &stamp)) << "samples arrive: no timer command";
  EXPECT_TRUE(f.failsafeFor(1.200, 1.004));
  EXPECT_FALSE(f.failsafeFor(1.200, 1.004)) << "one answer per stamp";
  EXPECT_EQ(f.sample(1.200, 1.004), Answer::kNone);  // 1 of 3, answered already
  EXPECT_TRUE(f.failsafeFor(1.204, 1.200));
  EXPECT_EQ(f.sample(1.204, 1.200), Answer::kNone);  // 2 of 3
  EXPECT_FALSE(f.failsafeFor(1.208, 1.204)) << "this one may release: it waits for its estimate";
  EXPECT_TRUE(f.engaged());
  EXPECT_EQ(f.sample(1.208, 1.204), Answer::kNormal);  // 3 of 3: released, answered normally
  EXPECT_FALSE(f.engaged());
  EXPECT_EQ(f.engagements(), 1u);
  EXPECT_FALSE(f.tick(1.210, false, false, &stamp));
  EXPECT_FALSE(f.failsafeFor(1.212, 1.208)) << "released";
  // Staleness going away does not release it; an estimate arriving after the next odometry still counts.
  EXPECT_FALSE(f.tick(1.400, true, false, &stamp)) << "engaged by a stale estimate; odometry answers";
  EXPECT_EQ(f.engagements(), 2u);
  for (int k = 0; k < 10; ++k) EXPECT_FALSE(f.tick(1.41 + 0.01 * k, false, false, &stamp));
  EXPECT_TRUE(f.engaged());
  EXPECT_TRUE(f.failsafeFor(1.504, 1.500));
  EXPECT_TRUE(f.failsafeFor(1.508, 1.504));            // its estimate 1.504 is late
  EXPECT_EQ(f.sample(1.504, 1.500), Answer::kNone);    // 1
  EXPECT_EQ(f.sample(1.508, 1.504), Answer::kNone);    // 2, in a row with 1.504
  EXPECT_FALSE(f.failsafeFor(1.512, 1.508));           // may release
  EXPECT_EQ(f.sample(1.512, 1.508), Answer::kNormal);  // 3
  // A bag loop: reset forgets the stamps, so the replayed (older) samples are answered again.
  f.reset();
  EXPECT_EQ(f.sample(0.004, 0.0), Answer::kNormal);
  EXPECT_FALSE(f.engaged());
  EXPECT_EQ(f.engagements(), 2u);
}

// Review of issue 8: an estimator that delivers two estimates every 0.12 s released the failsafe between
// its gaps (7 engagements in 2.4 s). Matched samples only count in a row when their odometry predecessors
// were matched too, so an intermittent estimator keeps it engaged, answered by failsafe commands.
TEST(FailsafePolicy, AnIntermittentEstimatorNeverReleasesIt) {
  using Answer = FailsafePolicy::Answer;
  FailsafeParams p;
  p.recovery_samples = 5;
  FailsafePolicy f(p);
  double stamp = 0.0;
  ASSERT_EQ(f.sample(1.000, 0.0), Answer::kNormal);
  ASSERT_FALSE(f.tick(1.200, true, false, &stamp));  // engaged, odometry keeps coming
  ASSERT_TRUE(f.engaged());
  int normal = 0, failsafe = 0;
  for (int k = 1; k <= 600; ++k) {
    const double t = 1.200 + 0.004 * k, previous = t - 0.004;
    if (f.failsafeFor(t, previous)) ++failsafe;
    if (k % 30 == 0 || k % 30 == 1) {  // two estimates every 0.12 s
      const Answer a = f.sample(t, previous);
      if (a == Answer::kNormal) ++normal;
      if (a == Answer::kFailsafe) ++failsafe;
    }
  }
  EXPECT_EQ(normal, 0);
  EXPECT_EQ(failsafe, 600) << "every odometry sample answered once, by the failsafe";
  EXPECT_TRUE(f.engaged());
  EXPECT_EQ(f.engagements(), 1u);
}

TEST(FailsafePolicy, RecoverySamplesAreValidatedAndRead) {
  const FailsafeParams p = failsafeParamsFromYaml(YAML::LoadFile(sourcePath("config/controller.yaml")), "c.yaml");
  EXPECT_EQ(p.recovery_samples, 5);
  FailsafeParams bad;
  bad.recovery_samples = 0;
  EXPECT_NE(refusal([&] { bad.validate(); }).find("recovery_samples = 0"), std::string::npos);
  EXPECT_THROW(FailsafePolicy{bad}, std::invalid_argument);
  YAML::Node root = YAML::LoadFile(sourcePath("config/controller.yaml"));
  root["failsafe"]["recovery_samples"] = 2.5;
  EXPECT_NE(refusal([&] { failsafeParamsFromYaml(root, "c.yaml"); }).find("failsafe.recovery_samples (must be a whole"),
            std::string::npos);
}

}  // namespace
}  // namespace omav_inspection
