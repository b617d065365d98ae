// SPDX-License-Identifier: BSD-3-Clause
// ForceSensor: the force evaluation's wall sensor (Section VI-F), 800 Hz from the 2 kHz physics, the paper's 0.1 N
// resolution. Expected values by hand.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <string>
#include <vector>

#include "omav_inspection/sim/force_sensor.h"

namespace omav_inspection {
namespace {

constexpr double kDt = 0.0005;  // [s] the plant's physics step (2 kHz)

ForceSensorParams exact() {
  ForceSensorParams p;
  p.surface = "wall";
  p.noise_n = 0.0;
  p.resolution_n = 0.0;
  return p;
}

// Sample k is due at k / 800 s = 2.5 k steps, taken at the nearest step (halves up): 0, 3, 5, 8, 10, 13, ...
TEST(ForceSensor, EightHundredHertzAtTheNearestPhysicsStep) {
  ForceSensor sensor(exact(), kDt, 1);
  std::vector<long> steps;
  for (long step = 0; step < 2000; ++step)  // 1 s
    if (sensor.afterStep(step, Vector3::Zero())) steps.push_back(step);
  ASSERT_EQ(steps.size(), 800u);
  const std::vector<long> first = {0, 3, 5, 8, 10, 13, 15, 18, 20};
  EXPECT_EQ(std::vector<long>(steps.begin(), steps.begin() + 9), first);
  for (std::size_t i = 1; i < steps.size(); ++i) {
    const long gap = steps[i] - steps[i - 1];
    EXPECT_TRUE(gap == 2 || gap == 3) << i;
  }
  EXPECT_EQ(steps.back(), 1998);  // sample 799 at 998.75 ms: step 1997.5, rounded up
}

TEST(ForceSensor, RoundedToTheResolutionAndTimedByTheStep) {
  ForceSensorParams p = exact();
  p.resolution_n = 0.1;
  ForceSensor sensor(p, kDt, 1);
  const auto s = sensor.afterStep(0, Vector3(1.234, -0.06, 10.0));
  ASSERT_TRUE(s.has_value());
  EXPECT_NEAR(s->force_W.x(), 1.2, 1e-12);
  EXPECT_NEAR(s->force_W.y(), -0.1, 1e-12);
  EXPECT_NEAR(s->force_W.z(), 10.0, 1e-12);
  EXPECT_FALSE(sensor.afterStep(1, Vector3::Zero()).has_value());
  const auto later = sensor.afterStep(3, Vector3::Zero());
  ASSERT_TRUE(later.has_value());
  EXPECT_NEAR(later->t_s, 0.0015, 1e-12);
}

TEST(ForceSensor, NoiseIsItsSigmaAndTheSameForASeed) {
  ForceSensorParams p = exact();
  p.noise_n = 0.05;
  ForceSensor a(p, kDt, 7), b(p, kDt, 7), c(p, kDt, 8);
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  bool same = true, other = false;
  for (long step = 0; step < 50000; ++step) {
    const auto sa = a.afterStep(step, Vector3(2.0, 0.0, 0.0)), sb = b.afterStep(step, Vector3(2.0, 0.0, 0.0));
    const auto sc = c.afterStep(step, Vector3(2.0, 0.0, 0.0));
    if (!sa) continue;
    same = same && sb && sb->force_W == sa->force_W;
    other = other || (sc && sc->force_W != sa->force_W);
    const double e = sa->force_W.x() - 2.0;
    sum += e, sum2 += e * e, ++n;
  }
  ASSERT_EQ(n, 20000);
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.003);  // 4 standard errors of 0.05 / sqrt(20000)
  EXPECT_NEAR(sd, 0.05, 0.0025);
  EXPECT_TRUE(same) << "the same seed, the same samples";
  EXPECT_TRUE(other) << "another seed, other samples";
}

TEST(ForceSensor, BadParametersAreRefusedNamingTheField) {
  ForceSensorParams p = exact();
  p.rate_hz = 0.0;
  try {
    ForceSensor s(p, kDt, 1);
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("force_sensor.rate_hz = 0"), std::string::npos) << e.what();
  }
  p = exact();
  EXPECT_THROW(ForceSensor(p, 0.001, 1), std::invalid_argument) << "1 kHz physics cannot sample 800 Hz nearest";
  p.noise_n = -1.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  try {
    forceSensorParamsFromYaml(
        YAML::Load("{surface: wall, rate_hz: 800, resolution_n: 0.1, noise_n: 0.05, offset_n: 1}"), "p.yaml");
    ADD_FAILURE() << "an unknown key accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("offset_n"), std::string::npos) << e.what();
  }
  const ForceSensorParams read = forceSensorParamsFromYaml(
      YAML::Load("{surface: wall, rate_hz: 800, resolution_n: 0.1, noise_n: 0.05}"), "p.yaml");
  EXPECT_EQ(read.surface, "wall");
  EXPECT_DOUBLE_EQ(read.rate_hz, 800.0);
  EXPECT_DOUBLE_EQ(read.resolution_n, 0.1);
}

}  // namespace
}  // namespace omav_inspection
