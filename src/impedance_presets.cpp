// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/impedance_presets.h"
#include "omav_inspection/yaml_file.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace omav_inspection {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kArmPitchToleranceRad = 0.5 * kDeg;
const char* const kMultiplierKeys[6] = {"m_x", "m_y", "m_z", "I_xx", "I_yy", "I_zz"};

[[noreturn]] void refuse(const std::string& preset, const std::string& field, double value, const std::string& why) {
  std::ostringstream s;
  s << "impedance preset '" << preset << "': " << field << " = " << value << " is invalid: " << why;
  throw std::invalid_argument(s.str());
}

bool readDouble(const YAML::Node& n, double* out) {
  return n && n.IsScalar() && YAML::convert<double>::decode(n, *out);
}

// One preset; appends every problem to `problems` (prefixed with the preset name).
ImpedancePreset presetFromYaml(const std::string& name, const YAML::Node& node, std::vector<std::string>* problems) {
  ImpedancePreset p;
  p.name = name;
  if (!node.IsMap()) {
    problems->push_back(name + " (not a map)");
    return p;
  }
  double pitch_deg = 0.0;
  if (readDouble(node["arm_pitch_deg"], &pitch_deg))
    p.arm_pitch_rad = pitch_deg * kDeg;
  else
    problems->push_back(name + ".arm_pitch_deg (missing or not a number)");
  const YAML::Node frame = node["frame"];
  const std::string frame_str = (frame && frame.IsScalar()) ? frame.Scalar() : std::string();
  if (frame_str == "body")
    p.frame = ImpedancePreset::Frame::kBody;
  else if (frame_str == "tool")
    p.frame = ImpedancePreset::Frame::kTool;
  else
    problems->push_back(name + ".frame (missing or not 'body' | 'tool': '" + frame_str + "')");
  const YAML::Node m = node["multipliers"];
  for (int i = 0; i < 6; ++i) {
    if (!m || !m.IsMap() || !readDouble(m[kMultiplierKeys[i]], &p.multipliers[i]))
      problems->push_back(name + ".multipliers." + kMultiplierKeys[i] + " (missing or not a number)");
  }
  return p;
}

}  // namespace

void ImpedancePreset::validate() const {
  if (!std::isfinite(arm_pitch_rad) || arm_pitch_rad < 0.0 || arm_pitch_rad > kPi)
    refuse(name, "arm_pitch_deg", arm_pitch_rad / kDeg, "must be in [0, 180]");
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(multipliers[i]) || multipliers[i] <= 0.0)
      refuse(name, std::string("multipliers.") + kMultiplierKeys[i], multipliers[i], "must be finite and > 0");
  }
}

const char* frameName(ImpedancePreset::Frame frame) { return frame == ImpedancePreset::Frame::kTool ? "tool" : "body"; }

void checkPresetArmPitch(const ImpedancePreset& preset, double vehicle_tool_pitch_rad) {
  if (std::abs(preset.arm_pitch_rad - vehicle_tool_pitch_rad) <= kArmPitchToleranceRad) return;
  std::ostringstream s;
  s << "impedance preset '" << preset.name << "' is for arm_pitch_deg = " << preset.arm_pitch_rad / kDeg
    << " but the vehicle's arm is at " << vehicle_tool_pitch_rad / kDeg << " deg (tolerance 0.5 deg)";
  throw std::invalid_argument(s.str());
}

ImpedancePresetMap impedancePresetsFromYaml(const YAML::Node& root) {
  const YAML::Node presets = root["presets"];
  if (!presets || !presets.IsMap() || presets.size() == 0)
    throw std::invalid_argument("impedance presets: no 'presets' map");
  ImpedancePresetMap out;
  std::vector<std::string> problems;
  for (const auto& kv : presets) {
    const std::string name = kv.first.as<std::string>();
    out[name] = presetFromYaml(name, kv.second, &problems);
  }
  if (!problems.empty()) {
    std::string msg = "impedance presets: missing or malformed keys:";
    for (const auto& p : problems) msg += " " + p + ";";
    throw std::invalid_argument(msg);
  }
  for (const auto& kv : out) kv.second.validate();
  return out;
}

ImpedancePresetMap loadImpedancePresets(const std::string& path) {
  return impedancePresetsFromYaml(loadYamlFile(path, "impedance presets"));
}

ImpedancePreset selectPreset(const ImpedancePresetMap& presets, const std::string& name,
                             double vehicle_tool_pitch_rad) {
  const auto it = presets.find(name);
  if (it == presets.end()) {
    std::string msg = "impedance presets: unknown preset '" + name + "'; known:";
    for (const auto& kv : presets) msg += " " + kv.first;
    throw std::invalid_argument(msg);
  }
  checkPresetArmPitch(it->second, vehicle_tool_pitch_rad);
  return it->second;
}

}  // namespace omav_inspection
