// SPDX-License-Identifier: BSD-3-Clause
// InputWatchdog by hand: a 250 Hz input, tolerances 0.05 s, timeout 0.1 s.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <map>
#include <string>

#include "omav_inspection/common/input_watchdog.h"
#include "test_helpers.h"

namespace omav_inspection {
namespace {

using Verdict = InputWatchdog::Verdict;

InputWatchdogParams params() {
  InputWatchdogParams p;
  p.max_future_s = 0.05;
  p.max_age_s = 0.05;
  p.timeout_s = 0.1;
  p.period_s = 0.004;
  p.clock_reset_s = 0.01;
  return p;
}

TEST(InputWatchdog, ClassifiesRepeatedOldFutureAndLateSamples) {
  InputWatchdog w("odometry", params());
  EXPECT_TRUE(w.stale(1.0)) << "stale until the first fresh sample";
  EXPECT_EQ(w.offer(1.000, 1.000), Verdict::kFresh);
  EXPECT_FALSE(w.stale(1.0));
  EXPECT_EQ(w.offer(1.000, 1.001), Verdict::kRepeated);
  EXPECT_EQ(w.offer(0.996, 1.001), Verdict::kOld);
  EXPECT_EQ(w.offer(2.000, 1.004), Verdict::kFuture) << "1 s ahead of the clock";
  EXPECT_EQ(w.offer(1.053, 1.004), Verdict::kFresh) << "0.049 s ahead is tolerated";
  EXPECT_EQ(w.offer(1.100, 1.200), Verdict::kLate) << "newer, but 0.1 s behind the clock";
  // The future sample did not become the reference: later normal samples are fresh.
  EXPECT_EQ(w.offer(1.158, 1.160), Verdict::kFresh);
  EXPECT_EQ(w.fresh(), 3u);
  EXPECT_EQ(w.repeated(), 1u);
  EXPECT_EQ(w.old(), 1u);
  EXPECT_EQ(w.future(), 1u);
  EXPECT_EQ(w.late(), 1u);
  EXPECT_EQ(w.refused(), 4u);
}

TEST(InputWatchdog, NonFiniteTimesAreNeverFresh) {
  InputWatchdog w("odometry", params());
  EXPECT_NE(w.offer(NAN, 1.0), Verdict::kFresh);
  EXPECT_EQ(w.offer(1.0, NAN), Verdict::kFuture);
  EXPECT_EQ(w.offer(-INFINITY, 1.0), Verdict::kLate);
  EXPECT_FALSE(w.received());
  EXPECT_TRUE(w.stale(1.0));
}

TEST(InputWatchdog, StaleAfterTheTimeoutOfClockTimeWithoutAFreshSample) {
  InputWatchdog w("odometry", params());
  ASSERT_EQ(w.offer(1.000, 1.000), Verdict::kFresh);
  EXPECT_FALSE(w.stale(1.099));
  EXPECT_TRUE(w.stale(1.101));
  // Frozen stamps do not refresh it: the same stamp over and over.
  for (double now = 1.004; now < 1.2; now += 0.004) EXPECT_EQ(w.offer(1.000, now), Verdict::kRepeated);
  EXPECT_TRUE(w.stale(1.2));
  // A constant lag of 0.2 s does not either.
  for (double now = 1.25; now < 1.4; now += 0.004) EXPECT_EQ(w.offer(now - 0.2, now), Verdict::kLate);
  EXPECT_TRUE(w.stale(1.4));
  EXPECT_EQ(w.offer(1.4, 1.4), Verdict::kFresh);
  EXPECT_FALSE(w.stale(1.4));
}

TEST(InputWatchdog, AZeroStampIsLateAndTheClockGoingBackMakesItStale) {
  InputWatchdog w("odometry", params());
  EXPECT_EQ(w.offer(0.0, 0.0), Verdict::kLate) << "ROS time 0 is unset";
  ASSERT_EQ(w.offer(5.000, 5.000), Verdict::kFresh);
  EXPECT_FALSE(w.stale(5.05));
  EXPECT_TRUE(w.stale(3.0)) << "the clock went back 2 s and no sample of the new timeline came";
  EXPECT_FALSE(w.stale(4.995)) << "5 ms back is jitter";
}

TEST(InputWatchdog, CountsMissedSamplesFromStampGaps) {
  InputWatchdog w("odometry", params());
  ASSERT_EQ(w.offer(1.000, 1.000), Verdict::kFresh);
  ASSERT_EQ(w.offer(1.004, 1.004), Verdict::kFresh);
  EXPECT_EQ(w.missed(), 0u);
  ASSERT_EQ(w.offer(1.016, 1.016), Verdict::kFresh);  // 1.008 and 1.012 never came
  EXPECT_EQ(w.missed(), 2u);
  ASSERT_EQ(w.offer(1.0215, 1.0215), Verdict::kFresh);  // 1.375 periods: jitter, not a loss
  EXPECT_EQ(w.missed(), 2u);
}

TEST(InputWatchdog, TheClockGoingBackStartsANewTimeline) {
  InputWatchdog w("odometry", params());
  ASSERT_EQ(w.offer(5.000, 5.000), Verdict::kFresh);
  bool reset = true;
  EXPECT_EQ(w.offer(4.995, 4.995, &reset), Verdict::kOld) << "5 ms back: clock jitter, not a new timeline";
  EXPECT_FALSE(reset);
  EXPECT_EQ(w.offer(1.000, 1.000, &reset), Verdict::kFresh) << "a bag loop: the replayed samples are fresh";
  EXPECT_TRUE(reset);
  EXPECT_EQ(w.timelineResets(), 1u);
  EXPECT_EQ(w.offer(1.004, 1.004, &reset), Verdict::kFresh);
  EXPECT_FALSE(reset);
  // An old stamp alone (the clock did not go back) is a stray message, not a new timeline.
  EXPECT_EQ(w.offer(0.5, 1.008, &reset), Verdict::kOld);
  EXPECT_FALSE(reset);
  EXPECT_EQ(w.timelineResets(), 1u);
}

TEST(InputWatchdog, ReportsEveryCounterUnderTheInputsName) {
  InputWatchdog w("estimate", params());
  w.offer(1.0, 1.0);
  w.countInvalid();
  w.countFrame();
  std::map<std::string, unsigned long> keys;
  w.report([&](const std::string& key, unsigned long value) { keys[key] = value; });
  EXPECT_EQ(keys.size(), 8u);
  EXPECT_EQ(keys.at("estimate_fresh"), 1u);
  EXPECT_EQ(keys.at("estimate_invalid"), 1u);
  EXPECT_EQ(keys.at("estimate_frame"), 1u);
  EXPECT_EQ(keys.at("estimate_missed"), 0u);
}

TEST(InputWatchdog, ParamsAreValidatedAndRead) {
  InputWatchdogParams p = params();
  p.max_age_s = 0.0;
  p.period_s = NAN;
  const std::string what = test::refusal([&] { p.validate(); });
  EXPECT_NE(what.find("max_age_s = 0"), std::string::npos) << what;
  EXPECT_NE(what.find("period_s = nan"), std::string::npos) << what;
  EXPECT_THROW(InputWatchdog("x", p), std::invalid_argument);
  const YAML::Node root = YAML::LoadFile(test::sourcePath("config/controller.yaml"));
  const InputWatchdogParams sample = inputWatchdogParamsFromYaml(root, InputKind::kSample, "c.yaml");
  EXPECT_DOUBLE_EQ(sample.timeout_s, root["failsafe"]["odometry_timeout_s"].as<double>());
  EXPECT_DOUBLE_EQ(sample.period_s, 0.004);
  const InputWatchdogParams command = inputWatchdogParamsFromYaml(root, InputKind::kCommand, "c.yaml");
  EXPECT_GT(command.max_age_s, sample.max_age_s) << "the allocator must not drop what the controller accepted";
  const InputWatchdogParams reference = inputWatchdogParamsFromYaml(root, InputKind::kReference, "c.yaml");
  EXPECT_DOUBLE_EQ(reference.timeout_s, 0.5);
  EXPECT_DOUBLE_EQ(reference.max_age_s, 0.5);
  YAML::Node negative = YAML::Clone(root);
  negative["inputs"]["sample_max_age_s"] = -1.0;
  negative["inputs"]["command_max_age_s"] = 0.01;
  const std::string named =
      test::refusal([&] { inputWatchdogParamsFromYaml(negative, InputKind::kCommand, "c.yaml"); });
  EXPECT_NE(named.find("inputs.sample_max_age_s (must be finite and > 0"), std::string::npos) << named;
  negative["inputs"]["sample_max_age_s"] = 0.05;
  const std::string cross = test::refusal([&] { inputWatchdogParamsFromYaml(negative, InputKind::kSample, "c.yaml"); });
  EXPECT_NE(cross.find("inputs.command_max_age_s (must be >= inputs.sample_max_age_s"), std::string::npos) << cross;
  YAML::Node broken = YAML::Clone(root);
  broken["inputs"]["max_future_s"] = "soon";
  const std::string refused = test::refusal([&] { inputWatchdogParamsFromYaml(broken, InputKind::kSample, "c.yaml"); });
  EXPECT_NE(refused.find("inputs.max_future_s"), std::string::npos) << refused;
  EXPECT_NE(refused.find("c.yaml"), std::string::npos) << refused;
}

}  // namespace
}  // namespace omav_inspection
