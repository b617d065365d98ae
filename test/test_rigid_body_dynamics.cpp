// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <stdexcept>
#include <string>

#include "omav_inspection/common/rigid_body_dynamics.h"
#include "omav_inspection/common/vehicle_model.h"
#include "test_helpers.h"

namespace omav_inspection {
namespace {

using test::near;
using test::refusal;
using test::sourcePath;
using test::wrench;

constexpr double kPi = 3.14159265358979323846;

// Round numbers so every product below is done by hand: m = 2 kg, J = (0.1, 0.2, 0.3) kg m^2, g = 10 m/s^2.
VehicleModel roundVehicle() {
  VehicleModel v;
  v.mass_kg = 2.0;
  v.inertia_kg_m2 = Vector3(0.1, 0.2, 0.3);
  v.gravity_m_s2 = 10.0;
  return v;
}

Matrix3 Rx(double a) {
  Matrix3 R;
  R << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return R;
}
Matrix3 Ry(double a) {
  Matrix3 R;
  R << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return R;
}
Matrix3 Rz(double a) {
  Matrix3 R;
  R << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return R;
}

TEST(RigidBodyDynamics, MassMatrixIsBlockDiagonal) {
  const RigidBodyDynamics d(roundVehicle());
  Matrix6 expected;
  expected << 2, 0, 0, 0, 0, 0,  //
      0, 2, 0, 0, 0, 0,          //
      0, 0, 2, 0, 0, 0,          //
      0, 0, 0, 0.1, 0, 0,        //
      0, 0, 0, 0, 0.2, 0,        //
      0, 0, 0, 0, 0, 0.3;
  EXPECT_TRUE(near(d.massMatrix(), expected, 0.0));
  EXPECT_EQ(d.mass_kg(), 2.0);
  EXPECT_TRUE(near(d.inertia_kg_m2(), Vector3(0.1, 0.2, 0.3), 0.0));
  EXPECT_EQ(d.gravity_m_s2(), 10.0);
}

TEST(RigidBodyDynamics, TakesTheVehicleFromTheConfigFile) {
  const RigidBodyDynamics d(loadVehicleModel(sourcePath("config/vehicle.yaml")));
  EXPECT_EQ(d.mass_kg(), 4.75);  // body.mass_kg
  EXPECT_TRUE(near(d.inertia_kg_m2(), Vector3(0.10, 0.10, 0.18), 0.0));
  EXPECT_EQ(d.gravity_m_s2(), 9.81);
  EXPECT_EQ(d.massMatrix()(2, 2), 4.75);
  EXPECT_EQ(d.massMatrix()(5, 5), 0.18);
}

TEST(RigidBodyDynamics, MomentumIsMassMatrixTimesTwist) {
  const RigidBodyDynamics d(roundVehicle());
  // [2 * (1, 2, 3); (0.1 * 4, 0.2 * 5, 0.3 * 6)]
  EXPECT_TRUE(near(d.momentum_B(wrench(1, 2, 3, 4, 5, 6)), wrench(2, 4, 6, 0.4, 1.0, 1.8), 1e-15));
  EXPECT_TRUE(near(d.momentum_B(wrench(-1, 0, 0.5, 0, -10, 0)), wrench(-2, 0, 1, 0, -2, 0), 1e-15));
}

TEST(RigidBodyDynamics, CoriolisByHand) {
  const RigidBodyDynamics d(roundVehicle());
  // v = (1, 2, 3), w = (4, 5, 6):
  //   w x v = (5*3 - 6*2, 6*1 - 4*3, 4*2 - 5*1) = (3, -6, 3); m w x v = (6, -12, 6)
  //   J w = (0.4, 1.0, 1.8); w x J w = (5*1.8 - 6*1.0, 6*0.4 - 4*1.8, 4*1.0 - 5*0.4) = (3, -4.8, 2)
  EXPECT_TRUE(near(d.coriolis_B(wrench(1, 2, 3, 4, 5, 6)), wrench(6, -12, 6, 3, -4.8, 2), 1e-12));
  // w = (0, 0, 2) about a principal axis, v = (1, 0, 0): w x v = (0, 2, 0), m w x v = (0, 4, 0); no gyroscopic torque
  EXPECT_TRUE(near(d.coriolis_B(wrench(1, 0, 0, 0, 0, 2)), wrench(0, 4, 0, 0, 0, 0), 1e-12));
  // w = (1, 1, 0), v = 0: J w = (0.1, 0.2, 0); w x J w = (1*0 - 0*0.2, 0*0.1 - 1*0, 1*0.2 - 1*0.1) = (0, 0, 0.1)
  EXPECT_TRUE(near(d.coriolis_B(wrench(0, 0, 0, 1, 1, 0)), wrench(0, 0, 0, 0, 0, 0.1), 1e-12));
  // pure translation: nothing
  EXPECT_TRUE(near(d.coriolis_B(wrench(3, -2, 1, 0, 0, 0)), Wrench::Zero(), 0.0));
}

TEST(RigidBodyDynamics, CoriolisDoesNoWork) {
  // v^T C(v) v = m v.(w x v) + w.(w x J w) = 0 for any twist: the term only turns the momentum.
  const RigidBodyDynamics d(roundVehicle());
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  for (int trial = 0; trial < 50; ++trial) {
    Twist v;
    for (int i = 0; i < 6; ++i) v[i] = u(rng);
    const Wrench c = d.coriolis_B(v);
    EXPECT_NEAR(c.head<3>().dot(v.head<3>()), 0.0, 1e-10) << "trial " << trial;
    EXPECT_NEAR(c.tail<3>().dot(v.tail<3>()), 0.0, 1e-10) << "trial " << trial;
    EXPECT_GT(c.norm(), 0.0) << "trial " << trial;
  }
}

TEST(RigidBodyDynamics, GravityLevelIsTheWeightAlongBodyZ) {
  const RigidBodyDynamics d(roundVehicle());
  EXPECT_TRUE(near(d.gravity_B(Matrix3::Identity()), wrench(0, 0, 20, 0, 0, 0), 0.0));  // m g = 2 * 10
  // yaw does not tilt the body z axis
  EXPECT_TRUE(near(d.gravity_B(Rz(1.2)), wrench(0, 0, 20, 0, 0, 0), 1e-12));
}

TEST(RigidBodyDynamics, GravityOfARotatedBody) {
  const RigidBodyDynamics d(roundVehicle());
  // R_WB^T e_z is the third row of R_WB.
  // Roll 90 deg: R = [1 0 0; 0 0 -1; 0 1 0], third row (0, 1, 0): the weight term lies along +y_B.
  EXPECT_TRUE(near(d.gravity_B(Rx(kPi / 2)), wrench(0, 20, 0, 0, 0, 0), 1e-12));
  // Pitch 30 deg: third row (-sin 30, 0, cos 30) = (-0.5, 0, 0.8660254) -> 20 * that
  EXPECT_TRUE(near(d.gravity_B(Ry(kPi / 6)), wrench(-10, 0, 17.320508075688775, 0, 0, 0), 1e-12));
  // R = Rz(45) Ry(30) Rx(60): third row (-sin 30, cos 30 sin 60, cos 30 cos 60) = (-0.5, 0.75, 0.4330127)
  const Matrix3 R = Rz(kPi / 4) * Ry(kPi / 6) * Rx(kPi / 3);
  EXPECT_TRUE(near(d.gravity_B(R), wrench(-10, 15, 8.660254037844386, 0, 0, 0), 1e-12));
  // upside down (roll 180 deg): the weight term points along -z_B
  EXPECT_TRUE(near(d.gravity_B(Rx(kPi)), wrench(0, 0, -20, 0, 0, 0), 1e-12));
}

TEST(RigidBodyDynamics, RefusesNonPositiveMassInertiaAndGravity) {
  auto refused = [](const std::function<void(VehicleModel&)>& spoil) {
    VehicleModel v = roundVehicle();
    spoil(v);
    return refusal([&] { RigidBodyDynamics d(v); });
  };
  auto has = [](const std::string& msg, const std::string& part) { return msg.find(part) != std::string::npos; };
  std::string msg = refused([](VehicleModel& v) { v.mass_kg = 0.0; });
  EXPECT_TRUE(has(msg, "mass_kg = 0")) << msg;
  msg = refused([](VehicleModel& v) { v.mass_kg = NAN; });
  EXPECT_TRUE(has(msg, "mass_kg = nan")) << msg;
  msg = refused([](VehicleModel& v) { v.inertia_kg_m2.y() = -0.2; });
  EXPECT_TRUE(has(msg, "inertia_kg_m2[1] = -0.2")) << msg;
  msg = refused([](VehicleModel& v) { v.inertia_kg_m2.z() = INFINITY; });
  EXPECT_TRUE(has(msg, "inertia_kg_m2[2] = inf")) << msg;
  msg = refused([](VehicleModel& v) { v.gravity_m_s2 = -9.81; });
  EXPECT_TRUE(has(msg, "gravity_m_s2 = -9.81")) << msg;
  EXPECT_EQ(refused([](VehicleModel&) {}), "");
}

}  // namespace
}  // namespace omav_inspection
