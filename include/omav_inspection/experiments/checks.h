// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <yaml-cpp/yaml.h>

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "omav_inspection/experiments/time_series.h"

namespace omav_inspection {

class YamlReader;

// Where a checked number comes from: a path into an experiment's results (results/<name>.yaml), or a sample
// of its time series (results/<name>.csv) read by column name.
//   results path: dotted keys, a list element by index or every element with [*]:
//     missed_lockstep_steps, pulls[0].peak_yaw_rad, pulls[*].end_hold_estimate[5]
//   time series:  {column: est_fx, divided_by: gt_fx, at_s: 5.0}  (the first sample at or after at_s)
struct Quantity {
  std::string path;        // results path; empty for a time-series sample
  std::string column;      // time series: the column
  std::string divided_by;  // time series: optional denominator column
  double at_s = 0.0;       // [s] time series: sample time
  std::string describe() const;
};

// One check of an experiment, as its file states it (schema: config/experiments/README.md):
//   checks:
//     - {quantity: pulls[*].peak_translation_m, lt: 0.3, source: "paper VI-B test 3: < 0.3 m under 25 N"}
//     - {quantity: pulls[*].end_hold_along_pull_m, near: pulls[*].law_end_hold_along_pull_m, rel_tol: 0.15,
//        source: law}
//     - {quantity: pulls[0].end_hold_along_pull_m, gt: {experiment: rope_pull_1,
//        quantity: pulls[0].end_hold_along_pull_m}, source: "paper VI-B: test 2 moves more than test 1"}
// The relation is one of lt, le, gt, ge, eq, near; its operand a number, a quantity of the same experiment, or
// {experiment, quantity[, times]} of another one (times: a factor on it). A [*] quantity is checked element by element;
// a [*] operand pairs by index (the counts must match), a single operand applies to every element. A value that is not
// finite fails. near: |actual - expected| <= rel_tol |expected| + abs_tol.
struct Check {
  enum class Relation { kLess, kLessEqual, kGreater, kGreaterEqual, kEqual, kNear };
  Quantity quantity;
  Relation relation = Relation::kEqual;
  std::optional<double> number;    // the operand, when it is a number
  Quantity operand;                // the operand, when it is a quantity
  std::string operand_experiment;  // its experiment; empty = this one
  double operand_times = 1.0;      // [-] another experiment's quantity scaled ({..., times: 0.5}: "half of it")
  double rel_tol = 0.0;            // [-] near only
  double abs_tol = 0.0;            // [unit of the quantity] near only
  std::string source;              // what the bound is: the paper's figure, the law, an issue's tolerance
  std::string describe() const;    // "pulls[*].peak_translation_m < 0.3 (paper ...)"
};

// Reads `checks:` of an experiment file (a list of maps as above), recording every problem in `reader`.
std::vector<Check> checksFromYaml(YamlReader& reader);

// An experiment's recorded results: the metrics document and the time series.
struct ExperimentResults {
  YAML::Node metrics;  // results/<name>.yaml
  TimeSeries series;   // results/<name>.csv
};

// Reads <results_dir>/<name>.yaml and .csv; throws std::invalid_argument naming the file it cannot read.
ExperimentResults loadExperimentResults(const std::string& results_dir, const std::string& name);

// The outcome of one element of a check.
struct CheckOutcome {
  std::string what;  // the check and the element, e.g. "pulls[1].peak_translation_m < 0.3 (paper ...)"
  bool passed = false;
  std::string detail;  // "0.232 < 0.3" or why it could not be evaluated (a missing quantity fails)
};

// Evaluates `check` on `own`; `other(name)` gives another experiment's results (nullptr if it has none, which
// fails the check). Never throws for missing data: a quantity that cannot be found is a failed outcome.
std::vector<CheckOutcome> evaluateCheck(const Check& check, const ExperimentResults& own,
                                        const std::function<const ExperimentResults*(const std::string&)>& other);

// The checks every experiment gets without stating them: no missed lockstep step, no surface estimate and no planner
// progress late (the lockstep plant's waits beside the chain).
std::vector<Check> universalChecks();

}  // namespace omav_inspection
