// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>

#include "omav_inspection/common/vehicle_model.h"

namespace omav_inspection {

// The vehicle as a URDF (the robot_description that robot_state_publisher and rviz read), generated from the
// same VehicleModel the stack flies with, so the arm declination phi_t and every distance come from one place
// (config/vehicle.yaml plus ~arm_pitch_deg). Links and joints:
//   base_link                    hull, the six arms (visuals), the body's mass and inertia
//   group_<g>  (group_<g>_tilt)  revolute about -e_r,g at p_g (vehicle_model.h): the joint frame has x = e_r,g,
//                                y = e_t,g, z = z_b, so the group's z axis is its thrust axis d_g(alpha); both
//                                rotor discs at +/- rotor_axial_offset along it; limits = the servo's travel and
//                                rate
//   tool       (tool_mount)      fixed: the tool frame (origin at the tip, axes R_BT), the arm and the tip sphere
//   tof        (tof_mount)       fixed: the ToF camera at tofPosition_B, oriented like the tool
// Throws std::invalid_argument if the model does not validate.
std::string robotDescriptionUrdf(const VehicleModel& vehicle);

// "group_<g>_tilt": the joint of group g, the name sensor_msgs/JointState carries for its tilt.
std::string tiltJointName(int group);

}  // namespace omav_inspection
