// SPDX-License-Identifier: BSD-3-Clause
// The generated URDF (common/robot_description.h), parsed with urdfdom as robot_state_publisher and rviz parse it,
// against the geometry of vehicle.yaml computed by hand: six revolute tilt joints at the arms' ends turning about
// -e_r with the servo's travel and rate, the tool frame at the tip, the ToF camera oriented like the tool.
#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "omav_inspection/common/robot_description.h"
#include "omav_inspection/common/vehicle_model.h"

namespace omav_inspection {
namespace {

const std::string kVehicleFile = std::string(OMAV_SOURCE_DIR) + "/config/vehicle.yaml";

Vector3 position(const urdf::Pose& p) { return Vector3(p.position.x, p.position.y, p.position.z); }
Matrix3 rotation(const urdf::Pose& p) {
  double x, y, z, w;
  p.rotation.getQuaternion(x, y, z, w);
  return Quaternion(w, x, y, z).toRotationMatrix();
}

void expectNear(const Vector3& actual, const Vector3& expected, double tol, const std::string& what) {
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(actual[i], expected[i], tol) << what << " [" << i << "]";
}

urdf::ModelInterfaceSharedPtr parse(const VehicleModel& v) {
  const std::string xml = robotDescriptionUrdf(v);
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(xml);
  if (!model) ADD_FAILURE() << "urdfdom refused the URDF:\n" << xml;
  return model;
}

TEST(RobotDescription, TiltJointsSitAtTheArmsAndTurnAboutMinusERadial) {
  const VehicleModel v = loadVehicleModel(kVehicleFile);
  const auto model = parse(v);
  ASSERT_TRUE(model);
  EXPECT_EQ(model->getRoot()->name, "base_link");
  for (int g = 0; g < 6; ++g) {
    const auto joint = model->getJoint("group_" + std::to_string(g) + "_tilt");
    ASSERT_TRUE(joint) << "group " << g;
    EXPECT_EQ(tiltJointName(g), joint->name);
    EXPECT_EQ(joint->type, urdf::Joint::REVOLUTE);
    EXPECT_EQ(joint->parent_link_name, "base_link");
    EXPECT_EQ(joint->child_link_name, "group_" + std::to_string(g));
    // vehicle.yaml: arm 0.3 m, first group at 30 deg, 60 deg apart; travel +/- 360 deg; 3 rad/s.
    const double gamma = (30.0 + 60.0 * g) * M_PI / 180.0;
    const Vector3 e_r(std::cos(gamma), std::sin(gamma), 0.0), e_t(-std::sin(gamma), std::cos(gamma), 0.0);
    const urdf::Pose& o = joint->parent_to_joint_origin_transform;
    expectNear(position(o), 0.3 * e_r, 1e-12, "group origin");
    const Matrix3 R0 = rotation(o);
    const Vector3 axis_B = R0 * Vector3(joint->axis.x, joint->axis.y, joint->axis.z);
    expectNear(axis_B, -e_r, 1e-12, "tilt axis");
    // Turning by alpha about -e_r takes the group's z (z_b at 0) to cos(alpha) z_b + sin(alpha) e_t.
    const double alpha = 0.8;
    const Matrix3 R = R0 * Eigen::AngleAxisd(alpha, Vector3(joint->axis.x, joint->axis.y, joint->axis.z));
    expectNear(R.col(2), std::cos(alpha) * Vector3::UnitZ() + std::sin(alpha) * e_t, 1e-12, "thrust axis");
    ASSERT_TRUE(joint->limits);
    EXPECT_NEAR(joint->limits->lower, -2.0 * M_PI, 1e-12);
    EXPECT_NEAR(joint->limits->upper, 2.0 * M_PI, 1e-12);
    EXPECT_NEAR(joint->limits->velocity, 3.0, 1e-12);
    // Both rotor discs (9 in: radius 0.115 m) 4 cm either side of the tilt axis along the thrust axis.
    const auto link = model->getLink("group_" + std::to_string(g));
    ASSERT_TRUE(link);
    int discs = 0;
    for (const auto& visual : link->visual_array) {
      if (visual->geometry->type != urdf::Geometry::CYLINDER) continue;
      const auto* c = static_cast<const urdf::Cylinder*>(visual->geometry.get());
      EXPECT_NEAR(c->radius, 0.115, 1e-12);
      EXPECT_NEAR(std::abs(visual->origin.position.z), 0.04, 1e-12);
      ++discs;
    }
    EXPECT_EQ(discs, 2) << "group " << g;
  }
}

TEST(RobotDescription, ToolAndTofFollowTheArmAt90And30Deg) {
  VehicleModel v = loadVehicleModel(kVehicleFile);
  for (const double phi_deg : {90.0, 30.0}) {
    v.tool_pitch_rad = phi_deg * M_PI / 180.0;
    const auto model = parse(v);
    ASSERT_TRUE(model);
    // z_t declined by phi_t from -z_b toward +x_b, y_t = y_b, x_t = y_t x z_t; tip 0.55 m along z_t; ToF at
    // -0.06 x_t + 0.12 z_t, oriented like the tool.
    const double s = std::sin(v.tool_pitch_rad), c = std::cos(v.tool_pitch_rad);
    const Vector3 z_t(s, 0.0, -c), y_t(0.0, 1.0, 0.0), x_t(-c, 0.0, -s);
    const auto tool = model->getJoint("tool_mount");
    const auto tof = model->getJoint("tof_mount");
    ASSERT_TRUE(tool && tof);
    EXPECT_EQ(tool->type, urdf::Joint::FIXED);
    EXPECT_EQ(tof->type, urdf::Joint::FIXED);
    EXPECT_EQ(tool->child_link_name, "tool");
    EXPECT_EQ(tof->child_link_name, "tof");
    expectNear(position(tool->parent_to_joint_origin_transform), 0.55 * z_t, 1e-12, "tip");
    expectNear(position(tof->parent_to_joint_origin_transform), -0.06 * x_t + 0.12 * z_t, 1e-12, "tof");
    for (const auto& j : {tool, tof}) {
      const Matrix3 R = rotation(j->parent_to_joint_origin_transform);
      expectNear(R.col(0), x_t, 1e-12, j->name + " x");
      expectNear(R.col(1), y_t, 1e-12, j->name + " y");
      expectNear(R.col(2), z_t, 1e-12, j->name + " z");
    }
  }
}

TEST(RobotDescription, CarriesTheBodysMassAndEveryLinkIsVisible) {
  const VehicleModel v = loadVehicleModel(kVehicleFile);
  const auto model = parse(v);
  ASSERT_TRUE(model);
  const auto base = model->getLink("base_link");
  ASSERT_TRUE(base && base->inertial);
  EXPECT_NEAR(base->inertial->mass, 4.75, 1e-12);
  EXPECT_NEAR(base->inertial->ixx, 0.10, 1e-12);
  EXPECT_NEAR(base->inertial->izz, 0.18, 1e-12);
  std::vector<urdf::LinkSharedPtr> links;
  model->getLinks(links);
  EXPECT_EQ(links.size(), 9u);  // base_link, six groups, tool, tof
  for (const auto& l : links) EXPECT_FALSE(l->visual_array.empty()) << l->name;
  EXPECT_EQ(base->visual_array.size(), 7u);  // the hull and six arms
}

TEST(RobotDescription, RefusesAnArmThatHitsARotor) {
  VehicleModel v = loadVehicleModel(kVehicleFile);
  v.tool_pitch_rad = 0.0;  // straight down, below every disc: valid
  EXPECT_NO_THROW(robotDescriptionUrdf(v));
  // Along x_b with a group there (azimuth 0) and a 0.3 m arm: the tip sits on that group's tilt axis.
  v.tool_pitch_rad = M_PI / 2.0;
  v.first_group_azimuth_rad = 0.0;
  v.tool_length_m = 0.3;
  EXPECT_THROW(robotDescriptionUrdf(v), std::invalid_argument);
}

}  // namespace
}  // namespace omav_inspection
