// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <functional>
#include <stdexcept>

#include "omav_inspection/common/vehicle_model.h"
#include "test_helpers.h"

using omav_inspection::loadVehicleModel;
using omav_inspection::Vector3;
using omav_inspection::VehicleModel;
using omav_inspection::vehicleModelFromYaml;
using omav_inspection::test::near;
using omav_inspection::test::sourcePath;

namespace {

// Expects validate() to throw and the message to name `field`.
void expectRefused(const std::function<void(VehicleModel&)>& spoil, const std::string& field) {
  VehicleModel v = loadVehicleModel(sourcePath("config/vehicle.yaml"));
  spoil(v);
  try {
    v.validate();
    ADD_FAILURE() << "expected " << field << " to be refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(VehicleModel, LoadsTableOne) {
  const VehicleModel v = loadVehicleModel(sourcePath("config/vehicle.yaml"));
  EXPECT_DOUBLE_EQ(v.mass_kg, 4.75);
  EXPECT_DOUBLE_EQ(v.diameter_m, 0.83);
  EXPECT_DOUBLE_EQ(v.arm_length_m, 0.3);
  EXPECT_DOUBLE_EQ(v.max_group_thrust_n, 20.0);
  EXPECT_NEAR(v.tool_pitch_rad, M_PI / 2.0, 1e-12);
  EXPECT_DOUBLE_EQ(v.groupThrustMax_n(), 20.0);  // 2 * 1e-5 * 1000^2 = 20 N
}

TEST(VehicleModel, GeometryByHand) {
  const VehicleModel v;  // defaults equal the file
  // Group 0 at 30 deg: p = 0.3 (cos 30, sin 30, 0) = (0.259808, 0.15, 0); e_t = z x e_r = (-0.5, 0.866025, 0).
  EXPECT_TRUE(near(v.groupPosition_B(0), Vector3(0.2598076, 0.15, 0.0), 1e-6));
  EXPECT_TRUE(near(v.groupTangential_B(0), Vector3(-0.5, 0.8660254, 0.0), 1e-6));
  // Tilt 90 deg turns the thrust onto e_t.
  EXPECT_TRUE(near(v.thrustAxis_B(0, M_PI / 2.0), Vector3(-0.5, 0.8660254, 0.0), 1e-6));
  // phi_t = 90: z_t = x_b, x_t = -z_b, tip at 0.55 x_b.
  EXPECT_TRUE(near(v.R_BT().col(2), Vector3(1, 0, 0), 1e-12));
  EXPECT_TRUE(near(v.R_BT().col(0), Vector3(0, 0, -1), 1e-12));
  EXPECT_TRUE(near(v.toolTip_B(), Vector3(0.55, 0, 0), 1e-12));
  // phi_t = 30: z_t = (sin 30, 0, -cos 30) = (0.5, 0, -0.866025).
  VehicleModel v30 = v;
  v30.tool_pitch_rad = M_PI / 6.0;
  EXPECT_TRUE(near(v30.R_BT().col(2), Vector3(0.5, 0, -0.8660254), 1e-6));
  EXPECT_NO_THROW(v30.validate());
  EXPECT_NEAR(v30.R_BT().determinant(), 1.0, 1e-12);
}

TEST(VehicleModel, RefusesImpossibleValuesNamingTheField) {
  expectRefused([](VehicleModel& v) { v.mass_kg = -1.0; }, "body.mass_kg");
  expectRefused([](VehicleModel& v) { v.mass_kg = NAN; }, "body.mass_kg");
  expectRefused([](VehicleModel& v) { v.inertia_kg_m2 = Vector3(0.1, 0.1, 0.5); }, "body.inertia_kg_m2[2]");
  expectRefused([](VehicleModel& v) { v.rotor_radius_m = 0.2; }, "rotor_groups.rotor_radius_m");
  expectRefused([](VehicleModel& v) { v.rotor_speed_min_rad_s = 2000.0; }, "rotor_groups.rotor_speed_min_rad_s");
  expectRefused([](VehicleModel& v) { v.rotor_spin_direction = {{1, 1}}; }, "rotor_groups.rotor_spin_direction");
  expectRefused(
      [](VehicleModel& v) {
        v.tilt_min_rad = -1.0;
        v.tilt_max_rad = 1.0;
      },
      "tilt.max_deg");
  expectRefused([](VehicleModel& v) { v.tilt_rate_max_rad_s = 0.0; }, "tilt.rate_max_rad_s");
  expectRefused([](VehicleModel& v) { v.tool_length_m = 0.25; }, "tool.length_m");  // tip within 2 cm of a rotor sphere
  expectRefused([](VehicleModel& v) { v.tool_pitch_rad = 4.0; }, "tool.pitch_deg");
  expectRefused([](VehicleModel& v) { v.max_group_thrust_n = 5.0; }, "body.mass_kg");  // 30 N < 46.6 N
}

TEST(VehicleModel, YamlReportsEveryMissingKey) {
  YAML::Node root = YAML::LoadFile(sourcePath("config/vehicle.yaml"));
  root["body"].remove("mass_kg");
  root["tilt"].remove("rate_max_rad_s");
  try {
    vehicleModelFromYaml(root);
    FAIL() << "expected refusal";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("body.mass_kg"), std::string::npos) << msg;
    EXPECT_NE(msg.find("tilt.rate_max_rad_s"), std::string::npos) << msg;
  }
  EXPECT_THROW(loadVehicleModel("/nonexistent/vehicle.yaml"), std::invalid_argument);
}

// A spin direction is +1 or -1; 1e30 was cast to an int (undefined behaviour) and the refusal blamed the
// other element.
TEST(VehicleModel, SpinDirectionMustBeUnitAndNamesTheElement) {
  YAML::Node root = YAML::LoadFile(sourcePath("config/vehicle.yaml"));
  root["rotor_groups"]["rotor_spin_direction"] = YAML::Load("[1e30, -1]");
  const std::string what = omav_inspection::test::refusal([&] { vehicleModelFromYaml(root, "v.yaml"); });
  EXPECT_NE(what.find("rotor_groups.rotor_spin_direction[0] (must be +1 or -1)"), std::string::npos) << what;
  EXPECT_EQ(what.find("rotor_spin_direction[1]"), std::string::npos) << what;
}
