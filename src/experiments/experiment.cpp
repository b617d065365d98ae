// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/experiments/experiment.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "omav_inspection/common/yaml_reader.h"
#include "omav_inspection/planning/mission.h"

namespace omav_inspection {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

}  // namespace

ExperimentSpec experimentFromYaml(const YAML::Node& root, const std::string& source, double tool_length_m) {
  YamlReader y(root, "experiment", source);
  ExperimentSpec e;
  e.name = y.text("name");
  e.description = y.has("description") ? y.text("description") : "";
  e.scene = y.text("scene");
  e.preset = y.text("preset");
  e.estimation = y.text("estimation");
  if (y.has("estimation") && e.estimation != "external" && e.estimation != "onboard")
    y.fail("estimation", "'" + e.estimation + "' is neither external nor onboard");
  if (y.has("estimator")) e.estimator = y.text("estimator");  // resolved (and refused) by the estimator nodelet
  if (y.has("analysis")) {
    e.analysis = y.text("analysis");
    if (e.analysis != "force_eval")
      y.fail("analysis", "'" + e.analysis + "' is not an analysis (known: force_eval, scripts/force_eval.py)");
  }
  e.arm_pitch_deg = y.number("arm_pitch_deg");
  e.duration_s = y.number("duration_s");
  e.reference_position_W = y.vector3("reference.position_m");
  e.reference_yaw_rad = y.number("reference.yaw_deg") * kDeg;
  if (y.has("measure_from_s")) e.measure_from_s = y.number("measure_from_s");
  if (y.has("start")) {
    const std::string start = y.text("start");
    if (start == "ground")
      e.start = ExperimentSpec::Start::kGround;
    else if (start != "hover")
      y.fail("start", "'" + start + "' is neither ground nor hover");
  }
  if (y.has("pulls")) {
    YamlReader pulls = y.at("pulls");
    bool rope = false;
    double rope_length = 0.0, tremor = 0.0;
    if (pulls.has("rope")) {
      rope = true;
      rope_length = pulls.number("rope.length_m");
      tremor = pulls.number("rope.tremor_rms_n");
      if (!(rope_length >= 0.5)) pulls.fail("rope.length_m", "= " + std::to_string(rope_length) + " must be >= 0.5 m");
      if (!(tremor >= 0.0 && tremor <= 5.0))
        pulls.fail("rope.tremor_rms_n", "= " + std::to_string(tremor) + " must be in [0, 5] N");
    }
    const double ramp = pulls.number("ramp_s");
    const double hold = pulls.number("hold_s");
    const double rest = pulls.number("rest_s");
    double start = pulls.number("first_pull_s");
    auto bound = [&](const char* key, double value, bool ok, const char* rule) {
      std::ostringstream text;
      text << "= " << value << " " << rule;
      if (!ok) pulls.fail(key, text.str());
    };
    bound("ramp_s", ramp, ramp >= 0.0, "must be >= 0");
    bound("hold_s", hold, hold > 0.0, "must be > 0");
    bound("rest_s", rest, rest >= 0.0, "must be >= 0");
    bound("first_pull_s", start, start >= 0.0, "must be >= 0");
    const std::size_t n = pulls.listSize("sequence");
    if (n == 0) pulls.fail("sequence", "missing or empty");
    for (std::size_t i = 0; i < n; ++i) {
      YamlReader pull = pulls.element("sequence", i);
      PullSpec p;
      if (pull.has("force_n")) {
        p.force_B_n = pull.vector3("force_n");
      } else if (pull.has("yaw_torque_nm")) {
        // The tip is at L z_t; only at phi_t = 90 deg is that L x_b, where a pull F y_b gives L F about z_b
        // and nothing else (elsewhere it would also roll: L F (cos phi, 0, sin phi)).
        if (std::abs(e.arm_pitch_deg - 90.0) > 0.5)
          pull.fail("yaw_torque_nm", "needs arm_pitch_deg = 90 (a tip pull along y_b is a pure yaw torque only there)");
        p.yaw_torque_nm = pull.number("yaw_torque_nm");
        p.force_B_n = Vector3(0.0, p.yaw_torque_nm / tool_length_m, 0.0);  // tip at L x_b: L x (F y) = L F z
      } else {
        pull.fail("force_n", "a pull needs force_n or yaw_torque_nm");
      }
      p.rope = rope;
      p.rope_length_m = rope_length;
      p.tremor_rms_n = tremor;
      if (rope && !(p.force_B_n.norm() > 0.0)) pull.fail("force_n", "a rope pull needs a non-zero force");
      p.start_s = start;
      p.ramp_s = ramp;
      p.hold_s = hold;
      e.pulls.push_back(p);
      start = p.end_s() + rest;
    }
  }
  if (y.has("mission")) {
    e.mission = missionFromYaml(root["mission"], source + ": mission");
    YAML::Emitter text;
    text << YAML::Flow << root["mission"];
    e.mission_yaml = text.c_str();
    if (y.has("mission_start_s")) e.mission_start_s = y.number("mission_start_s");
  }
  if (y.has("evaluation.surface_cylinder")) {  // ToF servoing on a curved surface: the slide step's line
    e.has_servoing_evaluation = true;
    e.surface_cylinder.axis_point_W = y.vector3("evaluation.surface_cylinder.axis_point_m");
    e.surface_cylinder.axis_W = y.vector3("evaluation.surface_cylinder.axis_direction");
    e.surface_cylinder.radius_m = y.number("evaluation.surface_cylinder.radius_m");
    if (!(std::abs(e.surface_cylinder.axis_W.norm() - 1.0) < 1e-6))
      y.fail("evaluation.surface_cylinder.axis_direction", "must be a unit vector");
    if (!(e.surface_cylinder.radius_m > 0.0)) y.fail("evaluation.surface_cylinder.radius_m", "must be > 0");
    bool slid = false;
    for (const MissionStep& step : e.mission) slid = slid || step.kind == MissionStep::Kind::kSlide;
    if (!slid) y.fail("evaluation", "needs a mission with a slide step (the line it evaluates)");
  } else if (y.has("evaluation.ndt")) {  // the NDT mission: its points on the face
    e.has_ndt_evaluation = true;
    e.surface_normal_W = y.vector3("evaluation.ndt.surface_normal");
    if (!(std::abs(e.surface_normal_W.norm() - 1.0) < 1e-6))
      y.fail("evaluation.ndt.surface_normal", "must be a unit vector");
    const std::size_t n = y.listSize("evaluation.ndt.points");
    for (std::size_t i = 0; i < n; ++i)
      e.ndt_points_W.push_back(y.element("evaluation.ndt.points", i).vector3("position_m"));
    int measures = 0;
    for (const MissionStep& step : e.mission) measures += step.kind == MissionStep::Kind::kMeasure;
    if (n == 0 || static_cast<int>(n) != measures)
      y.fail("evaluation.ndt.points", "needs one point per measure step of the mission (" + std::to_string(n) +
                                          " points, " + std::to_string(measures) + " measure steps)");
  } else if (y.has("evaluation")) {
    e.has_evaluation = true;
    e.surface_normal_W = y.vector3("evaluation.surface_normal");
    e.drawing_origin_W = y.vector3("evaluation.drawing_origin_m");
    if (!(std::abs(e.surface_normal_W.norm() - 1.0) < 1e-6))
      y.fail("evaluation.surface_normal", "must be a unit vector");
    bool drawn = false;
    for (const MissionStep& step : e.mission) drawn = drawn || step.kind == MissionStep::Kind::kPath;
    if (!drawn) y.fail("evaluation", "needs a mission with a path step (the drawing it evaluates)");
  }
  if (y.has("rotor_failure")) {
    ExperimentSpec::RotorFailure& f = e.rotor_failure;
    const double rotor = y.number("rotor_failure.rotor");
    f.at_s = y.number("rotor_failure.at_s");
    f.declared_at_s = y.number("rotor_failure.declared_at_s");
    if (y.has("rotor_failure.window_s")) f.window_s = y.number("rotor_failure.window_s");
    if (y.has("rotor_failure.large_force_n")) f.large_force_n = y.number("rotor_failure.large_force_n");
    if (!(rotor >= 0.0 && rotor < kNumRotors && rotor == std::floor(rotor)))
      y.fail("rotor_failure.rotor", "= " + std::to_string(rotor) + " must be a rotor index 0..11 (2 g + r)");
    else
      f.rotor = static_cast<int>(rotor);
    if (!(f.at_s >= 0.0)) y.fail("rotor_failure.at_s", "= " + std::to_string(f.at_s) + " must be >= 0 s");
    if (!(f.declared_at_s >= f.at_s))
      y.fail("rotor_failure.declared_at_s", "= " + std::to_string(f.declared_at_s) + " must be >= at_s");
    if (!(f.window_s > 0.0)) y.fail("rotor_failure.window_s", "= " + std::to_string(f.window_s) + " must be > 0 s");
    if (!(f.large_force_n > 0.0))
      y.fail("rotor_failure.large_force_n", "= " + std::to_string(f.large_force_n) + " must be > 0 N");
  }
  if (y.has("checks")) e.checks = checksFromYaml(y);
  y.throwIfProblems();
  if (!(e.duration_s > 0.0)) throw std::invalid_argument(y.context() + ": duration_s must be > 0");
  if (!e.mission.empty() && !(e.mission_start_s >= 0.0 && e.mission_start_s < e.duration_s))
    throw std::invalid_argument(y.context() + ": mission_start_s must be in [0, duration_s)");
  if (!(e.measure_from_s >= 0.0 && e.measure_from_s < e.duration_s))
    throw std::invalid_argument(y.context() + ": measure_from_s must be in [0, duration_s)");
  if (!e.pulls.empty() && e.pulls.front().start_s < e.measure_from_s)
    throw std::invalid_argument(y.context() + ": the first pull starts before measure_from_s");
  if (!e.pulls.empty() && e.pulls.back().end_s() > e.duration_s)
    throw std::invalid_argument(y.context() + ": the last pull ends after duration_s");
  if (e.rotor_failure.rotor >= 0 && e.rotor_failure.at_s + e.rotor_failure.window_s > e.duration_s)
    throw std::invalid_argument(y.context() + ": rotor_failure.at_s + window_s is after duration_s");
  return e;
}

ExperimentSpec loadExperiment(const std::string& name_or_path, const std::string& experiments_dir,
                              double tool_length_m) {
  const std::string path = resolveConfigPath(name_or_path, experiments_dir);
  return experimentFromYaml(loadYamlFile(path, "experiment"), path, tool_length_m);
}

Vector3 ropeAnchor_W(const ExperimentSpec& spec, const PullSpec& pull, const VehicleModel& vehicle) {
  const Matrix3 R_WB = Eigen::AngleAxisd(spec.reference_yaw_rad, Vector3::UnitZ()).toRotationMatrix();
  return spec.reference_position_W + R_WB * (vehicle.toolTip_B() + pull.rope_length_m * pull.force_B_n.normalized());
}

void checkArmPitch(const ExperimentSpec& spec, const VehicleModel& vehicle) {
  const double vehicle_deg = vehicle.tool_pitch_rad / kDeg;
  if (std::abs(spec.arm_pitch_deg - vehicle_deg) <= 0.5) return;
  std::ostringstream s;
  s << "experiment '" << spec.name << "' is for arm_pitch_deg = " << spec.arm_pitch_deg
    << " but the vehicle's arm is at " << vehicle_deg << " deg (tolerance 0.5 deg)";
  throw std::invalid_argument(s.str());
}

std::string experimentPlantOverrides(const std::string& name_or_path, const std::string& experiments_dir) {
  const YAML::Node root = loadYamlFile(resolveConfigPath(name_or_path, experiments_dir), "experiment");
  if (!root["plant"]) return "";
  YAML::Emitter out;
  out << root["plant"];
  return out.c_str();
}

}  // namespace omav_inspection
