// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/control/impedance_presets.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "omav_inspection/common/refusals.h"
#include "omav_inspection/common/yaml_reader.h"

namespace omav_inspection {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kArmPitchToleranceRad = 0.5 * kDeg;
const char* const kMultiplierKeys[6] = {"m_x", "m_y", "m_z", "I_xx", "I_yy", "I_zz"};

// One preset, read from the reader of its map (problems are recorded with the full path).
ImpedancePreset presetFromYaml(const std::string& name, YamlReader y) {
  ImpedancePreset p;
  p.name = name;
  p.arm_pitch_rad = y.number("arm_pitch_deg") * kDeg;
  const std::string frame = y.text("frame");
  if (frame == "body")
    p.frame = ImpedancePreset::Frame::kBody;
  else if (frame == "tool")
    p.frame = ImpedancePreset::Frame::kTool;
  else
    y.fail("frame", "not 'body' | 'tool': '" + frame + "'");
  for (int i = 0; i < 6; ++i) p.multipliers[i] = y.number(std::string("multipliers.") + kMultiplierKeys[i]);
  return p;
}

}  // namespace

void ImpedancePreset::validate() const {
  Refusals r("impedance preset '" + name + "'");
  if (!std::isfinite(arm_pitch_rad) || arm_pitch_rad < 0.0 || arm_pitch_rad > kPi)
    r.refuse("arm_pitch_deg", arm_pitch_rad / kDeg, "must be in [0, 180]");
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(multipliers[i]) || multipliers[i] <= 0.0)
      r.refuse(std::string("multipliers.") + kMultiplierKeys[i], multipliers[i], "must be finite and > 0");
  }
  r.throwIfAny();
}

const char* frameName(ImpedancePreset::Frame frame) { return frame == ImpedancePreset::Frame::kTool ? "tool" : "body"; }

void checkPresetArmPitch(const ImpedancePreset& preset, double vehicle_tool_pitch_rad) {
  if (std::abs(preset.arm_pitch_rad - vehicle_tool_pitch_rad) <= kArmPitchToleranceRad) return;
  std::ostringstream s;
  s << "impedance preset '" << preset.name << "' is for arm_pitch_deg = " << preset.arm_pitch_rad / kDeg
    << " but the vehicle's arm is at " << vehicle_tool_pitch_rad / kDeg << " deg (tolerance 0.5 deg)";
  throw std::invalid_argument(s.str());
}

ImpedancePresetMap impedancePresetsFromYaml(const YAML::Node& root, const std::string& source) {
  YamlReader y(root, "impedance presets", source);
  const YAML::Node presets = y.node("presets");
  if (!presets.IsMap() || presets.size() == 0) throw std::invalid_argument(y.context() + ": no 'presets' map");
  ImpedancePresetMap out;
  for (const auto& kv : presets) {
    if (!kv.first.IsScalar())  // YAML's "? [a, b]": as<std::string>() would throw YAML::TypedBadConversion
      throw std::invalid_argument(y.context() + ": presets has a key that is not a name");
    const std::string name = kv.first.Scalar();
    out[name] = presetFromYaml(name, y.at("presets." + name));
  }
  y.throwIfProblems();
  for (const auto& kv : out) y.validated([&] { kv.second.validate(); });
  return out;
}

ImpedancePresetMap loadImpedancePresets(const std::string& path) {
  return impedancePresetsFromYaml(loadYamlFile(path, "impedance presets"), path);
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

double lawPushPerMetreAlongZt(const ImpedancePreset& preset, const Vector3& stiffness_B_n_m, const Matrix3& R_BT) {
  const Vector3 m = preset.multipliers.head<3>();
  const Matrix3 M_inv_B = preset.frame == ImpedancePreset::Frame::kTool
                              ? Matrix3(R_BT * m.cwiseInverse().asDiagonal() * R_BT.transpose())
                              : Matrix3(m.cwiseInverse().asDiagonal());
  const Vector3 z_B = R_BT.col(2);
  return 1.0 / z_B.dot(stiffness_B_n_m.cwiseInverse().asDiagonal() * (M_inv_B * z_B));
}

}  // namespace omav_inspection
