// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <string>

#include "omav_inspection/common/vehicle_model.h"
#include "omav_inspection/sim/mjcf_builder.h"
#include "omav_inspection/sim/plant_params.h"
#include "omav_inspection/sim/scene.h"
#include "test_helpers.h"

namespace omav_inspection {
namespace {

using test::near;
using test::sourcePath;

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;

VehicleModel vehicle() { return loadVehicleModel(sourcePath("config/vehicle.yaml")); }
PlantParams plant() { return loadPlantParams(sourcePath("config/plant.yaml")); }
Scene scene(const std::string& name) { return loadScene(sourcePath("config/scenes/" + name + ".yaml")); }

// Compiles `xml` from memory through a MuJoCo VFS; a refused model fails the test with MuJoCo's message.
ModelPtr compile(const std::string& xml) {
  const char* name = "test_mjcf_builder.xml";
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  EXPECT_EQ(mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())), 0);
  std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), name)], xml.data(), xml.size());
  char error[1000] = "";
  ModelPtr m(mj_loadXML(name, vfs.get(), error, sizeof(error)));
  mj_deleteVFS(vfs.get());
  EXPECT_TRUE(m != nullptr) << error << "\n" << xml;
  return m;
}

ModelPtr build(const VehicleModel& v, const PlantParams& p, const Scene& s) { return compile(buildMjcf(v, p, s)); }

Vector3 vec(const mjtNum* x) { return Vector3(x[0], x[1], x[2]); }

int geomId(const mjModel* m, const char* name) { return mj_name2id(m, mjOBJ_GEOM, name); }

// The rotation of geom `id` relative to its body, from MuJoCo's own quaternion.
Matrix3 geomRotation(const mjModel* m, int id) {
  mjtNum R[9];
  mju_quat2Mat(R, m->geom_quat + 4 * id);
  Matrix3 out;
  out << R[0], R[1], R[2], R[3], R[4], R[5], R[6], R[7], R[8];
  return out;
}

TEST(MjcfBuilder, VehicleBodyCarriesThePlantsMassAndInertia) {
  const ModelPtr m = build(vehicle(), plant(), scene("whiteboard"));
  ASSERT_TRUE(m);
  const int b = mj_name2id(m.get(), mjOBJ_BODY, kVehicleBodyName);
  ASSERT_GT(b, 0);
  EXPECT_EQ(m->body_parentid[b], 0);  // a child of the world
  EXPECT_EQ(m->nbody, 2);
  EXPECT_EQ(m->nv, 6);  // one free joint
  ASSERT_EQ(m->njnt, 1);
  EXPECT_EQ(m->jnt_type[0], mjJNT_FREE);
  // m (1 + mass_error) = 4.75 * 1.03 = 4.8925 kg; J (1 + inertia_error) = 1.1 * (0.10, 0.10, 0.18)
  EXPECT_NEAR(m->body_mass[b], 4.8925, 1e-12);
  EXPECT_TRUE(near(vec(m->body_inertia + 3 * b), Vector3(0.11, 0.11, 0.198), 1e-12));
  // the true COM: model_errors.com_offset_m, axes parallel to base_link
  EXPECT_TRUE(near(vec(m->body_ipos + 3 * b), Vector3(0.004, -0.003, -0.008), 1e-12));
  EXPECT_TRUE(near(Eigen::Vector4d(m->body_iquat[4 * b], m->body_iquat[4 * b + 1], m->body_iquat[4 * b + 2],
                                   m->body_iquat[4 * b + 3]),
                   Eigen::Vector4d(1, 0, 0, 0), 1e-12));
  EXPECT_TRUE(near(vec(m->body_pos + 3 * b), Vector3::Zero(), 0.0));  // body frame = base_link at O_b
  // physics options of plant.yaml and vehicle.yaml
  EXPECT_EQ(m->opt.timestep, 0.0005);
  EXPECT_TRUE(near(vec(m->opt.gravity), Vector3(0.0, 0.0, -9.81), 0.0));
}

TEST(MjcfBuilder, NumbersSurviveWithFullPrecision) {
  // an ideal plant but for a mass error and a COM offset that a short decimal would round: 4.75 * 4/3 = 6.333...
  PlantParams p;
  p.mass_error = 1.0 / 3.0;
  p.inertia_error = 0.0;
  p.com_offset_m = Vector3(1.0 / 7.0, 0.0, 0.0);
  const ModelPtr m = build(vehicle(), p, scene("free_flight"));
  ASSERT_TRUE(m);
  const int b = mj_name2id(m.get(), mjOBJ_BODY, kVehicleBodyName);
  EXPECT_EQ(m->body_mass[b], 4.75 * (1.0 + 1.0 / 3.0));
  EXPECT_EQ(m->body_ipos[3 * b], 1.0 / 7.0);
  EXPECT_TRUE(near(vec(m->body_inertia + 3 * b), Vector3(0.10, 0.10, 0.18), 0.0));
}

// Dropped from 2 cm above its standing height with no thrust, the vehicle comes to rest on its three legs with
// O_b kLandingGearHeight_m above the ground (minus the soft contact's few millimetres), level, and no rotor
// group or the arm touches the ground.
TEST(MjcfBuilder, TheVehicleStandsOnItsLandingGear) {
  ModelPtr m = build(vehicle(), plant(), scene("free_flight"));
  ASSERT_TRUE(m);
  std::unique_ptr<mjData, void (*)(mjData*)> d(mj_makeData(m.get()), mj_deleteData);
  const int b = mj_name2id(m.get(), mjOBJ_BODY, kVehicleBodyName);
  const int a = m->jnt_qposadr[m->body_jntadr[b]];
  d->qpos[a + 2] = kLandingGearHeight_m + 0.02;
  for (int i = 0; i < 4000; ++i) mj_step(m.get(), d.get());  // 2 s
  EXPECT_NEAR(d->qpos[a + 2], kLandingGearHeight_m, 0.005);
  EXPECT_LT(std::abs(d->qpos[a + 4]) + std::abs(d->qpos[a + 5]), 1e-3);  // level: tiny x, y of the quaternion
  EXPECT_LT(vec(d->qvel + m->jnt_dofadr[m->body_jntadr[b]]).norm(), 1e-3);
  int legs = 0;
  for (int i = 0; i < d->ncon; ++i) {
    const int g = m->geom_bodyid[d->contact[i].geom1] == b ? d->contact[i].geom1 : d->contact[i].geom2;
    const std::string name = mj_id2name(m.get(), mjOBJ_GEOM, g);
    EXPECT_EQ(name.rfind("leg_", 0), 0u) << name << " touches the ground";
    legs += name.rfind("leg_", 0) == 0;
  }
  EXPECT_GE(legs, 3);
}

TEST(MjcfBuilder, ToolTipSphereSitsAtTheToolTip) {
  VehicleModel v = vehicle();
  ModelPtr m = build(v, plant(), scene("free_flight"));
  ASSERT_TRUE(m);
  const int b = mj_name2id(m.get(), mjOBJ_BODY, kVehicleBodyName);
  int tip = geomId(m.get(), kToolTipGeomName);
  ASSERT_GE(tip, 0);
  EXPECT_EQ(m->geom_bodyid[tip], b);
  EXPECT_EQ(m->geom_type[tip], mjGEOM_SPHERE);
  EXPECT_NEAR(m->geom_size[3 * tip], 0.02, 1e-15);  // tool.tip_radius_m
  // phi_t = 90 deg: z_t = x_b, the tip 0.55 m along it
  EXPECT_TRUE(near(vec(m->geom_pos + 3 * tip), Vector3(0.55, 0.0, 0.0), 1e-12));
  // contact solref = physics.contact_time_constant_s, physics.contact_damping_ratio
  EXPECT_NEAR(m->geom_solref[mjNREF * tip], 0.005, 1e-15);
  EXPECT_NEAR(m->geom_solref[mjNREF * tip + 1], 4.0, 1e-15);

  // phi_t = 30 deg, a 0.6 m arm and a 3 cm tip: z_t = (sin 30, 0, -cos 30), tip = 0.6 * (0.5, 0, -0.8660254)
  v.tool_pitch_rad = 3.14159265358979323846 / 6.0;
  v.tool_length_m = 0.6;
  v.tool_tip_radius_m = 0.03;
  m = build(v, plant(), scene("free_flight"));
  ASSERT_TRUE(m);
  tip = geomId(m.get(), kToolTipGeomName);
  ASSERT_GE(tip, 0);
  EXPECT_TRUE(near(vec(m->geom_pos + 3 * tip), Vector3(0.3, 0.0, -0.5196152422706632), 1e-12));
  EXPECT_NEAR(m->geom_size[3 * tip], 0.03, 1e-15);
}

TEST(MjcfBuilder, WhiteboardIsAStaticBoxWithItsFriction) {
  const ModelPtr m = build(vehicle(), plant(), scene("whiteboard"));
  ASSERT_TRUE(m);
  const int board = geomId(m.get(), "whiteboard");
  ASSERT_GE(board, 0);
  EXPECT_EQ(m->geom_bodyid[board], 0);  // the world body: static
  EXPECT_EQ(m->geom_type[board], mjGEOM_BOX);
  EXPECT_TRUE(near(vec(m->geom_pos + 3 * board), Vector3(1.01, 0.0, 1.0), 1e-12));
  EXPECT_TRUE(near(vec(m->geom_size + 3 * board), Vector3(0.01, 1.0, 1.0), 1e-12));
  EXPECT_TRUE(near(geomRotation(m.get(), board), Matrix3::Identity(), 1e-12));
  EXPECT_NEAR(m->geom_friction[3 * board], 0.3, 1e-15);
  EXPECT_EQ(m->geom_priority[board], 1);  // the surface decides the contact
  EXPECT_EQ(m->geom_condim[board], 1);    // MuJoCo gives its normal force; the plant applies its friction
  EXPECT_EQ(m->geom_condim[geomId(m.get(), "ground")], 3);  // the ground keeps MuJoCo's friction
  const int tip = geomId(m.get(), kToolTipGeomName);
  EXPECT_LT(m->geom_priority[tip], m->geom_priority[board]);
  EXPECT_NE(m->geom_friction[3 * tip], 0.3);
  // 12 vehicle geoms (hull, six rotor groups, three legs, arm, tip) + ground + board
  EXPECT_EQ(m->ngeom, 14);
}

TEST(MjcfBuilder, ConcreteBlockAndVaultSurfaces) {
  ModelPtr m = build(vehicle(), plant(), scene("concrete_block"));
  ASSERT_TRUE(m);
  const int block = geomId(m.get(), "block"), pedestal = geomId(m.get(), "pedestal");
  ASSERT_GE(block, 0);
  ASSERT_GE(pedestal, 0);
  EXPECT_EQ(m->geom_bodyid[block], 0);
  EXPECT_EQ(m->geom_bodyid[pedestal], 0);
  EXPECT_TRUE(near(vec(m->geom_pos + 3 * block), Vector3(1.2, 0.0, 1.2), 1e-12));
  EXPECT_TRUE(near(vec(m->geom_size + 3 * block), Vector3(0.2, 0.3, 0.3), 1e-12));
  EXPECT_TRUE(near(vec(m->geom_pos + 3 * pedestal), Vector3(1.2, 0.0, 0.45), 1e-12));
  EXPECT_TRUE(near(vec(m->geom_size + 3 * pedestal), Vector3(0.15, 0.25, 0.45), 1e-12));
  EXPECT_NEAR(m->geom_friction[3 * block], 0.8, 1e-15);
  EXPECT_NEAR(m->geom_friction[3 * pedestal], 0.8, 1e-15);
  EXPECT_EQ(m->ngeom, 15);

  m = build(vehicle(), plant(), scene("ceiling_vault"));
  ASSERT_TRUE(m);
  const int vault = geomId(m.get(), "vault");
  ASSERT_GE(vault, 0);
  EXPECT_EQ(m->geom_bodyid[vault], 0);
  EXPECT_EQ(m->geom_type[vault], mjGEOM_CYLINDER);
  EXPECT_NEAR(m->geom_size[3 * vault], 3.0, 1e-12);      // radius
  EXPECT_NEAR(m->geom_size[3 * vault + 1], 6.0, 1e-12);  // half length
  EXPECT_TRUE(near(vec(m->geom_pos + 3 * vault), Vector3(0.0, 0.0, 7.0), 1e-12));
  Matrix3 roll90;  // rpy (90, 0, 0) deg: y -> z, z -> -y
  roll90 << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  EXPECT_TRUE(near(geomRotation(m.get(), vault), roll90, 1e-12));
  EXPECT_NEAR(m->geom_friction[3 * vault], 0.5, 1e-15);  // the scene file's
}

TEST(MjcfBuilder, GroundPlanePresentIffTheSceneHasGround) {
  Scene s = scene("whiteboard");
  s.ground_friction = 0.6;
  ModelPtr m = build(vehicle(), plant(), s);
  ASSERT_TRUE(m);
  const int ground = geomId(m.get(), "ground");
  ASSERT_GE(ground, 0);
  EXPECT_EQ(m->geom_type[ground], mjGEOM_PLANE);
  EXPECT_EQ(m->geom_bodyid[ground], 0);
  EXPECT_TRUE(near(vec(m->geom_pos + 3 * ground), Vector3::Zero(), 0.0));  // z = 0
  EXPECT_TRUE(near(geomRotation(m.get(), ground), Matrix3::Identity(), 0.0));
  EXPECT_NEAR(m->geom_friction[3 * ground], 0.6, 1e-15);
  const int with_ground = m->ngeom;

  s.ground = false;
  m = build(vehicle(), plant(), s);
  ASSERT_TRUE(m);
  EXPECT_EQ(geomId(m.get(), "ground"), -1);
  EXPECT_EQ(m->ngeom, with_ground - 1);
  EXPECT_GE(geomId(m.get(), "whiteboard"), 0);
  for (int g = 0; g < m->ngeom; ++g) EXPECT_NE(m->geom_type[g], mjGEOM_PLANE) << "geom " << g;
}

// A surface may not take a vehicle geom's name: MuJoCo would refuse the model with a message that names no
// scene field, so the builder refuses it first, naming the surface.
TEST(MjcfBuilder, SurfaceNamedLikeAVehicleGeomIsRefused) {
  for (const char* clash : {"hull", "tool_arm", "tool_tip", "rotor_group_3"}) {
    Scene s = scene("whiteboard");
    s.surfaces[0].name = clash;
    EXPECT_NE(test::refusal([&] { buildMjcf(vehicle(), plant(), s); }).find(std::string("'") + clash + "'"),
              std::string::npos)
        << clash;
  }
}

}  // namespace
}  // namespace omav_inspection
