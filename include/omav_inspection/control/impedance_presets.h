// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <map>
#include <string>

#include "omav_inspection/common/types.h"

namespace YAML {
class Node;
}

namespace omav_inspection {

// One row of Table III: the arm it was flown with and the selective apparent inertia, as multipliers of the
// system inertia, M~_v = M^-1 M_v = diag(m*_x, m*_y, m*_z, I*_xx, I*_yy, I*_zz), diagonal in `frame`.
struct ImpedancePreset {
  enum class Frame {
    kBody,  // axes x_b, y_b, z_b (the rope pulls: the text speaks of x_b, y_b and a torque about z_b)
    kTool,  // axes x_t, y_t, z_t (the contact experiments: compliant along z_t, the contact normal)
  };

  std::string name = "neutral";
  double arm_pitch_rad = 1.5707963267948966;  // [rad] phi_t the preset was made for
  Vector6 multipliers = Vector6::Ones();      // [-] m*_x m*_y m*_z I*_xx I*_yy I*_zz, each finite > 0
  Frame frame = Frame::kBody;

  // Throws std::invalid_argument naming the preset, the field (e.g. "multipliers.m_z") and its value.
  void validate() const;
};

const char* frameName(ImpedancePreset::Frame frame);  // "body" | "tool"

// Throws std::invalid_argument (naming both values in degrees) if the preset's phi_t differs from the
// vehicle's arm by more than 0.5 deg: the arm is hardware, a preset for another arm is refused.
void checkPresetArmPitch(const ImpedancePreset& preset, double vehicle_tool_pitch_rad);

using ImpedancePresetMap = std::map<std::string, ImpedancePreset>;

// Reads the presets of config/impedance_presets.yaml. Schema (angles in degrees in the file):
//   presets:
//     rope_pull_1:
//       arm_pitch_deg: 90.0                 # [deg] phi_t
//       frame: body                         # body | tool
//       multipliers: {m_x: 0.25, m_y: 0.25, m_z: 1.0, I_xx: 1.0, I_yy: 1.0, I_zz: 1.0}  # [-]
// Every missing or malformed key of every preset is reported in one std::invalid_argument; each preset is
// validated.
ImpedancePresetMap impedancePresetsFromYaml(const YAML::Node& root, const std::string& source = "");
ImpedancePresetMap loadImpedancePresets(const std::string& path);

// The preset `name`, checked against the vehicle's arm (checkPresetArmPitch). Throws std::invalid_argument
// listing the known names if `name` is unknown.
ImpedancePreset selectPreset(const ImpedancePresetMap& presets, const std::string& name, double vehicle_tool_pitch_rad);

}  // namespace omav_inspection
