// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>
#include <stdlib.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "omav_inspection/common/yaml_reader.h"
#include "omav_inspection/experiments/checks.h"
#include "omav_inspection/experiments/time_series.h"
#include "test_helpers.h"

using omav_inspection::Check;
using omav_inspection::CheckOutcome;
using omav_inspection::checksFromYaml;
using omav_inspection::evaluateCheck;
using omav_inspection::ExperimentResults;
using omav_inspection::loadExperimentResults;
using omav_inspection::TimeSeries;
using omav_inspection::universalChecks;
using omav_inspection::YamlReader;
using omav_inspection::test::refusal;

namespace {

using R = Check::Relation;

// A fresh directory under /tmp, removed with the object.
class TempDir {
 public:
  TempDir() {
    char name[] = "/tmp/omav_test_checks_XXXXXX";
    path_ = mkdtemp(name) ? name : "";
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::string write(const std::string& file, const std::string& text) const {
    std::ofstream(path_ + "/" + file) << text;
    return path_ + "/" + file;
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// Parses `checks:` given as a YAML flow list; the problems land in *message ("" if none).
std::vector<Check> parse(const std::string& list, std::string* message = nullptr) {
  YamlReader y(YAML::Load("checks: " + list), "experiment", "checks.yaml");
  std::vector<Check> checks = checksFromYaml(y);
  const std::string problems = refusal([&] { y.throwIfProblems(); });
  if (message)
    *message = problems;
  else
    EXPECT_EQ(problems, "");
  return checks;
}

Check one(const std::string& entry) {
  const std::vector<Check> c = parse("[" + entry + "]");
  EXPECT_EQ(c.size(), 1u);
  return c.empty() ? Check() : c[0];
}

// Results made by hand: two pulls, estimate and truth as lists of six.
const char* kMetrics = R"(
missed_lockstep_steps: 0
settled_position_error_m: 0.25
label: fast
pulls:
  - {peak_translation_m: 0.2, law: 1.0, along: 1.0, end_hold_estimate: [1, 2, 3, 4, 5, 6]}
  - {peak_translation_m: 0.35, law: 2.0, along: 3.0, end_hold_estimate: [11, 12, 13, 14, 15, 16]}
)";

ExperimentResults results(const std::string& metrics = kMetrics) {
  ExperimentResults r;
  r.metrics = YAML::Load(metrics);
  return r;
}

const ExperimentResults* none(const std::string&) { return nullptr; }

std::vector<CheckOutcome> evaluate(const std::string& entry, const ExperimentResults& r) {
  std::vector<CheckOutcome> out;
  EXPECT_NO_THROW(out = evaluateCheck(one(entry), r, none)) << entry;
  return out;
}

// The passed flags of the outcomes, e.g. {true, false}; verdicts(entry, r) evaluates the entry first.
using Flags = std::vector<bool>;
Flags passed(const std::vector<CheckOutcome>& outcomes) {
  Flags p;
  for (const auto& o : outcomes) p.push_back(o.passed);
  return p;
}
Flags verdicts(const std::string& entry, const ExperimentResults& r) { return passed(evaluate(entry, r)); }

}  // namespace

TEST(Checks, EveryRelationWithANumber) {
  const std::vector<Check> c = parse(
      "[{quantity: a, lt: 1}, {quantity: a, le: 2}, {quantity: a, gt: 3}, {quantity: a, ge: 4},"
      " {quantity: a, eq: 5}, {quantity: a, near: 6, abs_tol: 0.5, source: paper}]");
  ASSERT_EQ(c.size(), 6u);
  const R relations[] = {R::kLess, R::kLessEqual, R::kGreater, R::kGreaterEqual, R::kEqual, R::kNear};
  for (std::size_t i = 0; i < 6; ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(c[i].quantity.path, "a");
    EXPECT_EQ(c[i].relation, relations[i]);
    ASSERT_TRUE(c[i].number.has_value());
    EXPECT_DOUBLE_EQ(*c[i].number, static_cast<double>(i + 1));
    EXPECT_TRUE(c[i].operand_experiment.empty());
  }
  EXPECT_DOUBLE_EQ(c[5].abs_tol, 0.5);
  EXPECT_DOUBLE_EQ(c[5].rel_tol, 0.0);
  EXPECT_EQ(c[5].source, "paper");
  EXPECT_EQ(c[0].source, "");
}

TEST(Checks, QuantityOperandsOwnOtherAndTimeSeries) {
  const Check own = one("{quantity: 'pulls[*].along', near: 'pulls[*].law', rel_tol: 0.15}");
  EXPECT_FALSE(own.number.has_value());
  EXPECT_EQ(own.operand.path, "pulls[*].law");
  EXPECT_TRUE(own.operand_experiment.empty());
  EXPECT_DOUBLE_EQ(own.rel_tol, 0.15);
  const Check other = one("{quantity: 'pulls[0].along', gt: {experiment: rope_pull_1, quantity: 'pulls[0].along'}}");
  EXPECT_EQ(other.relation, R::kGreater);
  EXPECT_EQ(other.operand_experiment, "rope_pull_1");
  EXPECT_EQ(other.operand.path, "pulls[0].along");
  const Check series = one("{quantity: {column: est_fx, divided_by: gt_fx, at_s: 5.0}, near: 0.63, rel_tol: 0.15}");
  EXPECT_TRUE(series.quantity.path.empty());
  EXPECT_EQ(series.quantity.column, "est_fx");
  EXPECT_EQ(series.quantity.divided_by, "gt_fx");
  EXPECT_DOUBLE_EQ(series.quantity.at_s, 5.0);
  const Check plain = one("{quantity: {column: est_tz, at_s: 2.5}, lt: {column: gt_tz, at_s: 3.0}}");
  EXPECT_EQ(plain.quantity.column, "est_tz");
  EXPECT_TRUE(plain.quantity.divided_by.empty());
  EXPECT_EQ(plain.operand.column, "gt_tz");
  EXPECT_DOUBLE_EQ(plain.operand.at_s, 3.0);
}

TEST(Checks, RefusalsAllReportedAtOnce) {
  std::string msg;
  parse(
      "[{quantity: a, lt: 1},"                               // 0: fine
      " {quantity: a},"                                      // 1: no relation
      " {quantity: a, lt: 1, gt: 0},"                        // 2: two relations
      " {quantity: a, near: 1},"                             // 3: near without tolerance
      " {quantity: a, near: 1, rel_tol: 0, abs_tol: 0},"     // 4: both zero
      " {quantity: a, near: 1, rel_tol: -0.1, abs_tol: 1},"  // 5: negative
      " {quantity: a, lt: 1, rel_tol: 0.1},"                 // 6: tolerance on a non-near
      " {lt: 1},"                                            // 7: no quantity
      " {quantity: {column: est_fx}, lt: 1}]",               // 8: time series without at_s
      &msg);
  EXPECT_NE(msg.find("checks.yaml"), std::string::npos) << msg;
  EXPECT_EQ(msg.find("checks[0]"), std::string::npos) << msg;
  for (const char* key :
       {"checks[1].quantity (a check needs exactly one", "checks[2].quantity (a check needs exactly one",
        "checks[3].rel_tol (near needs", "checks[4].rel_tol (near needs", "checks[5].rel_tol (near needs",
        "checks[6].rel_tol (tolerances belong to near only", "checks[7].quantity (missing",
        "checks[8].quantity.at_s (missing"})
    EXPECT_NE(msg.find(key), std::string::npos) << key << " not in: " << msg;
}

TEST(Checks, EveryRelationAtItsBoundaryAndAcross) {
  struct Case {
    const char* relation;
    double actual, operand;
    bool holds;
  };
  const Case cases[] = {{"lt", 0.25, 0.25, false}, {"lt", 0.2, 0.25, true},   {"le", 0.25, 0.25, true},
                        {"le", 0.3, 0.25, false},  {"gt", 0.25, 0.25, false}, {"gt", 0.3, 0.25, true},
                        {"ge", 0.25, 0.25, true},  {"ge", 0.2, 0.25, false},  {"eq", 0.25, 0.25, true},
                        {"eq", 0.2, 0.25, false}};
  for (const Case& c : cases) {
    const std::string entry = std::string("{quantity: v, ") + c.relation + ": " + std::to_string(c.operand) + "}";
    const auto out = evaluate(entry, results("v: " + std::to_string(c.actual)));
    SCOPED_TRACE(entry + " with v = " + std::to_string(c.actual));
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].passed, c.holds) << out[0].detail;
  }
}

TEST(Checks, NearToleranceIsRelativeToTheExpectedPlusAbsolute) {
  // expected -8, rel_tol 0.25, abs_tol 0.5: tol = 0.25 * |-8| + 0.5 = 2.5, so [-10.5, -5.5] holds.
  // (Relative to |actual| -5.5 would get 1.875 and fail; without the absolute value 0.5 - 2 < 0.)
  const std::string check = "{quantity: v, near: -8, rel_tol: 0.25, abs_tol: 0.5}";
  const double values[] = {-5.5, -10.5, -5.25, -10.75, -8.0};
  const bool holds[] = {true, true, false, false, true};
  for (int i = 0; i < 5; ++i) {
    const auto out = evaluate(check, results("v: " + std::to_string(values[i])));
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].passed, holds[i]) << values[i] << ": " << out[0].detail;
  }
}

TEST(Checks, EveryElementAndOperandsPairedByIndex) {
  const ExperimentResults r = results();
  // [*] against a number: 0.2 < 0.3 holds, 0.35 < 0.3 fails (a check that must fail fails).
  const auto each = evaluate("{quantity: 'pulls[*].peak_translation_m', lt: 0.3}", r);
  EXPECT_EQ(passed(each), (Flags{true, false}));
  ASSERT_EQ(each.size(), 2u);
  EXPECT_NE(each[0].what.find("pulls[0].peak_translation_m"), std::string::npos) << each[0].what;
  EXPECT_NE(each[1].what.find("pulls[1].peak_translation_m"), std::string::npos) << each[1].what;
  // [*] against [*], paired by index: along (1, 3) vs law (1, 2). Paired 1 ~ 1 holds, 3 ~ 2 fails (reversed
  // pairs would fail both). law < along: 1 < 1 fails, 2 < 3 holds (always the first operand: both fail;
  // reversed pairs: 1 < 3 holds, 2 < 1 fails).
  EXPECT_EQ(verdicts("{quantity: 'pulls[*].along', near: 'pulls[*].law', abs_tol: 0.01}", r), (Flags{true, false}));
  EXPECT_EQ(verdicts("{quantity: 'pulls[*].law', lt: 'pulls[*].along'}", r), (Flags{false, true}));
  // A single quantity operand applies to every element: 0.2 < 0.25 holds, 0.35 < 0.25 fails.
  EXPECT_EQ(verdicts("{quantity: 'pulls[*].peak_translation_m', lt: settled_position_error_m}", r),
            (Flags{true, false}));
  // A list index into the values: pulls[1].end_hold_estimate[5] is 16.
  EXPECT_EQ(verdicts("{quantity: 'pulls[1].end_hold_estimate[5]', eq: 16}", r), (Flags{true}));
  EXPECT_EQ(verdicts("{quantity: 'pulls[1].end_hold_estimate[4]', eq: 16}", r), (Flags{false}));
  // [*] in the middle and at the end: (6, 16) > 10; (1 ... 6) > 3.
  EXPECT_EQ(verdicts("{quantity: 'pulls[*].end_hold_estimate[5]', gt: 10}", r), (Flags{false, true}));
  EXPECT_EQ(verdicts("{quantity: 'pulls[0].end_hold_estimate[*]', gt: 3}", r),
            (Flags{false, false, false, true, true, true}));
  // Two values against six operands cannot pair: one failed outcome.
  const auto mismatch = evaluate("{quantity: 'pulls[*].law', lt: 'pulls[0].end_hold_estimate[*]'}", r);
  ASSERT_EQ(mismatch.size(), 1u);
  EXPECT_FALSE(mismatch[0].passed);
  EXPECT_NE(mismatch[0].detail.find("2 values against 6 operands"), std::string::npos) << mismatch[0].detail;
}

TEST(Checks, MissingDataIsAFailedOutcomeNotAThrow) {
  const ExperimentResults r = results();
  const std::pair<const char*, const char*> cases[] = {
      {"{quantity: no_such_key, lt: 1}", "not in the results"},
      {"{quantity: 'pulls[2].law', lt: 1}", "index beyond the list"},
      {"{quantity: 'pulls[0].end_hold_estimate[6]', lt: 1}", "index beyond the list"},
      {"{quantity: 'pulls[x].law', lt: 1}", "malformed quantity path"},
      {"{quantity: label, lt: 1}", "not a number"},
      {"{quantity: 'label[0]', lt: 1}", "not a list"},
      {"{quantity: 'pulls[0]', lt: 1}", "not a number"},
      {"{quantity: missed_lockstep_steps, lt: no_such_key}", "not in the results"},
      {"{quantity: {column: est_fx, at_s: 1.0}, lt: 1}", "no column 'est_fx'"},
      {"{quantity: 'pulls[0].law', gt: {experiment: rope_pull_9, quantity: 'pulls[0].law'}}", "rope_pull_9"},
  };
  for (const auto& [entry, why] : cases) {
    const auto out = evaluate(entry, r);
    ASSERT_EQ(out.size(), 1u) << entry;
    EXPECT_FALSE(out[0].passed) << entry;
    EXPECT_NE(out[0].detail.find(why), std::string::npos) << entry << ": " << out[0].detail;
  }
}

TEST(Checks, OtherExperimentsResults) {
  const ExperimentResults own = results();
  const ExperimentResults first = results("pulls: [{along: 2.5}]");
  auto other = [&](const std::string& name) { return name == "rope_pull_1" ? &first : nullptr; };
  // own pulls[0].along 1.0 vs rope_pull_1's 2.5; pulls[1].along 3.0 vs 2.5.
  const Check lt = one("{quantity: 'pulls[0].along', lt: {experiment: rope_pull_1, quantity: 'pulls[0].along'}}");
  const Check gt = one("{quantity: 'pulls[1].along', gt: {experiment: rope_pull_1, quantity: 'pulls[0].along'}}");
  const Check lost = one("{quantity: 'pulls[1].along', lt: {experiment: rope_pull_1, quantity: 'pulls[0].along'}}");
  EXPECT_EQ(passed(evaluateCheck(lt, own, other)), (Flags{true}));
  EXPECT_EQ(passed(evaluateCheck(gt, own, other)), (Flags{true}));
  EXPECT_EQ(passed(evaluateCheck(lost, own, other)), (Flags{false}));
}

// `times` scales another experiment's quantity: "at most half of it" (issue 13: the faster estimator's RMSE).
TEST(Checks, ScaledOperand) {
  const ExperimentResults own = results();  // pulls[0].along 1.0
  const ExperimentResults first = results("pulls: [{along: 2.5}]");
  auto other = [&](const std::string& name) { return name == "rope_pull_1" ? &first : nullptr; };
  // 1.0 <= 0.5 x 2.5 = 1.25 holds; 1.0 <= 0.3 x 2.5 = 0.75 does not.
  const Check half =
      one("{quantity: 'pulls[0].along', le: {experiment: rope_pull_1, quantity: 'pulls[0].along', times: 0.5}}");
  const Check tight =
      one("{quantity: 'pulls[0].along', le: {experiment: rope_pull_1, quantity: 'pulls[0].along', times: 0.3}}");
  EXPECT_EQ(passed(evaluateCheck(half, own, other)), (Flags{true}));
  EXPECT_EQ(passed(evaluateCheck(tight, own, other)), (Flags{false}));
  EXPECT_NE(half.describe().find("0.5 x rope_pull_1:pulls[0].along"), std::string::npos) << half.describe();
  for (const char* bad : {"0", "-1", ".nan", "twice"}) {
    const std::string entry =
        std::string("{checks: [{quantity: a, lt: {experiment: e, quantity: b, times: ") + bad + "}}]}";
    YamlReader y(YAML::Load(entry), "experiment");
    checksFromYaml(y);
    EXPECT_FALSE(y.ok()) << bad;
  }
}

// A [*] operand pairs by index even when it has one element: two own pulls against another experiment's one
// pull is a mismatch (a stale one-pull result would otherwise be compared with every pull), not a broadcast.
TEST(Checks, StarOperandWithOneElementIsNotBroadcast) {
  const ExperimentResults own = results();  // two pulls, along 1.0 and 3.0
  const ExperimentResults single = results("pulls: [{along: 0.5}]");
  auto other = [&](const std::string& name) { return name == "rope_pull_1" ? &single : nullptr; };
  const Check c = one("{quantity: 'pulls[*].along', gt: {experiment: rope_pull_1, quantity: 'pulls[*].along'}}");
  const auto outcomes = evaluateCheck(c, own, other);
  ASSERT_EQ(outcomes.size(), 1u);
  EXPECT_FALSE(outcomes[0].passed);
  EXPECT_NE(outcomes[0].detail.find("2 values against 1 operands"), std::string::npos) << outcomes[0].detail;
  // An indexed operand still applies to every element: 1.0 and 3.0 both > 0.5.
  const Check indexed = one("{quantity: 'pulls[*].along', gt: {experiment: rope_pull_1, quantity: 'pulls[0].along'}}");
  EXPECT_EQ(passed(evaluateCheck(indexed, own, other)), (Flags{true, true}));
}

// inf < 0.3 holds in IEEE arithmetic; a check must not pass on a value that is not finite (NaN neither).
TEST(Checks, NonFiniteValuesFail) {
  const ExperimentResults r = results("{a: .inf, b: -.inf, c: .nan, d: 0.1}");
  EXPECT_EQ(verdicts("{quantity: a, gt: 0.3}", r), (Flags{false}));
  EXPECT_EQ(verdicts("{quantity: b, lt: 0.3}", r), (Flags{false}));
  EXPECT_EQ(verdicts("{quantity: c, lt: 0.3}", r), (Flags{false}));
  EXPECT_EQ(verdicts("{quantity: d, lt: b}", r), (Flags{false}));  // a non-finite operand as well
  EXPECT_EQ(verdicts("{quantity: d, lt: 0.3}", r), (Flags{true}));
}

TEST(Checks, TimeSeriesQuantities) {
  TempDir dir;
  ASSERT_FALSE(dir.path().empty());
  // Columns by name: gt_fx comes before est_fx on purpose.
  dir.write("run.csv", "t,gt_fx,est_fx\n4.0,-10,0\n4.5,-10,-3\n5.0,-10,-6.25\n5.5,-10,-8\n");
  ExperimentResults r = results();
  r.series = TimeSeries::fromCsv(dir.path() + "/run.csv");
  // At 5.0 s: -6.25 / -10 = 0.625; within 0.15 * 0.6321206 = 0.0948 of 0.6321206.
  EXPECT_EQ(verdicts("{quantity: {column: est_fx, divided_by: gt_fx, at_s: 5.0}, near: 0.6321206, rel_tol: 0.15}", r),
            (Flags{true}));
  // At 4.6 s the first sample at or after is 5.0 s (-6.25), not 4.5 s (-3).
  EXPECT_EQ(verdicts("{quantity: {column: est_fx, at_s: 4.6}, eq: -6.25}", r), (Flags{true}));
  // At 4.5 s: 0.3, far from 0.63 (a check that must fail fails).
  EXPECT_EQ(verdicts("{quantity: {column: est_fx, divided_by: gt_fx, at_s: 4.5}, near: 0.6321206, rel_tol: 0.15}", r),
            (Flags{false}));
  // Past the last sample, or a missing denominator: failed outcomes.
  EXPECT_EQ(verdicts("{quantity: {column: est_fx, at_s: 6.0}, lt: 0}", r), (Flags{false}));
  EXPECT_EQ(verdicts("{quantity: {column: est_fx, divided_by: gt_fy, at_s: 5.0}, lt: 1}", r), (Flags{false}));
}

TEST(TimeSeries, LooksUpByColumnNameAtOrAfterT) {
  TempDir dir;
  ASSERT_FALSE(dir.path().empty());
  const TimeSeries ts = TimeSeries::fromCsv(dir.write("a.csv", "t,b,a\n0.0,1,10\n0.5,2,20\n1.0,3,30\n"));
  EXPECT_EQ(ts.columns(), (std::vector<std::string>{"t", "b", "a"}));
  EXPECT_EQ(ts.size(), 3u);
  EXPECT_TRUE(ts.hasColumn("a"));
  EXPECT_FALSE(ts.hasColumn("c"));
  EXPECT_EQ(ts.at("a", 0.5), 20.0);  // exactly at a sample
  EXPECT_EQ(ts.at("b", 0.5), 2.0);
  EXPECT_EQ(ts.at("a", 0.2), 20.0);  // the first at or after
  EXPECT_EQ(ts.at("a", -1.0), 10.0);
  EXPECT_EQ(ts.at("t", 0.7), 1.0);
  EXPECT_FALSE(ts.at("a", 1.5).has_value());
  EXPECT_FALSE(ts.at("c", 0.0).has_value());
}

TEST(TimeSeries, MalformedCsvIsRefusedNamingFileAndLine) {
  TempDir dir;
  ASSERT_FALSE(dir.path().empty());
  auto refused = [&](const std::string& file, const std::string& text) {
    const std::string path = dir.write(file, text);
    const std::string msg = refusal([&] { TimeSeries::fromCsv(path); });
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    return msg;
  };
  EXPECT_NE(refused("cells.csv", "t,a\n0.0,1\n0.5\n").find("line 3"), std::string::npos);
  const std::string word = refused("word.csv", "t,a\n0.0,1\n0.5,2\n1.0,abc\n");
  EXPECT_NE(word.find("line 4"), std::string::npos) << word;
  EXPECT_NE(word.find("'abc'"), std::string::npos) << word;
  EXPECT_NE(refused("suffix.csv", "t,a\n0.0,1x\n").find("line 2"), std::string::npos);
  EXPECT_NE(refused("first.csv", "time,a\n0.0,1\n").find("the first column must be 't'"), std::string::npos);
  EXPECT_NE(refused("empty.csv", "").find("no header"), std::string::npos);
  EXPECT_NE(refusal([&] { TimeSeries::fromCsv(dir.path() + "/missing.csv"); }).find("missing.csv"), std::string::npos);
}

TEST(Checks, LoadsResultsAndRefusesMissingFiles) {
  TempDir dir;
  ASSERT_FALSE(dir.path().empty());
  dir.write("run.yaml", kMetrics);
  dir.write("run.csv", "t,est_fx\n0.0,1.5\n");
  const ExperimentResults r = loadExperimentResults(dir.path(), "run");
  EXPECT_EQ(r.metrics["pulls"][1]["law"].as<double>(), 2.0);
  EXPECT_EQ(r.series.at("est_fx", 0.0), 1.5);
  EXPECT_NE(refusal([&] { loadExperimentResults(dir.path(), "gone"); }).find("gone.yaml"), std::string::npos);
  dir.write("half.yaml", kMetrics);
  EXPECT_NE(refusal([&] { loadExperimentResults(dir.path(), "half"); }).find("half.csv"), std::string::npos);
}

TEST(Checks, UniversalChecksAssertNoMissedLockstepStepAndNothingLateBesideTheChain) {
  const std::vector<Check> u = universalChecks();
  ASSERT_EQ(u.size(), 3u);
  EXPECT_EQ(u[0].quantity.path, "missed_lockstep_steps");
  EXPECT_EQ(u[0].relation, R::kEqual);
  ASSERT_TRUE(u[0].number.has_value());
  EXPECT_EQ(*u[0].number, 0.0);
  EXPECT_FALSE(u[0].source.empty());
  EXPECT_EQ(passed(evaluateCheck(u[0], results("missed_lockstep_steps: 0"), none)), (Flags{true}));
  EXPECT_EQ(passed(evaluateCheck(u[0], results("missed_lockstep_steps: 3"), none)), (Flags{false}));
  EXPECT_EQ(passed(evaluateCheck(u[0], results("samples: 10"), none)), (Flags{false}));
  EXPECT_EQ(u[1].quantity.path, "lockstep_surface_estimates_late");
  EXPECT_EQ(u[1].relation, R::kEqual);
  EXPECT_EQ(passed(evaluateCheck(u[1], results("lockstep_surface_estimates_late: 0"), none)), (Flags{true}));
  EXPECT_EQ(passed(evaluateCheck(u[1], results("lockstep_surface_estimates_late: 1"), none)), (Flags{false}));
  EXPECT_EQ(u[2].quantity.path, "lockstep_planner_late");
  EXPECT_EQ(u[2].relation, R::kEqual);
  EXPECT_EQ(passed(evaluateCheck(u[2], results("lockstep_planner_late: 0"), none)), (Flags{true}));
  EXPECT_EQ(passed(evaluateCheck(u[2], results("lockstep_planner_late: 2"), none)), (Flags{false}));
}
