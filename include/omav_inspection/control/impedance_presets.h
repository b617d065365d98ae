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

// [N/m] The impedance law's push against a surface per metre of set point behind it, along z_t (Eq. 4-6 at rest,
// the estimate converged): K~ x = M~^-1 tau_e with tau_e = -F z_t gives x . z_t = -F z_t^T K~^-1 M~^-1 z_t, so
// F / d = 1 / (z_t^T K~^-1 M~^-1 z_t), M~ the preset's multipliers in base_link (R_BT diag(m) R_BT^T for a
// tool-frame preset), K~ = diag(stiffness_B) [N/m]. The displacement across z_t this may ask is left to the
// surface's friction. For a tool-frame preset and an isotropic K~: m*_z K~ (contact_ndt: 0.25 x 72 = 18 N/m).
double lawPushPerMetreAlongZt(const ImpedancePreset& preset, const Vector3& stiffness_B_n_m, const Matrix3& R_BT);

}  // namespace omav_inspection
