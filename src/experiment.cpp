// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/experiment.h"
#include "omav_inspection/yaml_file.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <stdexcept>

namespace omav_inspection {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

template <typename T>
T required(const YAML::Node& node, const std::string& key, const std::string& where) {
  if (!node[key]) throw std::invalid_argument("experiment " + where + ": missing key '" + key + "'");
  try {
    return node[key].as<T>();
  } catch (const YAML::Exception&) {
    throw std::invalid_argument("experiment " + where + ": key '" + key + "' has the wrong type");
  }
}

Vector3 vector3(const YAML::Node& node, const std::string& key, const std::string& where) {
  const auto v = required<std::vector<double>>(node, key, where);
  if (v.size() != 3) throw std::invalid_argument("experiment " + where + ": '" + key + "' needs 3 numbers");
  return Vector3(v[0], v[1], v[2]);
}

}  // namespace

std::string resolveConfigPath(const std::string& name_or_path, const std::string& dir) {
  if (std::ifstream(name_or_path).good()) return name_or_path;
  return dir + "/" + name_or_path + ".yaml";
}

ExperimentSpec loadExperiment(const std::string& name_or_path, const std::string& experiments_dir,
                              double tool_length_m) {
  const std::string path = resolveConfigPath(name_or_path, experiments_dir);
  const YAML::Node root = loadYamlFile(path, "experiment");
  ExperimentSpec e;
  e.name = required<std::string>(root, "name", path);
  e.description = root["description"] ? root["description"].as<std::string>() : "";
  e.scene = required<std::string>(root, "scene", path);
  e.preset = required<std::string>(root, "preset", path);
  e.estimation = required<std::string>(root, "estimation", path);
  if (e.estimation != "external" && e.estimation != "onboard")
    throw std::invalid_argument("experiment " + path + ": estimation = '" + e.estimation + "' (external|onboard)");
  e.arm_pitch_deg = required<double>(root, "arm_pitch_deg", path);
  e.duration_s = required<double>(root, "duration_s", path);
  if (!(e.duration_s > 0.0)) throw std::invalid_argument("experiment " + path + ": duration_s must be > 0");
  const YAML::Node ref = root["reference"];
  if (!ref) throw std::invalid_argument("experiment " + path + ": missing key 'reference'");
  e.reference_position_W = vector3(ref, "position_m", path + " reference");
  e.reference_yaw_rad = required<double>(ref, "yaw_deg", path + " reference") * kDeg;

  if (const YAML::Node pulls = root["pulls"]) {
    const double ramp = required<double>(pulls, "ramp_s", path + " pulls");
    const double hold = required<double>(pulls, "hold_s", path + " pulls");
    const double rest = required<double>(pulls, "rest_s", path + " pulls");
    double start = required<double>(pulls, "first_pull_s", path + " pulls");
    if (ramp < 0.0 || hold <= 0.0 || rest < 0.0 || start < 0.0)
      throw std::invalid_argument("experiment " + path + ": pulls need ramp_s >= 0, hold_s > 0, rest_s >= 0");
    const YAML::Node seq = pulls["sequence"];
    if (!seq || !seq.IsSequence()) throw std::invalid_argument("experiment " + path + ": pulls.sequence missing");
    for (std::size_t i = 0; i < seq.size(); ++i) {
      PullSpec p;
      const std::string where = path + " pulls.sequence[" + std::to_string(i) + "]";
      if (seq[i]["force_n"]) {
        p.force_B_n = vector3(seq[i], "force_n", where);
      } else if (seq[i]["yaw_torque_nm"]) {
        p.yaw_torque_nm = required<double>(seq[i], "yaw_torque_nm", where);
        p.force_B_n = Vector3(0.0, p.yaw_torque_nm / tool_length_m, 0.0);  // tip at L z_t = L x_b: L x (F y) = L F z
      } else {
        throw std::invalid_argument("experiment " + where + ": needs force_n or yaw_torque_nm");
      }
      p.start_s = start;
      p.ramp_s = ramp;
      p.hold_s = hold;
      e.pulls.push_back(p);
      start = p.end_s() + rest;
    }
    if (!e.pulls.empty() && e.pulls.back().end_s() > e.duration_s)
      throw std::invalid_argument("experiment " + path + ": the last pull ends after duration_s");
  }
  return e;
}

void mergeYamlInto(YAML::Node base, const YAML::Node& overlay) {
  for (const auto& kv : overlay) {
    const std::string key = kv.first.as<std::string>();
    if (kv.second.IsMap() && base[key] && base[key].IsMap()) {
      mergeYamlInto(base[key], kv.second);
    } else {
      base[key] = YAML::Clone(kv.second);
    }
  }
}

std::string experimentPlantOverrides(const std::string& name_or_path, const std::string& experiments_dir) {
  const YAML::Node root = loadYamlFile(resolveConfigPath(name_or_path, experiments_dir), "experiment");
  if (!root["plant"]) return "";
  YAML::Emitter out;
  out << root["plant"];
  return out.c_str();
}

}  // namespace omav_inspection
