// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <set>
#include <stdexcept>
#include <string>

#include "omav_inspection/sim/scene.h"
#include "test_helpers.h"

namespace omav_inspection {
namespace {

using test::near;
using test::refusal;
using test::sourcePath;

constexpr double kPi = 3.14159265358979323846;

Scene scene(const std::string& name) { return loadScene(sourcePath("config/scenes/" + name + ".yaml")); }
YAML::Node sceneYaml(const std::string& name) { return YAML::LoadFile(sourcePath("config/scenes/" + name + ".yaml")); }

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// The refusal of validate() for the whiteboard scene spoiled by `spoil`.
std::string refusalOf(const std::function<void(Scene&)>& spoil) {
  Scene s = scene("whiteboard");
  spoil(s);
  return refusal([&] { s.validate(); });
}

SceneSurface surfaceWithRpy(double roll, double pitch, double yaw) {
  SceneSurface s;
  s.rpy_rad = Vector3(roll, pitch, yaw);
  return s;
}

TEST(Scene, FreeFlightIsGroundOnly) {
  const Scene s = scene("free_flight");
  EXPECT_EQ(s.name, "free_flight");
  EXPECT_TRUE(s.ground);
  EXPECT_EQ(s.ground_friction, 1.0);
  EXPECT_TRUE(near(s.start_position_W_m, Vector3(0.0, 0.0, 1.0), 0.0));
  EXPECT_EQ(s.start_yaw_rad, 0.0);
  EXPECT_TRUE(s.surfaces.empty());
}

TEST(Scene, WhiteboardReadsBack) {
  const Scene s = scene("whiteboard");
  EXPECT_EQ(s.name, "whiteboard");
  EXPECT_TRUE(s.ground);
  EXPECT_EQ(s.ground_friction, 1.0);
  EXPECT_TRUE(near(s.start_position_W_m, Vector3(0.0, 0.0, 1.2), 0.0));
  EXPECT_EQ(s.start_yaw_rad, 0.0);
  ASSERT_EQ(s.surfaces.size(), 1u);
  const SceneSurface& b = s.surfaces[0];
  EXPECT_EQ(b.name, "whiteboard");
  EXPECT_EQ(b.type, SceneSurface::Type::kBox);
  EXPECT_TRUE(near(b.position_W_m, Vector3(1.01, 0.0, 1.0), 0.0));
  EXPECT_TRUE(near(b.rpy_rad, Vector3::Zero(), 0.0));
  EXPECT_TRUE(near(b.size_m, Vector3(0.01, 1.0, 1.0), 0.0));
  EXPECT_EQ(b.friction, 0.3);
  EXPECT_NEAR(b.position_W_m.x() - b.size_m.x(), 1.0, 1e-12);  // the face plane x = 1.0 of the file's comment
}

TEST(Scene, ConcreteBlockReadsBack) {
  const Scene s = scene("concrete_block");
  EXPECT_EQ(s.name, "concrete_block");
  EXPECT_TRUE(near(s.start_position_W_m, Vector3(0.0, 0.0, 1.2), 0.0));
  ASSERT_EQ(s.surfaces.size(), 2u);
  const SceneSurface& block = s.surfaces[0];
  const SceneSurface& pedestal = s.surfaces[1];
  EXPECT_EQ(block.name, "block");
  EXPECT_EQ(block.type, SceneSurface::Type::kBox);
  EXPECT_TRUE(near(block.position_W_m, Vector3(1.2, 0.0, 1.2), 0.0));
  EXPECT_TRUE(near(block.size_m, Vector3(0.2, 0.3, 0.3), 0.0));
  EXPECT_EQ(block.friction, 0.8);
  EXPECT_NEAR(block.position_W_m.x() - block.size_m.x(), 1.0, 1e-12);  // face at 1.2 - 0.2
  EXPECT_NEAR(block.position_W_m.z() + block.size_m.z(), 1.5, 1e-12);  // top at 1.2 + 0.3
  EXPECT_EQ(pedestal.name, "pedestal");
  EXPECT_TRUE(near(pedestal.position_W_m, Vector3(1.2, 0.0, 0.45), 0.0));
  EXPECT_TRUE(near(pedestal.size_m, Vector3(0.15, 0.25, 0.45), 0.0));
  EXPECT_EQ(pedestal.friction, 0.8);
}

TEST(Scene, CeilingVaultIsACylinderWithTwoSizes) {
  const Scene s = scene("ceiling_vault");
  EXPECT_EQ(s.name, "ceiling_vault");
  EXPECT_TRUE(near(s.start_position_W_m, Vector3(0.0, 0.0, 2.5), 0.0));
  ASSERT_EQ(s.surfaces.size(), 1u);
  const SceneSurface& v = s.surfaces[0];
  EXPECT_EQ(v.name, "vault");
  EXPECT_EQ(v.type, SceneSurface::Type::kCylinder);
  EXPECT_TRUE(near(v.position_W_m, Vector3(0.0, 0.0, 7.0), 0.0));
  EXPECT_TRUE(near(v.rpy_rad, Vector3(kPi / 2.0, 0.0, 0.0), 1e-15));   // 90 deg
  EXPECT_TRUE(near(v.size_m, Vector3(3.0, 6.0, 0.0), 0.0));            // [radius, half length], padded
  EXPECT_EQ(v.friction, 0.5);                                          // the file's value (why 0.5: its comment)
  EXPECT_TRUE(near(v.R_WS().col(2), Vector3(0.0, -1.0, 0.0), 1e-15));  // the axis along world -y (file comment)
}

TEST(Scene, EveryFileOfTheScenesDirectoryLoads) {
  std::set<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(sourcePath("config/scenes"))) {
    if (entry.path().extension() != ".yaml") continue;
    const Scene s = loadScene(entry.path().string());
    EXPECT_EQ(s.name, entry.path().stem().string());  // a scene is named after its file
    EXPECT_NO_THROW(s.validate()) << s.name;
    names.insert(s.name);
  }
  EXPECT_EQ(names.count("free_flight") + names.count("whiteboard") + names.count("concrete_block") +
                names.count("ceiling_vault"),
            4u);
}

TEST(Scene, SurfaceRotationByHand) {
  // Roll 90: y -> z, z -> -y.
  Matrix3 roll;
  roll << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  EXPECT_TRUE(near(surfaceWithRpy(kPi / 2, 0, 0).R_WS(), roll, 1e-15));
  // Pitch 90: x -> -z, z -> x.
  Matrix3 pitch;
  pitch << 0, 0, 1, 0, 1, 0, -1, 0, 0;
  EXPECT_TRUE(near(surfaceWithRpy(0, kPi / 2, 0).R_WS(), pitch, 1e-15));
  // Yaw 90: x -> y, y -> -x.
  Matrix3 yaw;
  yaw << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  EXPECT_TRUE(near(surfaceWithRpy(0, 0, kPi / 2).R_WS(), yaw, 1e-15));
  // Roll 90 then yaw 90 (R = Rz Rx): x -> y, y -> z, z -> x.
  Matrix3 both;
  both << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  EXPECT_TRUE(near(surfaceWithRpy(kPi / 2, 0, kPi / 2).R_WS(), both, 1e-15));
  // roll 30, pitch 45, yaw 60 against the closed form of Rz(y) Ry(p) Rx(r)
  const double r = kPi / 6, p = kPi / 4, y = kPi / 3;
  const double cr = std::cos(r), sr = std::sin(r), cp = std::cos(p), sp = std::sin(p), cy = std::cos(y),
               sy = std::sin(y);
  Matrix3 zyx;
  zyx << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
      sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,     //
      -sp, cp * sr, cp * cr;
  EXPECT_TRUE(near(surfaceWithRpy(r, p, y).R_WS(), zyx, 1e-15));
  // with the numbers: first column (0.3535534, 0.6123724, -0.7071068)
  EXPECT_TRUE(near(surfaceWithRpy(r, p, y).R_WS().col(0), Vector3(0.3535534, 0.6123724, -0.7071068), 1e-7));
}

TEST(Scene, ValidateRefusesNamingTheField) {
  EXPECT_EQ(refusalOf([](Scene&) {}), "");
  EXPECT_EQ(refusalOf([](Scene& s) { s.ground_friction = -1.0; }),
            "scene: ground.friction = -1 is invalid: must be finite and >= 0");
  std::string msg = refusalOf([](Scene& s) { s.start_position_W_m.z() = 0.2; });
  EXPECT_TRUE(contains(msg, "vehicle_start.position_m[2] = 0.2")) << msg;
  EXPECT_EQ(refusalOf([](Scene& s) {  // without ground the start may be low
              s.ground = false;
              s.start_position_W_m.z() = 0.2;
            }),
            "");
  msg = refusalOf([](Scene& s) { s.start_position_W_m.x() = NAN; });
  EXPECT_TRUE(contains(msg, "vehicle_start.position_m")) << msg;
  msg = refusalOf([](Scene& s) { s.start_yaw_rad = INFINITY; });
  EXPECT_TRUE(contains(msg, "vehicle_start.yaw_deg = inf")) << msg;
  msg = refusalOf([](Scene& s) { s.surfaces[0].name = ""; });
  EXPECT_TRUE(contains(msg, "surfaces[0] ().name must be non-empty and unique")) << msg;
  msg = refusalOf([](Scene& s) { s.surfaces.push_back(s.surfaces[0]); });
  EXPECT_TRUE(contains(msg, "surfaces[1] (whiteboard).name must be non-empty and unique")) << msg;
  msg = refusalOf([](Scene& s) { s.surfaces[0].position_W_m.y() = NAN; });
  EXPECT_TRUE(contains(msg, "surfaces[0] (whiteboard).position_m/rpy_deg")) << msg;
  msg = refusalOf([](Scene& s) { s.surfaces[0].rpy_rad.z() = INFINITY; });
  EXPECT_TRUE(contains(msg, "surfaces[0] (whiteboard).position_m/rpy_deg")) << msg;
  msg = refusalOf([](Scene& s) { s.surfaces[0].size_m.y() = 0.0; });
  EXPECT_TRUE(contains(msg, "surfaces[0] (whiteboard).size_m[1] = 0 ")) << msg;
  msg = refusalOf([](Scene& s) { s.surfaces[0].size_m.z() = -1.0; });
  EXPECT_TRUE(contains(msg, "surfaces[0] (whiteboard).size_m[2] = -1 ")) << msg;
  msg = refusalOf([](Scene& s) { s.surfaces[0].friction = -0.1; });
  EXPECT_TRUE(contains(msg, "surfaces[0] (whiteboard).friction = -0.1")) << msg;
  // a cylinder has two sizes: the padded third is not checked
  EXPECT_EQ(refusal([] { scene("ceiling_vault").validate(); }), "");
  Scene vault = scene("ceiling_vault");
  vault.surfaces[0].size_m.y() = 0.0;
  msg = refusal([&] { vault.validate(); });
  EXPECT_TRUE(contains(msg, "surfaces[0] (vault).size_m[1] = 0 ")) << msg;
}

TEST(Scene, ValidateReportsEveryRefusalAtOnce) {
  EXPECT_EQ(refusalOf([](Scene& s) {
              s.ground_friction = -1.0;
              s.surfaces[0].size_m.x() = 0.0;
              s.surfaces[0].friction = -0.1;
            }),
            "scene: ground.friction = -1 is invalid: must be finite and >= 0; surfaces[0] (whiteboard).size_m[0] = 0 "
            "is invalid: must be finite and > 0; surfaces[0] (whiteboard).friction = -0.1 is invalid: must be >= 0");
}

TEST(Scene, LoaderReportsEveryProblemAtOnceWithTheSource) {
  YAML::Node root = sceneYaml("whiteboard");
  root["surfaces"][0].remove("friction");
  root["surfaces"][0]["position_m"] = YAML::Load("[1.0, 0.0]");
  root["vehicle_start"].remove("yaw_deg");
  root["ground"]["enabled"] = "maybe";
  root["surfaces"].push_back(
      YAML::Load("{name: disc, type: sphere, position_m: [0, 0, 0], rpy_deg: [0, 0, 0], "
                 "size_m: [1, 1, 1], friction: 0.5}"));
  root["surfaces"].push_back(
      YAML::Load("{name: pipe, type: cylinder, position_m: [0, 0, 0], rpy_deg: [0, 0, 0], "
                 "size_m: [1, 1, 1], friction: 0.5}"));
  EXPECT_EQ(refusal([&] { sceneFromYaml(root, "config/scenes/whiteboard.yaml"); }),
            "scene (config/scenes/whiteboard.yaml): missing or malformed keys: ground.enabled (missing or not "
            "true/false); vehicle_start.yaw_deg (missing or not a number); surfaces[0].position_m (needs a list of "
            "3 numbers); surfaces[0].friction (missing or not a number); surfaces[1].type (must be box or "
            "cylinder, got 'sphere'); surfaces[2].size_m (needs a list of 2 numbers);");
  YAML::Node not_a_list = sceneYaml("free_flight");
  not_a_list["surfaces"] = "none";
  EXPECT_TRUE(contains(refusal([&] { sceneFromYaml(not_a_list); }), "surfaces (must be a list)"));
}

TEST(Scene, LoaderReadsDegreesAndValidatesNamingTheSource) {
  YAML::Node root = sceneYaml("whiteboard");
  root["vehicle_start"]["yaw_deg"] = 90.0;
  root.remove("surfaces");
  Scene s = sceneFromYaml(root);
  EXPECT_NEAR(s.start_yaw_rad, kPi / 2, 1e-15);
  EXPECT_TRUE(s.surfaces.empty());  // `surfaces` may be absent
  root = sceneYaml("concrete_block");
  root["surfaces"][1]["rpy_deg"] = YAML::Load("[0, 0, 45]");
  s = sceneFromYaml(root);
  EXPECT_NEAR(s.surfaces[1].rpy_rad.z(), kPi / 4, 1e-15);
  root["ground"]["friction"] = -2.0;
  EXPECT_EQ(refusal([&] { sceneFromYaml(root, "cb.yaml"); }),
            "scene (cb.yaml): ground.friction = -2 is invalid: must be finite and >= 0");
  const std::string missing = sourcePath("config/scenes/no_such_scene.yaml");
  EXPECT_EQ(refusal([&] { loadScene(missing); }).rfind("scene: cannot read '" + missing + "'", 0), 0u);
}

// Surface names become MuJoCo geom names: they must be plain identifiers and not clash with the model's own.
TEST(Scene, SurfaceNamesThatCannotBeGeomNamesAreRefused) {
  YAML::Node root = YAML::LoadFile(sourcePath("config/scenes/whiteboard.yaml"));
  for (const char* bad : {"ground", "my \"board\"", "a<b"}) {
    root["surfaces"][0]["name"] = bad;
    EXPECT_NE(refusal([&] { sceneFromYaml(root, "s.yaml"); }).find("surfaces[0]"), std::string::npos) << bad;
  }
  root["surfaces"][0]["name"] = "board_2";
  EXPECT_EQ(refusal([&] { sceneFromYaml(root, "s.yaml"); }), "");
}

}  // namespace
}  // namespace omav_inspection
