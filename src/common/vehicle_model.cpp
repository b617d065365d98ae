// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/common/vehicle_model.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "omav_inspection/common/refusals.h"
#include "omav_inspection/common/yaml_reader.h"

namespace omav_inspection {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

}  // namespace

void VehicleModel::validate() const {
  Refusals r("vehicle model");
  r.positive("body.mass_kg", mass_kg);
  r.positive("body.inertia_kg_m2[0]", inertia_kg_m2.x());
  r.positive("body.inertia_kg_m2[1]", inertia_kg_m2.y());
  r.positive("body.inertia_kg_m2[2]", inertia_kg_m2.z());
  for (int i = 0; i < 3; ++i) {  // a rigid body's principal moments obey the triangle inequality
    const double others = inertia_kg_m2.sum() - inertia_kg_m2[i];
    if (inertia_kg_m2[i] > others)
      r.refuse("body.inertia_kg_m2[" + std::to_string(i) + "]", inertia_kg_m2[i],
               "exceeds the sum of the other two principal moments (not a rigid body)");
  }
  r.positive("body.gravity_m_s2", gravity_m_s2);
  r.positive("rotor_groups.arm_length_m", arm_length_m);
  r.positive("rotor_groups.rotor_radius_m", rotor_radius_m);
  if (!std::isfinite(first_group_azimuth_rad))
    r.refuse("rotor_groups.first_group_azimuth_deg", first_group_azimuth_rad / kDeg, "must be finite");
  // Neighbouring groups are 60 deg apart: their chord is arm_length; the discs must not overlap.
  if (2.0 * rotor_radius_m >= arm_length_m)
    r.refuse("rotor_groups.rotor_radius_m", rotor_radius_m, "neighbouring rotor discs overlap (2 r >= arm length)");
  r.positive("body.diameter_m", diameter_m);
  if (std::abs(diameter_m - 2.0 * (arm_length_m + rotor_radius_m)) > 0.05)
    r.refuse("body.diameter_m", diameter_m, "differs from 2 (arm_length + rotor_radius) by more than 5 cm");
  r.nonNegative("rotor_groups.rotor_axial_offset_m", rotor_axial_offset_m);
  r.positive("rotor_groups.thrust_coefficient_n_s2", thrust_coefficient_n_s2);
  r.nonNegative("rotor_groups.drag_coefficient_nm_s2", drag_coefficient_nm_s2);
  r.nonNegative("rotor_groups.rotor_speed_min_rad_s", rotor_speed_min_rad_s);
  r.positive("rotor_groups.rotor_speed_max_rad_s", rotor_speed_max_rad_s);
  if (rotor_speed_min_rad_s >= rotor_speed_max_rad_s)
    r.refuse("rotor_groups.rotor_speed_min_rad_s", rotor_speed_min_rad_s, "must be below rotor_speed_max_rad_s");
  r.positive("rotor_groups.max_group_thrust_n", max_group_thrust_n);
  if (groupThrustMin_n() >= groupThrustMax_n())
    r.refuse("rotor_groups.max_group_thrust_n", max_group_thrust_n, "is not above the idle thrust of the group");
  if (rotor_spin_direction[0] * rotor_spin_direction[1] != -1)
    r.refuse("rotor_groups.rotor_spin_direction[1]", rotor_spin_direction[1],
             "the two rotors of a group must be +1 and -1 (counter-rotating)");
  r.positive("rotor_groups.rotor_time_constant_s", rotor_time_constant_s);
  r.nonNegative("rotor_groups.command_delay_s", command_delay_s);
  if (!std::isfinite(tilt_min_rad)) r.refuse("tilt.min_deg", tilt_min_rad / kDeg, "must be finite");
  if (!std::isfinite(tilt_max_rad) || tilt_max_rad - tilt_min_rad < 2.0 * kPi - 1e-9)
    r.refuse("tilt.max_deg", tilt_max_rad / kDeg, "tilt travel must span at least 360 deg (full circle)");
  r.positive("tilt.rate_max_rad_s", tilt_rate_max_rad_s);
  if (!std::isfinite(tool_pitch_rad) || tool_pitch_rad < 0.0 || tool_pitch_rad > kPi)
    r.refuse("tool.pitch_deg", tool_pitch_rad / kDeg, "must be in [0, 180]");
  r.positive("tool.length_m", tool_length_m);
  r.positive("tool.tip_radius_m", tool_tip_radius_m);
  if (!tof_offset_T_m.allFinite() || tof_offset_T_m.z() <= 0.0 || tof_offset_T_m.z() >= tool_length_m)
    r.refuse("tof.offset_in_tool_axes_m[2]", tof_offset_T_m.z(),
             "the camera must sit on the arm, between O_b and the tip");
  // The tip must clear every rotor disc at any tilt: a disc tilting about its arm stays inside the
  // sphere of radius rotor_radius around the group centre.
  const Vector3 tip = toolTip_B();
  double gap = 1e300;
  for (int g = 0; g < kNumGroups; ++g)
    gap = std::min(gap, (tip - groupPosition_B(g)).norm() - rotor_radius_m - tool_tip_radius_m);
  if (!(gap >= 0.02)) r.refuse("tool.length_m", tool_length_m, "the tool tip comes within 2 cm of a rotor disc");
  if (mass_kg * gravity_m_s2 > kNumGroups * groupThrustMax_n())
    r.refuse("body.mass_kg", mass_kg, "the rotors cannot lift the vehicle");
  r.throwIfAny();
}

double VehicleModel::groupAzimuth(int g) const { return first_group_azimuth_rad + g * (2.0 * kPi / kNumGroups); }

Vector3 VehicleModel::groupRadial_B(int g) const {
  const double a = groupAzimuth(g);
  return Vector3(std::cos(a), std::sin(a), 0.0);
}

Vector3 VehicleModel::groupTangential_B(int g) const { return Vector3::UnitZ().cross(groupRadial_B(g)); }

Vector3 VehicleModel::groupPosition_B(int g) const { return arm_length_m * groupRadial_B(g); }

Vector3 VehicleModel::thrustAxis_B(int g, double tilt_rad) const {
  return std::cos(tilt_rad) * Vector3::UnitZ() + std::sin(tilt_rad) * groupTangential_B(g);
}

Vector3 VehicleModel::rotorPosition_B(int g, int r, double tilt_rad) const {
  const double side = (r == 0) ? 1.0 : -1.0;  // rotor 0 on the thrust side of the tilt axis
  return groupPosition_B(g) + side * rotor_axial_offset_m * thrustAxis_B(g, tilt_rad);
}

Matrix3 VehicleModel::R_BT() const {
  const Vector3 z_t(std::sin(tool_pitch_rad), 0.0, -std::cos(tool_pitch_rad));
  const Vector3 y_t = Vector3::UnitY();
  Matrix3 R;
  R.col(0) = y_t.cross(z_t);
  R.col(1) = y_t;
  R.col(2) = z_t;
  return R;
}

Vector3 VehicleModel::toolTip_B() const { return tool_length_m * R_BT().col(2); }

Vector3 VehicleModel::tofPosition_B() const { return R_BT() * tof_offset_T_m; }

Matrix6 VehicleModel::massMatrix() const {
  Matrix6 M = Matrix6::Zero();
  M.topLeftCorner<3, 3>() = mass_kg * Matrix3::Identity();
  M.bottomRightCorner<3, 3>() = inertia_kg_m2.asDiagonal();
  return M;
}

double VehicleModel::rotorThrustMax_n() const {
  return thrust_coefficient_n_s2 * rotor_speed_max_rad_s * rotor_speed_max_rad_s;
}

double VehicleModel::groupThrustMax_n() const { return std::min(max_group_thrust_n, 2.0 * rotorThrustMax_n()); }

double VehicleModel::groupThrustMin_n() const {
  return 2.0 * thrust_coefficient_n_s2 * rotor_speed_min_rad_s * rotor_speed_min_rad_s;
}

VehicleModel vehicleModelFromYaml(const YAML::Node& root, const std::string& source) {
  YamlReader y(root, "vehicle model", source);
  VehicleModel v;
  v.mass_kg = y.number("body.mass_kg");
  v.inertia_kg_m2 = y.vector3("body.inertia_kg_m2");
  v.diameter_m = y.number("body.diameter_m");
  v.gravity_m_s2 = y.number("body.gravity_m_s2");
  v.arm_length_m = y.number("rotor_groups.arm_length_m");
  v.first_group_azimuth_rad = y.number("rotor_groups.first_group_azimuth_deg") * kDeg;
  v.rotor_radius_m = y.number("rotor_groups.rotor_radius_m");
  v.rotor_axial_offset_m = y.number("rotor_groups.rotor_axial_offset_m");
  v.thrust_coefficient_n_s2 = y.number("rotor_groups.thrust_coefficient_n_s2");
  v.drag_coefficient_nm_s2 = y.number("rotor_groups.drag_coefficient_nm_s2");
  v.rotor_speed_min_rad_s = y.number("rotor_groups.rotor_speed_min_rad_s");
  v.rotor_speed_max_rad_s = y.number("rotor_groups.rotor_speed_max_rad_s");
  v.max_group_thrust_n = y.number("rotor_groups.max_group_thrust_n");
  const auto spin = y.numbers("rotor_groups.rotor_spin_direction", 2);
  for (std::size_t i = 0; i < 2; ++i)  // +/-1 only, checked before the cast (1e30 would overflow an int)
    if (spin[i] != 1.0 && spin[i] != -1.0)
      y.fail("rotor_groups.rotor_spin_direction[" + std::to_string(i) + "]", "must be +1 or -1");
  v.rotor_spin_direction = {{spin[0] > 0.0 ? 1 : -1, spin[1] > 0.0 ? 1 : -1}};
  v.rotor_time_constant_s = y.number("rotor_groups.rotor_time_constant_s");
  v.command_delay_s = y.number("rotor_groups.command_delay_s");
  v.tilt_min_rad = y.number("tilt.min_deg") * kDeg;
  v.tilt_max_rad = y.number("tilt.max_deg") * kDeg;
  v.tilt_rate_max_rad_s = y.number("tilt.rate_max_rad_s");
  v.tool_pitch_rad = y.number("tool.pitch_deg") * kDeg;
  v.tool_length_m = y.number("tool.length_m");
  v.tool_tip_radius_m = y.number("tool.tip_radius_m");
  v.tof_offset_T_m = y.vector3("tof.offset_in_tool_axes_m");
  return y.checked(v);
}

VehicleModel loadVehicleModel(const std::string& path) {
  return vehicleModelFromYaml(loadYamlFile(path, "vehicle model"), path);
}

}  // namespace omav_inspection
