// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include <cmath>

#include "omav_inspection/common/vehicle_model.h"
#include "omav_inspection/experiments/impedance_law.h"
#include "test_helpers.h"

using omav_inspection::impedanceLawDisplacement_B;
using omav_inspection::ImpedancePreset;
using omav_inspection::Matrix3;
using omav_inspection::Vector3;
using omav_inspection::Vector6;
using omav_inspection::VehicleModel;
using omav_inspection::test::near;
using omav_inspection::test::wrench;

namespace {

Vector6 six(double a, double b, double c, double d, double e, double f) {
  Vector6 v;
  v << a, b, c, d, e, f;
  return v;
}

ImpedancePreset preset(const Vector6& multipliers, ImpedancePreset::Frame frame) {
  ImpedancePreset p;
  p.multipliers = multipliers;
  p.frame = frame;
  return p;
}

// K~ of config/controller.yaml: 72 N/m, 5.5 N m/rad on every axis.
const Vector6 kStiffness = six(72.0, 72.0, 72.0, 5.5, 5.5, 5.5);

// R_BT of the vehicle with phi_t = 30 deg: z_t = (sin 30, 0, -cos 30) = (0.5, 0, -0.866025), y_t = y_b,
// x_t = y_t x z_t = (-cos 30, 0, -sin 30) = (-0.866025, 0, -0.5).
Matrix3 toolAt30Deg() {
  VehicleModel v;
  v.tool_pitch_rad = M_PI / 6.0;
  return v.R_BT();
}

}  // namespace

// Body frame (Table III rope pulls): x = F / (m* K~) per axis, R_BT plays no part.
TEST(ImpedanceLaw, RopePullThreeInTheBodyFrame) {
  const ImpedancePreset p = preset(six(5.0, 5.0, 1.0, 1.0, 1.0, 1.0), ImpedancePreset::Frame::kBody);
  // 25 N along -x_b: -25 / (5 * 72) = -0.0694444 m; nothing else moves.
  EXPECT_TRUE(near(impedanceLawDisplacement_B(p, kStiffness, Matrix3::Identity(), wrench(-25, 0, 0, 0, 0, 0)),
                   six(-0.0694444, 0, 0, 0, 0, 0), 1e-6));
  // Every axis with its own multiplier: fy 10 / (5 * 72) = 0.0277778, fz 4 / (1 * 72) = 0.0555556,
  // tx 2 / (1 * 5.5) = 0.363636, ty -1 / 5.5 = -0.181818, tz 0.5 / 5.5 = 0.0909091.
  const Vector6 expected = six(-0.0694444, 0.0277778, 0.0555556, 0.363636, -0.181818, 0.0909091);
  EXPECT_TRUE(near(impedanceLawDisplacement_B(p, kStiffness, Matrix3::Identity(), wrench(-25, 10, 4, 2, -1, 0.5)),
                   expected, 1e-6));
  // A body preset ignores the tool rotation.
  EXPECT_TRUE(
      near(impedanceLawDisplacement_B(p, kStiffness, toolAt30Deg(), wrench(-25, 10, 4, 2, -1, 0.5)), expected, 1e-6));
}

TEST(ImpedanceLaw, RopePullFourYawInTheBodyFrame) {
  const ImpedancePreset p = preset(six(5.0, 5.0, 5.0, 5.0, 5.0, 0.25), ImpedancePreset::Frame::kBody);
  // 1 N m about z_b with I*_zz = 0.25 and K~_r = 5.5: 1 / (0.25 * 5.5) = 0.727273 rad.
  EXPECT_TRUE(near(impedanceLawDisplacement_B(p, kStiffness, Matrix3::Identity(), wrench(0, 0, 0, 0, 0, 1.0)),
                   six(0, 0, 0, 0, 0, 0.727273), 1e-6));
  // The same torque with I*_zz = 5 (rope pull 5, 3 N m): 3 / (5 * 5.5) = 0.109091 rad.
  const ImpedancePreset stiff = preset(six(5.0, 5.0, 5.0, 5.0, 5.0, 5.0), ImpedancePreset::Frame::kBody);
  EXPECT_TRUE(near(impedanceLawDisplacement_B(stiff, kStiffness, Matrix3::Identity(), wrench(0, 0, 0, 0, 0, 3.0)),
                   six(0, 0, 0, 0, 0, 0.109091), 1e-6));
}

TEST(ImpedanceLaw, StiffnessDividesPerAxis) {
  const ImpedancePreset p = preset(six(1, 1, 1, 1, 1, 1), ImpedancePreset::Frame::kBody);
  // Unit multipliers: x_i = tau_i / K~_i; K~ = (10, 20, 40, 1, 2, 4), tau = (1, 1, 1, 1, 1, 1).
  EXPECT_TRUE(
      near(impedanceLawDisplacement_B(p, six(10, 20, 40, 1, 2, 4), Matrix3::Identity(), wrench(1, 1, 1, 1, 1, 1)),
           six(0.1, 0.05, 0.025, 1.0, 0.5, 0.25), 1e-12));
}

// Tool frame at phi_t = 30 deg (the ToF servoing preset): compliant along z_t only (m*_z = 0.5, others 5).
TEST(ImpedanceLaw, ForceAlongToolAxisScaledByItsMultiplierOnly) {
  const ImpedancePreset p = preset(six(5.0, 5.0, 0.5, 5.0, 5.0, 5.0), ImpedancePreset::Frame::kTool);
  // F = 10 N along z_t = (5, 0, -8.660254): tool coordinates (0, 0, 10) -> / 0.5 -> 20 z_t = (10, 0, -17.320508)
  // -> / 72 -> (0.1388889, 0, -0.2405626). (Scaled by 1/m*_x = 0.2 instead it would be 2 z_t / 72.)
  const Vector3 z_t(0.5, 0.0, -0.8660254037844386);
  const Vector6 x =
      impedanceLawDisplacement_B(p, kStiffness, toolAt30Deg(), wrench(10 * z_t.x(), 0, 10 * z_t.z(), 0, 0, 0));
  EXPECT_TRUE(near(x, six(0.1388889, 0, -0.2405626, 0, 0, 0), 1e-6));
}

TEST(ImpedanceLaw, ForceAlongBodyXSplitsIntoToolAxes) {
  const ImpedancePreset p = preset(six(5.0, 5.0, 0.5, 5.0, 5.0, 5.0), ImpedancePreset::Frame::kTool);
  // F = (10, 0, 0): along x_t = (-0.866025, 0, -0.5) it has -8.660254, along z_t = (0.5, 0, -0.866025) it has 5.
  // Scaled: x_t part -8.660254 / 5 = -1.732051, z_t part 5 / 0.5 = 10. Back in base_link:
  //   -1.732051 x_t + 10 z_t = (1.5 + 5, 0, 0.866025 - 8.660254) = (6.5, 0, -7.794229) -> / 72 ->
  //   (0.0902778, 0, -0.1082532).
  const Vector6 x = impedanceLawDisplacement_B(p, kStiffness, toolAt30Deg(), wrench(10, 0, 0, 0, 0, 0));
  EXPECT_TRUE(near(x, six(0.0902778, 0, -0.1082532, 0, 0, 0), 1e-6));
  // A force along y_b = y_t: 6 N / (5 * 72) = 0.0166667 m along y_b.
  EXPECT_TRUE(near(impedanceLawDisplacement_B(p, kStiffness, toolAt30Deg(), wrench(0, 6, 0, 0, 0, 0)),
                   six(0, 0.0166667, 0, 0, 0, 0), 1e-6));
}

TEST(ImpedanceLaw, TorqueInTheToolFrameUsesTheRotationalMultipliers) {
  // Distinct rotational multipliers about x_t, y_t, z_t: 1, 2, 4 (translation stiff: 5).
  const ImpedancePreset p = preset(six(5.0, 5.0, 5.0, 1.0, 2.0, 4.0), ImpedancePreset::Frame::kTool);
  // tau = 1 N m about x_b: about x_t -0.866025, about z_t 0.5. Scaled: -0.866025 / 1, 0.5 / 4 = 0.125. Back:
  //   -0.866025 x_t + 0.125 z_t = (0.75 + 0.0625, 0, 0.4330127 - 0.1082532) = (0.8125, 0, 0.3247595)
  //   -> / 5.5 -> (0.1477273, 0, 0.0590472). About y_b = y_t: 2 N m / (2 * 5.5) = 0.1818182.
  const Vector6 x = impedanceLawDisplacement_B(p, kStiffness, toolAt30Deg(), wrench(0, 0, 0, 1, 2, 0));
  EXPECT_TRUE(near(x, six(0, 0, 0, 0.1477273, 0.1818182, 0.0590472), 1e-6));
}

TEST(ImpedanceLaw, ToolFrameAtNinetyDegreesMapsZtOntoXb) {
  // phi_t = 90 deg: z_t = x_b, x_t = -z_b. Push-and-slide preset (m*_z = 0.25 along z_t = x_b, 5 elsewhere):
  // F = (-1.8, 3, 6): x_b -1.8 / (0.25 * 72) = -0.1, y_b 3 / (5 * 72) = 0.0083333, z_b 6 / (5 * 72) = 0.0166667.
  const ImpedancePreset p = preset(six(5.0, 5.0, 0.25, 5.0, 5.0, 5.0), ImpedancePreset::Frame::kTool);
  const VehicleModel v;  // phi_t = 90 deg
  EXPECT_TRUE(near(impedanceLawDisplacement_B(p, kStiffness, v.R_BT(), wrench(-1.8, 3, 6, 0, 0, 0)),
                   six(-0.1, 0.0083333, 0.0166667, 0, 0, 0), 1e-6));
}
