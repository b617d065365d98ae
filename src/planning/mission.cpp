// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/planning/mission.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "omav_inspection/common/yaml_reader.h"

namespace omav_inspection {
namespace {

constexpr double kDeg = M_PI / 180.0;

// The value as written, for a refusal: a scalar as is, a list or map in flow style.
std::string show(const YAML::Node& n) {
  if (!n.IsDefined()) return "(absent)";
  if (n.IsNull()) return "~";
  if (n.IsScalar()) return n.Scalar();
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

// A finite number written as a plain scalar ("5" quoted is text, as YamlReader::number refuses it).
bool finiteNumber(const YAML::Node& n, double* out) {
  return n.IsScalar() && n.Tag() != "!" && YAML::convert<double>::decode(n, *out) && std::isfinite(*out);
}

struct StepSchema {
  const char* name;
  MissionStep::Kind kind;
  std::vector<std::string> keys;  // besides `step`
};

const std::vector<StepSchema>& stepSchemas() {
  static const std::vector<StepSchema> kSchemas = {
      {"approach", MissionStep::Kind::kApproach, {"position_m", "yaw_deg", "attitude_rpy_deg", "standoff_m"}},
      {"contact", MissionStep::Kind::kContact, {"depth_m", "force_n", "speed_m_s", "tare_s"}},
      {"slide", MissionStep::Kind::kSlide, {"depth_m", "direction_t", "speed_m_s", "length_m"}},
      {"path", MissionStep::Kind::kPath, {"depth_m", "speed_m_s", "points_t_m"}},
      {"dwell", MissionStep::Kind::kDwell, {"duration_s"}},
      {"measure", MissionStep::Kind::kMeasure, {"timeout_s", "attempts"}},
      {"retreat", MissionStep::Kind::kRetreat, {"standoff_m"}},
      {"land", MissionStep::Kind::kLand, {"height_m"}}};
  return kSchemas;
}

std::string join(const std::vector<std::string>& words, const char* separator) {
  std::string out;
  for (const auto& w : words) out += (out.empty() ? "" : separator) + w;
  return out;
}

// The fields of one step (a map), every problem recorded in the mission's reader as
// "step <i> (<kind>).<key> (= <value>: <problem>)". Absent keys leave the field as it is.
class StepReader {
 public:
  StepReader(YamlReader* y, const YAML::Node& step, std::string label) : y_(y), step_(step), label_(std::move(label)) {}

  void fail(const std::string& key, const YAML::Node& value, const std::string& problem) {
    y_->fail(label_ + "." + key, "= " + show(value) + ": " + problem);
  }
  void failNumber(const std::string& key, double value, const std::string& problem) {
    y_->fail(label_ + "." + key, "= " + std::to_string(value) + ": " + problem);
  }
  bool number(const std::string& key, double* out) {
    const YAML::Node n = step_[key];
    if (!n) return false;
    double v = 0.0;
    if (!finiteNumber(n, &v)) {
      fail(key, n, "not a finite number");
      return false;
    }
    *out = v;
    return true;
  }
  // Exactly `size` finite numbers.
  bool numbers(const std::string& key, std::size_t size, std::vector<double>* out) {
    const YAML::Node n = step_[key];
    if (!n) return false;
    if (!readList(n, size, out)) {
      fail(key, n, "needs a list of " + std::to_string(size) + " finite numbers");
      return false;
    }
    return true;
  }
  // A list of [x, y] points.
  bool points(const std::string& key, std::vector<Vector2>* out) {
    const YAML::Node n = step_[key];
    if (!n) return false;
    std::vector<Vector2> points;
    bool ok = n.IsSequence();
    for (std::size_t i = 0; ok && i < n.size(); ++i) {
      std::vector<double> xy;
      ok = readList(n[i], 2, &xy);
      if (ok) points.emplace_back(xy[0], xy[1]);
      if (!ok) fail(key + "[" + std::to_string(i) + "]", n[i], "needs a list of 2 finite numbers [x_t, y_t]");
    }
    if (!n.IsSequence()) fail(key, n, "needs a list of [x_t, y_t] points");
    if (ok) *out = points;
    return ok;
  }

 private:
  static bool readList(const YAML::Node& n, std::size_t size, std::vector<double>* out) {
    if (!n.IsSequence() || n.size() != size) return false;
    std::vector<double> v(size, 0.0);
    for (std::size_t i = 0; i < size; ++i)
      if (!finiteNumber(n[i], &v[i])) return false;
    *out = v;
    return true;
  }

  YamlReader* y_;
  const YAML::Node step_;  // const: yaml-cpp's non-const operator[] would insert keys
  std::string label_;
};

// The fields of a step of kind s->kind, from `r` into `s`.
void readStepFields(StepReader& r, MissionStep* s) {
  std::vector<double> v;
  double yaw_deg = 0.0;
  switch (s->kind) {
    case MissionStep::Kind::kApproach:
      if (r.numbers("position_m", 3, &v)) s->position_W = Vector3(v[0], v[1], v[2]);
      if (r.number("yaw_deg", &yaw_deg))
        s->attitude_WB = Quaternion(Eigen::AngleAxisd(yaw_deg * kDeg, Vector3::UnitZ()));
      if (r.numbers("attitude_rpy_deg", 3, &v))  // fixed axes x, then y, then z: R = Rz(yaw) Ry(pitch) Rx(roll)
        s->attitude_WB = Quaternion(Eigen::AngleAxisd(v[2] * kDeg, Vector3::UnitZ()) *
                                    Eigen::AngleAxisd(v[1] * kDeg, Vector3::UnitY()) *
                                    Eigen::AngleAxisd(v[0] * kDeg, Vector3::UnitX()));
      r.number("standoff_m", &s->standoff_m);
      break;
    case MissionStep::Kind::kContact:
      r.number("depth_m", &s->depth_m);
      r.number("force_n", &s->force_n);
      r.number("speed_m_s", &s->speed_m_s);
      r.number("tare_s", &s->tare_s);
      break;
    case MissionStep::Kind::kSlide:
      r.number("depth_m", &s->depth_m);
      if (r.numbers("direction_t", 2, &v)) s->direction_T = Vector2(v[0], v[1]);
      r.number("speed_m_s", &s->speed_m_s);
      r.number("length_m", &s->length_m);
      break;
    case MissionStep::Kind::kPath:
      r.number("depth_m", &s->depth_m);
      r.number("speed_m_s", &s->speed_m_s);
      r.points("points_t_m", &s->path_T);
      break;
    case MissionStep::Kind::kDwell:
      r.number("duration_s", &s->duration_s);
      break;
    case MissionStep::Kind::kMeasure: {
      r.number("timeout_s", &s->timeout_s);
      double attempts = 0.0;
      if (r.number("attempts", &attempts)) {
        if (attempts == std::floor(attempts) && std::abs(attempts) < 1e6)
          s->attempts = static_cast<int>(attempts);
        else
          r.failNumber("attempts", attempts, "must be a whole number");
      }
      break;
    }
    case MissionStep::Kind::kRetreat:
      r.number("standoff_m", &s->standoff_m);
      break;
    case MissionStep::Kind::kLand:
      r.number("height_m", &s->land_height_m);
      break;
  }
}

// One element of the mission; false if it is not a step at all.
bool readStep(YamlReader* y, const YAML::Node& node, std::size_t index, MissionStep* step) {
  const std::string at = "step " + std::to_string(index);
  std::vector<std::string> names;
  for (const auto& s : stepSchemas()) names.emplace_back(s.name);
  if (!node.IsMap()) {
    y->fail(at, "= " + show(node) + ": must be a map with `step: " + join(names, " | ") + "`");
    return false;
  }
  const YAML::Node kind = node["step"];
  const std::string kind_name = kind && kind.IsScalar() ? kind.Scalar() : "";
  const auto schema = std::find_if(stepSchemas().begin(), stepSchemas().end(),
                                   [&](const StepSchema& s) { return kind_name == s.name; });
  if (schema == stepSchemas().end()) {
    y->fail(at + " (" + (kind_name.empty() ? "?" : kind_name) + ").step",
            "= " + show(kind) + ": unknown step (one of " + join(names, " | ") + ")");
    return false;
  }
  const std::string label = at + " (" + kind_name + ")";
  StepReader r(y, node, label);
  for (const auto& kv : node) {
    const std::string key = kv.first.as<std::string>("");
    if (key != "step" && std::find(schema->keys.begin(), schema->keys.end(), key) == schema->keys.end())
      r.fail(key, kv.second, "unknown key (" + kind_name + " takes " + join(schema->keys, ", ") + ")");
  }
  step->kind = schema->kind;
  readStepFields(r, step);
  return true;
}

}  // namespace

SurfacePlannerParams surfacePlannerParamsFromYaml(const YAML::Node& root, const std::string& source) {
  YamlReader y(root, "controller config", source);
  SurfacePlannerParams p;
  p.horizon_s = y.number("surface_planner.horizon_s");
  p.knot_dt_s = y.number("surface_planner.knot_dt_s");
  p.max_speed_m_s = y.number("surface_planner.max_speed_m_s");
  p.max_acceleration_m_s2 = y.number("surface_planner.max_acceleration_m_s2");
  p.max_rotation_rate_rad_s = y.number("surface_planner.max_rotation_rate_rad_s");
  p.blend_s = y.number("surface_planner.blend_s");
  p.max_depth_m = y.number("surface_planner.max_depth_m");
  p.stable_normal_deg = y.number("surface_planner.stable_normal_deg");
  p.stable_distance_m = y.number("surface_planner.stable_distance_m");
  p.stable_updates = static_cast<int>(y.integer("surface_planner.stable_updates", -999999, 999999,
                                                "must be a whole number"));  // range: validate()
  p.max_estimate_age_s = y.number("surface_planner.max_estimate_age_s");
  p.lost_hold_s = y.number("surface_planner.lost_hold_s");
  p.lost_retreat_s = y.number("surface_planner.lost_retreat_s");
  p.reached_m = y.number("surface_planner.reached_m");
  p.vertical_deg = y.number("surface_planner.vertical_deg");
  p.max_push_fraction = y.number("surface_planner.max_push_fraction");
  y.refuseUnknownKeys("surface_planner", {"horizon_s", "knot_dt_s", "max_speed_m_s", "max_acceleration_m_s2",
                                          "max_rotation_rate_rad_s", "blend_s", "max_depth_m", "stable_normal_deg",
                                          "stable_distance_m", "stable_updates", "max_estimate_age_s", "lost_hold_s",
                                          "lost_retreat_s", "reached_m", "vertical_deg", "max_push_fraction"});
  return y.checked(p);
}

ContactDetectorParams contactDetectorParamsFromYaml(const YAML::Node& root, const std::string& source) {
  YamlReader y(root, "controller config", source);
  ContactDetectorParams p;
  p.on_force_n = y.number("contact.on_force_n");
  p.off_force_n = y.number("contact.off_force_n");
  p.on_samples = static_cast<int>(y.integer("contact.on_samples", -999999, 999999, "must be a whole number"));
  p.off_samples = static_cast<int>(y.integer("contact.off_samples", -999999, 999999, "must be a whole number"));
  y.refuseUnknownKeys("contact", {"on_force_n", "off_force_n", "on_samples", "off_samples"});
  return y.checked(p);
}

std::vector<MissionStep> missionFromYaml(const YAML::Node& steps, const std::string& source) {
  YamlReader y(steps, "mission", source);
  if (!steps.IsSequence())
    throw std::invalid_argument(y.context() + ": = " + show(steps) + ": must be a list of steps");
  std::vector<MissionStep> mission;
  mission.reserve(steps.size());
  for (std::size_t i = 0; i < steps.size(); ++i) {
    MissionStep step;
    if (readStep(&y, steps[i], i, &step)) mission.push_back(step);
  }
  y.throwIfProblems();
  return mission;
}

}  // namespace omav_inspection
