// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <array>
#include <string>

#include "omav_inspection/common/types.h"

namespace YAML {
class Node;
}

namespace omav_inspection {

// The vehicle of Table I plus every value the paper leaves out (config/vehicle.yaml documents where each
// number comes from). Pure data with derived geometry; validate() refuses impossible values.
//
// Geometry conventions (base_link = body frame b, origin O_b at the centre of mass, z_b up in hover):
//  - group g sits at azimuth gamma_g = first_group_azimuth + g * 60 deg (counter-clockwise about z_b),
//    at p_g = arm_length * e_r,g with e_r,g = [cos gamma_g, sin gamma_g, 0];
//  - e_t,g = z_b x e_r,g is the tangential direction; the group tilts about -e_r,g by tilt alpha_g, so its
//    thrust axis is d_g(alpha) = cos(alpha) z_b + sin(alpha) e_t,g (alpha = 0: thrust along +z_b);
//  - the two rotors of a group are coaxial on d_g, at +/- rotor_axial_offset along it, spinning in opposite
//    directions (rotor_spin_direction, +1 = counter-clockwise seen from the thrust side), so equal speeds
//    cancel their drag torques;
//  - the tool frame t: z_t is declined by phi_t (tool_pitch) from -z_b toward +x_b, y_t = y_b,
//    x_t = y_t x z_t; the tip is at tool_length along z_t from O_b.
struct VehicleModel {
  // body
  double mass_kg = 4.75;                              // [kg] Table I
  Vector3 inertia_kg_m2 = Vector3(0.10, 0.10, 0.18);  // [kg m^2] principal, about O_b (assumption)
  double diameter_m = 0.83;                           // [m] Table I, tip to tip over the rotor discs
  // rotor groups
  double arm_length_m = 0.3;  // [m] Table I, O_b to the tilt axis of a group
  double first_group_azimuth_rad =
      0.5235987755982988;                   // [rad] azimuth of group 0 from x_b (30 deg: x_b between groups)
  double rotor_radius_m = 0.115;            // [m] propeller radius
  double rotor_axial_offset_m = 0.04;       // [m] each rotor's distance from the tilt axis along d_g
  double thrust_coefficient_n_s2 = 1.0e-5;  // [N/(rad/s)^2] per rotor, f = k_f w^2
  double drag_coefficient_nm_s2 = 1.6e-7;   // [N m/(rad/s)^2] per rotor, q = k_d w^2
  double rotor_speed_min_rad_s = 150.0;     // [rad/s] ESC idle
  double rotor_speed_max_rad_s = 1000.0;    // [rad/s]
  double max_group_thrust_n = 20.0;         // [N] Table I, per group (two rotors)
  std::array<int, kRotorsPerGroup> rotor_spin_direction{{1, -1}};
  double rotor_time_constant_s = 0.03;  // [s] first-order rotor speed response
  double command_delay_s = 0.004;       // [s] flight controller link, one control sample
  // tilt servos
  double tilt_min_rad = -6.283185307179586;  // [rad] travel limits; width >= 2 pi (full circle)
  double tilt_max_rad = 6.283185307179586;   // [rad]
  double tilt_rate_max_rad_s = 3.0;          // [rad/s]
  // tool arm
  double tool_pitch_rad = 1.5707963267948966;  // [rad] phi_t, Table I: 90 or 30 deg
  double tool_length_m = 0.55;                 // [m] O_b to the tool tip along z_t
  double tool_tip_radius_m = 0.02;             // [m] contact sphere at the tip
  // ToF camera near the arm base, oriented like the tool (optical axis = z_t); its position is given in the
  // tool axes from O_b, so it follows the arm when phi_t changes.
  Vector3 tof_offset_T_m = Vector3(-0.06, 0.0, 0.12);  // [m]
  // gravity
  double gravity_m_s2 = 9.81;  // [m/s^2]

  // Throws std::invalid_argument naming the first offending field and its value.
  void validate() const;

  // Derived geometry, all in base_link.
  double groupAzimuth(int g) const;
  Vector3 groupRadial_B(int g) const;                  // e_r,g
  Vector3 groupTangential_B(int g) const;              // e_t,g = z_b x e_r,g
  Vector3 groupPosition_B(int g) const;                // p_g
  Vector3 thrustAxis_B(int g, double tilt_rad) const;  // d_g(alpha)
  Vector3 rotorPosition_B(int g, int r, double tilt_rad) const;
  Matrix3 R_BT() const;  // tool orientation in base_link (columns x_t, y_t, z_t)
  Vector3 toolTip_B() const;
  Vector3 tofPosition_B() const;    // R_BT * tof_offset_T; orientation R_BT
  Matrix6 massMatrix() const;       // M = blockdiag(m I3, J)
  double rotorThrustMax_n() const;  // k_f w_max^2
  double groupThrustMax_n() const;  // min(max_group_thrust, 2 k_f w_max^2)
  double groupThrustMin_n() const;  // 2 k_f w_min^2
};

// Reads a VehicleModel from YAML (schema: config/vehicle.yaml). Every missing key is reported in one
// std::invalid_argument; the result is validated. Angles are given in degrees in the file.
VehicleModel vehicleModelFromYaml(const YAML::Node& root, const std::string& source = "");
VehicleModel loadVehicleModel(const std::string& path);

}  // namespace omav_inspection
