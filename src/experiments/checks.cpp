// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/experiments/checks.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "omav_inspection/common/yaml_reader.h"

namespace omav_inspection {
namespace {

struct RelationName {
  const char* key;
  const char* symbol;
  Check::Relation relation;
};
constexpr RelationName kRelations[] = {
    {"lt", "<", Check::Relation::kLess},    {"le", "<=", Check::Relation::kLessEqual},
    {"gt", ">", Check::Relation::kGreater}, {"ge", ">=", Check::Relation::kGreaterEqual},
    {"eq", "==", Check::Relation::kEqual},  {"near", "~", Check::Relation::kNear},
};

const char* symbol(Check::Relation r) {
  for (const auto& n : kRelations)
    if (n.relation == r) return n.symbol;
  return "?";
}

std::string number(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

// A quantity from a scalar (a results path) or a map (a time-series sample) at `key` of `y`.
Quantity quantityFromYaml(YamlReader& y, const std::string& key) {
  Quantity q;
  const YAML::Node n = y.node(key);
  if (n.IsMap()) {
    q.column = y.text(key + ".column");
    if (y.has(key + ".divided_by")) q.divided_by = y.text(key + ".divided_by");
    q.at_s = y.number(key + ".at_s");
  } else {
    q.path = y.text(key);
  }
  return q;
}

// One step of a results path: a key, optionally indexed ([3]) or expanded ([*]).
struct Step {
  std::string key;
  bool indexed = false, every = false;
  std::size_t index = 0;
};

bool parsePath(const std::string& path, std::vector<Step>* steps) {
  std::stringstream ss(path);
  for (std::string part; std::getline(ss, part, '.');) {
    Step s;
    const auto open = part.find('[');
    s.key = part.substr(0, open);
    if (open != std::string::npos) {
      if (part.back() != ']') return false;
      const std::string inner = part.substr(open + 1, part.size() - open - 2);
      s.indexed = true;
      if (inner == "*") {
        s.every = true;
      } else {
        if (inner.empty() || inner.find_first_not_of("0123456789") != std::string::npos) return false;
        s.index = static_cast<std::size_t>(std::stoul(inner));
      }
    }
    if (s.key.empty() && !s.indexed) return false;
    steps->push_back(s);
  }
  return !steps->empty();
}

// One value of a quantity: its label ("pulls[1].peak_yaw_rad") and the number, or why there is none.
struct Value {
  std::string label;
  std::optional<double> number;
  std::string problem;
};

void collect(const YAML::Node& node, const std::vector<Step>& steps, std::size_t i, const std::string& label,
             std::vector<Value>* out) {
  if (i == steps.size()) {
    double v = 0.0;
    if (node.IsScalar() && YAML::convert<double>::decode(node, v))
      out->push_back({label, v, ""});
    else
      out->push_back({label, std::nullopt, "not a number in the results"});
    return;
  }
  const Step& s = steps[i];
  const std::string here = label.empty() ? s.key : label + (s.key.empty() ? "" : "." + s.key);
  YAML::Node n = node;
  if (!s.key.empty()) {
    if (!node.IsMap() || !node[s.key]) {
      out->push_back({here, std::nullopt, "not in the results"});
      return;
    }
    n.reset(node[s.key]);
  }
  if (!s.indexed) return collect(n, steps, i + 1, here, out);
  if (!n.IsSequence()) {
    out->push_back({here, std::nullopt, "not a list in the results"});
    return;
  }
  if (s.every) {
    if (n.size() == 0) out->push_back({here + "[*]", std::nullopt, "empty list in the results"});
    for (std::size_t k = 0; k < n.size(); ++k) collect(n[k], steps, i + 1, here + "[" + std::to_string(k) + "]", out);
    return;
  }
  if (s.index >= n.size()) {
    out->push_back({here + "[" + std::to_string(s.index) + "]", std::nullopt, "index beyond the list"});
    return;
  }
  collect(n[s.index], steps, i + 1, here + "[" + std::to_string(s.index) + "]", out);
}

std::vector<Value> valuesOf(const Quantity& q, const ExperimentResults& r) {
  if (q.path.empty()) {
    const auto num = r.series.at(q.column, q.at_s);
    if (!num) return {{q.describe(), std::nullopt, "no column '" + q.column + "' or no sample at that time"}};
    if (q.divided_by.empty()) return {{q.describe(), *num, ""}};
    const auto den = r.series.at(q.divided_by, q.at_s);
    if (!den) return {{q.describe(), std::nullopt, "no column '" + q.divided_by + "'"}};
    return {{q.describe(), *num / *den, ""}};
  }
  std::vector<Step> steps;
  if (!parsePath(q.path, &steps)) return {{q.path, std::nullopt, "malformed quantity path"}};
  std::vector<Value> out;
  collect(r.metrics, steps, 0, "", &out);
  return out;
}

bool holds(Check::Relation r, double a, double b, double tol) {
  switch (r) {
    case Check::Relation::kLess:
      return a < b;
    case Check::Relation::kLessEqual:
      return a <= b;
    case Check::Relation::kGreater:
      return a > b;
    case Check::Relation::kGreaterEqual:
      return a >= b;
    case Check::Relation::kEqual:
      return a == b;
    case Check::Relation::kNear:
      return std::abs(a - b) <= tol;
  }
  return false;
}

}  // namespace

std::string Quantity::describe() const {
  if (!path.empty()) return path;
  return column + (divided_by.empty() ? "" : " / " + divided_by) + " at t = " + number(at_s) + " s";
}

std::string Check::describe() const {
  std::string rhs = number ? omav_inspection::number(*number)
                           : (operand_times != 1.0 ? omav_inspection::number(operand_times) + " x " : "") +
                                 (operand_experiment.empty() ? "" : operand_experiment + ":") + operand.describe();
  std::string s = quantity.describe() + " " + symbol(relation) + " " + rhs;
  if (relation == Relation::kNear)
    s += " (rel_tol " + omav_inspection::number(rel_tol) + ", abs_tol " + omav_inspection::number(abs_tol) + ")";
  if (!source.empty()) s += " [" + source + "]";
  return s;
}

std::vector<Check> checksFromYaml(YamlReader& y) {
  std::vector<Check> out;
  const std::size_t n = y.listSize("checks");
  for (std::size_t i = 0; i < n; ++i) {
    YamlReader c = y.element("checks", i);
    Check check;
    check.quantity = quantityFromYaml(c, "quantity");
    int relations = 0;
    for (const auto& r : kRelations) {
      if (!c.has(r.key)) continue;
      ++relations;
      check.relation = r.relation;
      const YAML::Node operand = c.node(r.key);
      double v = 0.0;
      if (operand.IsScalar() && YAML::convert<double>::decode(operand, v)) {
        check.number = v;
      } else if (operand.IsMap() && operand["experiment"]) {
        check.operand_experiment = c.text(std::string(r.key) + ".experiment");
        check.operand = quantityFromYaml(c, std::string(r.key) + ".quantity");
        if (operand["times"]) {
          check.operand_times = c.number(std::string(r.key) + ".times");
          if (!(std::isfinite(check.operand_times) && check.operand_times > 0.0))
            c.fail(std::string(r.key) + ".times", "must be a finite factor > 0");
        }
      } else {
        check.operand = quantityFromYaml(c, r.key);
      }
    }
    if (relations != 1) c.fail("quantity", "a check needs exactly one of lt, le, gt, ge, eq, near");
    if (check.relation == Check::Relation::kNear) {
      check.rel_tol = c.has("rel_tol") ? c.number("rel_tol") : 0.0;
      check.abs_tol = c.has("abs_tol") ? c.number("abs_tol") : 0.0;
      if (!(check.rel_tol >= 0.0 && check.abs_tol >= 0.0 && check.rel_tol + check.abs_tol > 0.0))
        c.fail("rel_tol", "near needs rel_tol and/or abs_tol, each >= 0 and not both 0");
    } else if (c.has("rel_tol") || c.has("abs_tol")) {
      c.fail("rel_tol", "tolerances belong to near only");
    }
    check.source = c.has("source") ? c.text("source") : "";
    out.push_back(check);
  }
  return out;
}

ExperimentResults loadExperimentResults(const std::string& results_dir, const std::string& name) {
  ExperimentResults r;
  r.metrics = loadYamlFile(results_dir + "/" + name + ".yaml", "experiment results");
  r.series = TimeSeries::fromCsv(results_dir + "/" + name + ".csv");
  return r;
}

std::vector<CheckOutcome> evaluateCheck(const Check& check, const ExperimentResults& own,
                                        const std::function<const ExperimentResults*(const std::string&)>& other) {
  const std::string what = check.describe();
  const std::vector<Value> actual = valuesOf(check.quantity, own);
  std::vector<Value> expected;
  if (check.number) {
    expected.push_back({omav_inspection::number(*check.number), *check.number, ""});
  } else {
    const ExperimentResults* source = check.operand_experiment.empty() ? &own : other(check.operand_experiment);
    if (source == nullptr)
      return {{what, false, "no results of experiment '" + check.operand_experiment + "' (run it first)"}};
    expected = valuesOf(check.operand, *source);
    for (Value& e : expected)
      if (e.number) e.number = *e.number * check.operand_times;
  }
  // A [*] operand pairs element by element, so its count must match even when it is 1; a single operand (a
  // number, an indexed path) applies to every element.
  const bool paired = check.operand.path.find("[*]") != std::string::npos;
  if ((paired || expected.size() != 1) && expected.size() != actual.size())
    return {{what, false,
             std::to_string(actual.size()) + " values against " + std::to_string(expected.size()) + " operands"}};
  std::vector<CheckOutcome> out;
  for (std::size_t i = 0; i < actual.size(); ++i) {
    const Value& a = actual[i];
    const Value& b = expected.size() == 1 ? expected[0] : expected[i];
    CheckOutcome o;
    o.what = what + (actual.size() > 1 ? " at " + a.label : "");
    if (!a.number || !b.number) {
      o.detail = !a.number ? a.label + ": " + a.problem : b.label + ": " + b.problem;
      out.push_back(o);
      continue;
    }
    if (!std::isfinite(*a.number) || !std::isfinite(*b.number)) {  // inf < 0.3 would hold: no bound on inf
      o.detail = a.label + " = " + omav_inspection::number(*a.number) + " against " +
                 omav_inspection::number(*b.number) + ": not finite";
      out.push_back(o);
      continue;
    }
    const double tol = check.rel_tol * std::abs(*b.number) + check.abs_tol;
    o.passed = holds(check.relation, *a.number, *b.number, tol);
    o.detail = a.label + " = " + omav_inspection::number(*a.number) + " " + symbol(check.relation) + " " +
               omav_inspection::number(*b.number) +
               (check.relation == Check::Relation::kNear ? " +/- " + omav_inspection::number(tol) : "") +
               (o.passed ? ": holds" : ": FAILS");
    out.push_back(o);
  }
  return out;
}

std::vector<Check> universalChecks() {
  Check missed;
  missed.quantity.path = "missed_lockstep_steps";
  missed.relation = Check::Relation::kEqual;
  missed.number = 0.0;
  missed.source = "lockstep: every sample answered (README.md, Frames and time)";
  Check late = missed;  // the planner saw the same surface estimates as on an idle machine
  late.quantity.path = "lockstep_surface_estimates_late";
  late.source = "lockstep: every ToF cloud's surface estimate in before it is due (README.md, Frames and time)";
  Check planner = missed;  // the controller flew the same trajectories as on an idle machine
  planner.quantity.path = "lockstep_planner_late";
  planner.source = "lockstep: the planner through every odometry sample before it is due (README.md, Frames and time)";
  return {missed, late, planner};
}

}  // namespace omav_inspection
