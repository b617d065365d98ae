// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "omav_inspection/common/vehicle_model.h"
#include "omav_inspection/control/impedance_controller.h"
#include "omav_inspection/control/impedance_presets.h"
#include "test_helpers.h"

using omav_inspection::ControlReference;
using omav_inspection::ControlState;
using omav_inspection::ImpedanceController;
using omav_inspection::ImpedancePreset;
using omav_inspection::loadImpedancePresets;
using omav_inspection::Matrix3;
using omav_inspection::Quaternion;
using omav_inspection::Vector3;
using omav_inspection::Vector6;
using omav_inspection::VehicleModel;
using omav_inspection::Wrench;
using omav_inspection::test::near;
using omav_inspection::test::sourcePath;
using omav_inspection::test::wrench;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kMg = 4.75 * 9.81;  // [N] 46.5975, the weight of the Table I vehicle

// Round gains so the hand computations below stay readable (the defaults are tested separately).
ImpedanceController::Params roundGains() {
  ImpedanceController::Params p;
  p.stiffness_translational_n_m = Vector3::Constant(72.0);
  p.damping_translational_n_s_m = Vector3::Constant(30.0);
  p.stiffness_rotational_nm_rad = Vector3::Constant(5.5);
  p.damping_rotational_nm_s_rad = Vector3::Constant(1.0);
  return p;
}

VehicleModel vehicleAt(double pitch_deg) {
  VehicleModel v;  // Table I defaults (m = 4.75 kg, J = diag(0.10, 0.10, 0.18) kg m^2)
  v.tool_pitch_rad = pitch_deg * kPi / 180.0;
  v.validate();
  return v;
}

ImpedancePreset preset(const std::string& name) {
  return loadImpedancePresets(sourcePath("config/impedance_presets.yaml")).at(name);
}

ImpedancePreset toolPreset(double pitch_deg, const Vector6& multipliers) {
  ImpedancePreset p;
  p.name = "test";
  p.arm_pitch_rad = pitch_deg * kPi / 180.0;
  p.multipliers = multipliers;
  p.frame = ImpedancePreset::Frame::kTool;
  return p;
}

Wrench computeOrFail(ImpedanceController& c, const ControlState& s, const ControlReference& r, const Wrench& tau_hat) {
  Wrench w = Wrench::Constant(std::numeric_limits<double>::quiet_NaN());
  EXPECT_TRUE(c.compute(s, r, tau_hat, w));
  return w;
}

}  // namespace

// Level hover exactly on the set point with no estimate: only g remains, [0, 0, m g, 0, 0, 0], whatever the
// preset (the feed-through (R^T M~^-1 R - I) tau_hat vanishes with tau_hat = 0).
TEST(ImpedanceController, ZeroErrorLevelHoverGivesExactlyTheWeight) {
  const VehicleModel vehicle = vehicleAt(90.0);
  for (const auto& kv : loadImpedancePresets(sourcePath("config/impedance_presets.yaml"))) {
    if (kv.second.arm_pitch_rad != vehicle.tool_pitch_rad) continue;
    ImpedanceController c(vehicle, ImpedanceController::Params(), kv.second);
    ControlState s;
    s.p_W = Vector3(1.0, -2.0, 1.0);
    ControlReference r;
    r.p_W = s.p_W;
    const Wrench w = computeOrFail(c, s, r, Wrench::Zero());
    EXPECT_EQ(w, wrench(0.0, 0.0, kMg, 0.0, 0.0, 0.0)) << kv.first << ": " << w.transpose();
  }
}

// Finite is not plausible (issue 8): an odometry twist of 1e307 or a reference acceleration of 1e308 gave inf
// or NaN on command/wrench. Outside the envelope compute() refuses and keeps its stored errors.
TEST(ImpedanceController, InputsOutsideTheEnvelopeAreRefused) {
  ImpedanceController c(vehicleAt(90.0), roundGains(), preset("rope_pull_5"));
  ControlState s;
  s.p_W = Vector3(0.1, 0.0, 1.0);
  ControlReference r;
  r.p_W = Vector3(0.0, 0.0, 1.0);
  const Wrench ok = computeOrFail(c, s, r, Wrench::Zero());
  const Vector6 x_err = c.poseError_B();
  auto refused = [&](const ControlState& st, const ControlReference& ref, const Wrench& tau_hat) {
    Wrench w = wrench(7, 7, 7, 7, 7, 7);
    const bool computed = c.compute(st, ref, tau_hat, w);
    return !computed && w == wrench(7, 7, 7, 7, 7, 7) && c.poseError_B() == x_err;
  };
  ControlState fast = s;
  fast.v_B.x() = 1e307;
  ControlState spinning = s;
  spinning.omega_B.z() = 36.0;  // [rad/s] > 35
  ControlState far = s;
  far.p_W.x() = 1001.0;  // [m] > 1000
  ControlReference jerky = r;
  jerky.a_W.z() = 1e308;
  ControlReference whirl = r;
  whirl.alpha_W.x() = 201.0;  // [rad/s^2] > 200
  EXPECT_TRUE(refused(fast, r, Wrench::Zero()));
  EXPECT_TRUE(refused(spinning, r, Wrench::Zero()));
  EXPECT_TRUE(refused(far, r, Wrench::Zero()));
  EXPECT_TRUE(refused(s, jerky, Wrench::Zero()));
  EXPECT_TRUE(refused(s, whirl, Wrench::Zero()));
  EXPECT_TRUE(refused(s, r, wrench(0, 0, 0, 0, 0, 101.0)));  // [N m] estimate > 100
  // Just inside the bounds it computes, and the same sample as before gives the same wrench.
  ControlState brisk = s;
  brisk.v_B.x() = 19.9;
  Wrench w;
  EXPECT_TRUE(c.compute(brisk, r, Wrench::Zero(), w));
  EXPECT_EQ(computeOrFail(c, s, r, Wrench::Zero()), ok);
}

// phi_t = 90 deg, level hover, 10 cm ahead of the set point along x: force = -K~ x~ = -72 * 0.1 = -7.2 N along
// x_b, plus m g = 46.5975 N along z_b.
// Adding tau_hat = (-1.8, 0.5, 1.0 | 0.1, -0.2, 0.3) with push_and_slide (tool frame, m* = 5, 5, 0.25 | 5, 5, 5):
// at 90 deg z_t = x_b, y_t = y_b, x_t = -z_b, so x_b gets (1/0.25 - 1) = 3 and y_b, z_b and all torques get
// (1/5 - 1) = -0.8: feed-through = (-5.4, -0.4, -0.8 | -0.08, 0.16, -0.24).
// With rope_pull_1 (body frame, m* = 0.25, 0.25, 1 | 1, 1, 1): x_b and y_b get 3, the rest 0:
// feed-through = (-5.4, 1.5, 0 | 0, 0, 0).
TEST(ImpedanceController, HandComputedAtNinetyDegrees) {
  const VehicleModel vehicle = vehicleAt(90.0);
  ControlState s;
  s.p_W = Vector3(0.1, 0.0, 1.0);
  ControlReference r;
  r.p_W = Vector3(0.0, 0.0, 1.0);
  const Wrench tau_hat = wrench(-1.8, 0.5, 1.0, 0.1, -0.2, 0.3);

  ImpedanceController slide(vehicle, roundGains(), preset("push_and_slide"));
  EXPECT_TRUE(near(computeOrFail(slide, s, r, Wrench::Zero()), wrench(-7.2, 0.0, kMg, 0.0, 0.0, 0.0), 1e-12));
  EXPECT_TRUE(near(computeOrFail(slide, s, r, tau_hat), wrench(-12.6, -0.4, kMg - 0.8, -0.08, 0.16, -0.24), 1e-12));
  EXPECT_TRUE(near(slide.poseError_B(), wrench(0.1, 0.0, 0.0, 0.0, 0.0, 0.0), 1e-15));

  ImpedanceController rope(vehicle, roundGains(), preset("rope_pull_1"));
  EXPECT_TRUE(near(computeOrFail(rope, s, r, tau_hat), wrench(-12.6, 1.5, kMg, 0.0, 0.0, 0.0), 1e-12));
}

// phi_t = 90 deg, rolled 0.3 rad about x_W (R_WB = Rx(0.3)), reference level, 10 cm off along y_W:
//   g = m g R^T z_W = 46.5975 (0, sin 0.3, cos 0.3) = (0, 13.770503, 44.516292)
//   x~_p = R^T (0, 0.1, 0) = (0, 0.1 cos 0.3, -0.1 sin 0.3) -> -72 x~_p = (0, -6.878423, 2.127745)
//   e_R = log(Rx(0.3)) = (0.3, 0, 0)                       -> -5.5 e_R = (-1.65, 0, 0)
TEST(ImpedanceController, HandComputedTiltedWithAttitudeError) {
  ImpedanceController c(vehicleAt(90.0), roundGains(), preset("rope_pull_5"));
  ControlState s;
  s.p_W = Vector3(0.0, 0.1, 1.0);
  s.q_WB = Quaternion(Eigen::AngleAxisd(0.3, Vector3::UnitX()));
  ControlReference r;
  r.p_W = Vector3(0.0, 0.0, 1.0);
  const Wrench expected = wrench(0.0, 13.770503 - 6.878423, 44.516292 + 2.127745, -1.65, 0.0, 0.0);
  EXPECT_TRUE(near(computeOrFail(c, s, r, Wrench::Zero()), expected, 1e-5));
  EXPECT_TRUE(near(c.poseError_B().tail<3>(), Vector3(0.3, 0.0, 0.0), 1e-12));
}

// phi_t = 30 deg with tof_servoing (tool frame, m* = 5, 5, 0.5 | 5, 5, 5), level, on the position set point,
// moving v_B = (0.5, 0, 0) and spinning omega_B = (0.2, -0.1, 0.3) against a reference at rest.
//   tool axes at 30 deg: z_t = (0.5, 0, -0.866025), x_t = y_t x z_t = (-0.866025, 0, -0.5)
//   damping: -30 * v = (-15, 0, 0);  -1.0 * omega = (-0.2, 0.1, -0.3)
//   C v: m omega x v = 4.75 (0, 0.15, 0.05) = (0, 0.7125, 0.2375);
//        J omega = (0.02, -0.01, 0.054), omega x J omega = (-0.0024, -0.0048, 0)
//   tau_hat force (2, 0, 0): tool coordinates (x_b.x_t, ., x_b.z_t) * 2 = (-1.732051, 0, 1), scaled by
//        (1/5 - 1, ., 1/0.5 - 1) = (-0.8, ., 1): (1.385641, 0, 1); back in body 1.385641 x_t + z_t
//        = (-1.2 + 0.5, 0, -0.69282 - 0.866025) = (-0.7, 0, -1.558846)
//   tau_hat torque (0, 0, 0.5): isotropic 1/5 - 1 = -0.8 -> (0, 0, -0.4)
//   total force (-15.7, 0.7125, 46.5975 + 0.2375 - 1.558846 = 45.276154), torque (-0.2024, 0.0952, -0.7)
TEST(ImpedanceController, HandComputedAtThirtyDegreesWithRotation) {
  ImpedanceController c(vehicleAt(30.0), roundGains(), preset("tof_servoing"));
  ControlState s;
  s.p_W = Vector3(2.0, 0.0, 3.0);
  s.v_B = Vector3(0.5, 0.0, 0.0);
  s.omega_B = Vector3(0.2, -0.1, 0.3);
  ControlReference r;
  r.p_W = s.p_W;
  const Wrench expected = wrench(-15.7, 0.7125, 45.276154, -0.2024, 0.0952, -0.7);
  EXPECT_TRUE(near(computeOrFail(c, s, r, wrench(2.0, 0.0, 0.0, 0.0, 0.0, 0.5)), expected, 1e-6));
  EXPECT_TRUE(near(c.twistError_B(), wrench(0.5, 0.0, 0.0, 0.2, -0.1, 0.3), 1e-15));
}

// The frame convention of R in Eq. (6), at phi_t = 30 deg where the two readings differ. m*_z = 0.25 along z_t,
// m*_x = m*_y = 5: an estimated force along z_t must come out amplified by 1/0.25 - 1 = 3 along z_t, one
// along x_t or y_t by 1/5 - 1 = -0.8 (2 N along z_t -> 6 z_t = (3, 0, -5.196152); 2 N along x_t -> -1.6 x_t =
// (1.385641, 0, 0.8)). The other reading, R = R_BT, i.e. R_BT^T diag^-1 R_BT, maps 2 N along z_t to
// (-2.7, 0, -1.905256): off by more than 5 N, so this test tells them apart.
TEST(ImpedanceController, CompliantAxisIsZtAtThirtyDegrees) {
  const VehicleModel vehicle = vehicleAt(30.0);
  Vector6 m;
  m << 5.0, 5.0, 0.25, 5.0, 5.0, 5.0;
  ImpedanceController c(vehicle, roundGains(), toolPreset(30.0, m));
  const Vector3 z_t(0.5, 0.0, -std::sqrt(3.0) / 2.0);
  const Vector3 x_t(-std::sqrt(3.0) / 2.0, 0.0, -0.5);
  ASSERT_TRUE(near(vehicle.R_BT().col(2), z_t, 1e-12));
  ASSERT_TRUE(near(vehicle.R_BT().col(0), x_t, 1e-12));
  const Wrench weight = wrench(0.0, 0.0, kMg, 0.0, 0.0, 0.0);
  ControlState s;
  ControlReference r;

  Wrench along_z = Wrench::Zero();
  along_z.head<3>() = 2.0 * z_t;
  const Wrench w_z = computeOrFail(c, s, r, along_z) - weight;
  EXPECT_TRUE(near(w_z, wrench(3.0, 0.0, -5.196152, 0.0, 0.0, 0.0), 1e-6));

  Wrench along_x = Wrench::Zero();
  along_x.head<3>() = 2.0 * x_t;
  EXPECT_TRUE(near(computeOrFail(c, s, r, along_x) - weight, wrench(1.385641, 0.0, 0.8, 0.0, 0.0, 0.0), 1e-6));

  Wrench along_y = wrench(0.0, 2.0, 0.0, 0.0, 0.0, 0.0);
  EXPECT_TRUE(near(computeOrFail(c, s, r, along_y) - weight, wrench(0.0, -1.6, 0.0, 0.0, 0.0, 0.0), 1e-12));

  const Matrix3 R = vehicle.R_BT();
  const Vector3 other_reading = R.transpose() * m.head<3>().cwiseInverse().asDiagonal() * R * (2.0 * z_t) - 2.0 * z_t;
  EXPECT_TRUE(near(other_reading, Vector3(-2.7, 0.0, -1.905256), 1e-6));
  EXPECT_GT((w_z.head<3>() - other_reading).norm(), 5.0);
}

// Steady state in contact (Sec. VI-E): contact_ndt, set point 10 cm behind the wall along z_t = x_b.
// The wall pushes with tau_e = (-f, 0, 0); at rest tau_a + tau_e - g = 0 with
// tau_a,x = 3 tau_e,x - 72 * (-0.1): 4 tau_e,x = -7.2 -> f = 1.8 N = m* K~ d = 0.25 * 72 * 0.1.
TEST(ImpedanceController, ContactForceOfThePaper) {
  ImpedanceController c(vehicleAt(90.0), ImpedanceController::Params(), preset("contact_ndt"));
  ControlState s;
  s.p_W = Vector3(0.0, 0.0, 1.0);  // held by the wall
  ControlReference r;
  r.p_W = Vector3(0.1, 0.0, 1.0);  // 10 cm behind it
  const Wrench tau_e = wrench(-1.8, 0.0, 0.0, 0.0, 0.0, 0.0);
  const Wrench net = computeOrFail(c, s, r, tau_e) + tau_e - wrench(0.0, 0.0, kMg, 0.0, 0.0, 0.0);
  EXPECT_TRUE(near(net, Wrench::Zero(), 1e-12));
}

// Feed-forward M v_dot_ref. (a) Yawed 90 deg, a_ref = (1, 0, 0) m/s^2 and alpha_ref = (0, 0, 2) rad/s^2 in world:
// R^T x_W = (0, -1, 0), so force (0, -4.75, m g) and torque (0, 0, 0.18 * 2 = 0.36).
// (b) Turning at omega = (0, 0, 0.5) while the reference flies straight at 1 m/s along x_W (v_B = R^T v_ref,
// no error): C v = m omega x v = (0, 2.375, 0) and M v_dot_ref = -m omega x R^T v_ref = (0, -2.375, 0) cancel:
// no lateral force is needed to keep a constant world velocity.
TEST(ImpedanceController, ReferenceFeedForward) {
  ImpedanceController c(vehicleAt(90.0), roundGains(), preset("rope_pull_5"));
  ControlState s;
  s.q_WB = Quaternion(Eigen::AngleAxisd(kPi / 2.0, Vector3::UnitZ()));
  ControlReference r;
  r.q_WB = s.q_WB;
  r.a_W = Vector3(1.0, 0.0, 0.0);
  r.alpha_W = Vector3(0.0, 0.0, 2.0);
  EXPECT_TRUE(near(computeOrFail(c, s, r, Wrench::Zero()), wrench(0.0, -4.75, kMg, 0.0, 0.0, 0.36), 1e-12));

  ControlState turning;
  turning.v_B = Vector3(1.0, 0.0, 0.0);
  turning.omega_B = Vector3(0.0, 0.0, 0.5);
  ControlReference straight;
  straight.v_W = Vector3(1.0, 0.0, 0.0);
  straight.omega_W = Vector3(0.0, 0.0, 0.5);
  EXPECT_TRUE(near(computeOrFail(c, turning, straight, Wrench::Zero()), wrench(0.0, 0.0, kMg, 0.0, 0.0, 0.0), 1e-12));
}

// The position error is clamped in norm: (3, 4, 0) m -> (0.6, 0.8, 0) -> force (-43.2, -57.6, m g). The
// attitude error is the rotation vector, bounded by pi: 3.0 rad of yaw -> -5.5 * 3.0 = -16.5 N m; 3.5 rad is
// the same as -2.783185 rad -> +15.307519 N m (the shorter way round).
TEST(ImpedanceController, ErrorsAreBounded) {
  ImpedanceController c(vehicleAt(90.0), roundGains(), preset("rope_pull_5"));
  ControlState s;
  s.p_W = Vector3(3.0, 4.0, 1.0);
  ControlReference r;
  r.p_W = Vector3(0.0, 0.0, 1.0);
  EXPECT_TRUE(near(computeOrFail(c, s, r, Wrench::Zero()), wrench(-43.2, -57.6, kMg, 0.0, 0.0, 0.0), 1e-12));
  s.p_W = r.p_W;
  s.q_WB = Quaternion(Eigen::AngleAxisd(3.0, Vector3::UnitZ()));
  EXPECT_NEAR(computeOrFail(c, s, r, Wrench::Zero())[5], -16.5, 1e-9);
  s.q_WB = Quaternion(Eigen::AngleAxisd(3.5, Vector3::UnitZ()));
  EXPECT_NEAR(computeOrFail(c, s, r, Wrench::Zero())[5], 15.307519, 1e-6);
}

TEST(ImpedanceController, NonFiniteInputLeavesOutputUntouched) {
  ImpedanceController c(vehicleAt(90.0), roundGains(), preset("rope_pull_5"));
  ControlState s;
  s.p_W = Vector3(0.1, 0.0, 0.0);
  ControlReference r;
  Wrench w = Wrench::Zero();
  ASSERT_TRUE(c.compute(s, r, Wrench::Zero(), w));
  const Wrench good = w;
  const Vector6 x_err = c.poseError_B();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  ControlState bad_s = s;
  bad_s.omega_B.y() = nan;
  EXPECT_FALSE(c.compute(bad_s, r, Wrench::Zero(), w));
  ControlReference bad_r = r;
  bad_r.a_W.z() = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(c.compute(s, bad_r, Wrench::Zero(), w));
  EXPECT_FALSE(c.compute(s, r, wrench(0.0, 0.0, nan, 0.0, 0.0, 0.0), w));
  bad_r = r;
  bad_r.q_WB = Quaternion(0.0, 0.0, 0.0, 0.0);
  EXPECT_FALSE(c.compute(s, bad_r, Wrench::Zero(), w));
  EXPECT_EQ(w, good);
  EXPECT_EQ(c.poseError_B(), x_err);
}

TEST(ImpedanceController, SettersValidateAndKeepOldValuesOnFailure) {
  ImpedanceController c(vehicleAt(90.0), roundGains(), preset("push_and_slide"));
  ImpedanceController::Params bad = roundGains();
  bad.damping_rotational_nm_s_rad.z() = 0.0;
  try {
    c.setGains(bad);
    ADD_FAILURE() << "expected a refusal";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("damping_rotational_nm_s_rad[2] = 0"), std::string::npos) << e.what();
  }
  EXPECT_EQ(c.params().damping_rotational_nm_s_rad, Vector3::Constant(1.0));
  bad = roundGains();
  bad.stiffness_translational_n_m.x() = -72.0;
  EXPECT_THROW(c.setGains(bad), std::invalid_argument);
  bad = roundGains();
  bad.max_position_error_m = std::numeric_limits<double>::infinity();
  EXPECT_THROW(c.setGains(bad), std::invalid_argument);

  const Matrix3 before = c.inverseApparentInertia_B().topLeftCorner<3, 3>();
  try {
    c.setPreset(preset("tof_servoing"));  // made for the 30 deg arm
    ADD_FAILURE() << "expected a refusal";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("30"), std::string::npos) << what;
    EXPECT_NE(what.find("90"), std::string::npos) << what;
  }
  ImpedancePreset broken = preset("contact_ndt");
  broken.multipliers[4] = -5.0;
  EXPECT_THROW(c.setPreset(broken), std::invalid_argument);
  EXPECT_EQ(c.preset().name, "push_and_slide");
  EXPECT_EQ(Matrix3(c.inverseApparentInertia_B().topLeftCorner<3, 3>()), before);
  EXPECT_NEAR(before(0, 0), 4.0, 1e-12);  // 1 / 0.25 along z_t = x_b

  c.setPreset(preset("force_eval_2"));  // m*_z = 2 along z_t = x_b
  EXPECT_NEAR(c.inverseApparentInertia_B()(0, 0), 0.5, 1e-12);
  EXPECT_THROW(ImpedanceController(vehicleAt(30.0), roundGains(), preset("contact_ndt")), std::invalid_argument);
}

// Defaults: K~_t = 72 N/m (Sec. VI-E), D~_t = 2 * 0.8 * sqrt(72 * 4.75) = 29.59, K~_r = 5.5 N m/rad,
// D~_r = 2 * 0.8 * sqrt(5.5 * J) = (1.187, 1.187, 1.592); config/controller.yaml carries the same numbers.
TEST(ImpedanceController, DefaultsAndControllerYaml) {
  const ImpedanceController::Params d;
  EXPECT_NO_THROW(d.validate());
  EXPECT_EQ(d.stiffness_translational_n_m, Vector3::Constant(72.0));
  EXPECT_NEAR(d.damping_translational_n_s_m.x(), 29.59, 0.05);
  EXPECT_EQ(d.stiffness_rotational_nm_rad, Vector3::Constant(5.5));
  EXPECT_TRUE(near(d.damping_rotational_nm_s_rad, Vector3(1.187, 1.187, 1.592), 0.005));
  const YAML::Node root = YAML::LoadFile(sourcePath("config/controller.yaml"));
  const ImpedanceController::Params y =
      omav_inspection::impedanceControllerParamsFromYaml(root, "config/controller.yaml");
  EXPECT_EQ(y.stiffness_translational_n_m, d.stiffness_translational_n_m);
  EXPECT_EQ(y.damping_translational_n_s_m, d.damping_translational_n_s_m);
  EXPECT_EQ(y.stiffness_rotational_nm_rad, d.stiffness_rotational_nm_rad);
  EXPECT_EQ(y.damping_rotational_nm_s_rad, d.damping_rotational_nm_s_rad);
  EXPECT_DOUBLE_EQ(y.max_position_error_m, d.max_position_error_m);
  EXPECT_DOUBLE_EQ(y.max_bias_force_n, d.max_bias_force_n);
  EXPECT_DOUBLE_EQ(y.max_bias_torque_nm, d.max_bias_torque_nm);
  try {
    omav_inspection::impedanceControllerParamsFromYaml(
        YAML::Load("{impedance_controller: {stiffness_translational_n_m: [1, 2]}}"), "broken.yaml");
    ADD_FAILURE() << "expected a refusal";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();  // every problem at once
    for (const char* key :
         {"stiffness_translational_n_m", "damping_translational_n_s_m", "stiffness_rotational_nm_rad",
          "damping_rotational_nm_s_rad", "max_position_error_m", "max_bias_force_n", "max_bias_torque_nm"})
      EXPECT_NE(what.find(std::string("impedance_controller.") + key), std::string::npos) << key << " in " << what;
    EXPECT_NE(what.find("broken.yaml"), std::string::npos) << what;
  }
}

// The tare (setWrenchBias): a bias b taken in free flight is cancelled like a model term and only tau_hat - b is
// external. Hand computation at phi_t = 90 deg, tool-frame preset m_z = 0.5 (z_t = +x_b: M~^-1 = 2 along x_b,
// 0.2 on the other axes), level hover exactly on the set point, so only g = [0, 0, m g, 0, 0, 0] and the
// estimate terms remain:
//   tau_hat = b      -> g - b                         (the command of the tare's moment, no sag afterwards)
//   tau_hat = b + f  -> g - b + (M~^-1 - I) f = g - b + (2 - 1) f   for f along z_t
TEST(ImpedanceController, AWrenchBiasIsCancelledAndOnlyTheRestIsExternal) {
  const VehicleModel vehicle = vehicleAt(90.0);
  Vector6 m;
  m << 5.0, 5.0, 0.5, 5.0, 5.0, 5.0;
  ImpedanceController c(vehicle, roundGains(), toolPreset(90.0, m));
  ControlState s;
  ControlReference r;
  const Wrench b = wrench(1.0, 0.0, -2.8, 0.1, 0.0, 0.0);
  ASSERT_TRUE(c.setWrenchBias(b));
  EXPECT_TRUE(near(c.wrenchBias_B(), b, 0.0));
  const Wrench g = wrench(0.0, 0.0, kMg, 0.0, 0.0, 0.0);
  EXPECT_TRUE(near(computeOrFail(c, s, r, b), wrench(-1.0, 0.0, kMg + 2.8, -0.1, 0.0, 0.0), 1e-9));
  const Wrench f = wrench(2.0, 0.0, 0.0, 0.0, 0.0, 0.0);
  EXPECT_TRUE(near(computeOrFail(c, s, r, b + f), wrench(1.0, 0.0, kMg + 2.8, -0.1, 0.0, 0.0), 1e-9));
  // Without the bias the same estimate is all external and amplified: (M~^-1 - I) b on every axis.
  ASSERT_TRUE(c.setWrenchBias(Wrench::Zero()));
  EXPECT_TRUE(near(computeOrFail(c, s, r, b), g + wrench(1.0, 0.0, 2.8 * 0.8, -0.1 * 0.8, 0.0, 0.0), 1e-9));
}

// A bias that is not the vehicle's own small model error is refused and the old one kept.
TEST(ImpedanceController, AnAbsurdWrenchBiasIsRefusedAndChangesNothing) {
  ImpedanceController c(vehicleAt(90.0), roundGains(), preset("push_and_slide"));
  const Wrench b = wrench(0.0, 0.0, 2.0, 0.0, 0.0, 0.0);
  ASSERT_TRUE(c.setWrenchBias(b));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const Wrench& bad : {wrench(nan, 0, 0, 0, 0, 0), wrench(0, 0, 10.5, 0, 0, 0), wrench(6, 6, 6, 0, 0, 0),
                            wrench(0, 0, 0, 0, 0, 3.5), wrench(0, 0, 0, 2.0, 2.0, 2.0)}) {
    EXPECT_FALSE(c.setWrenchBias(bad));
    EXPECT_TRUE(near(c.wrenchBias_B(), b, 0.0));
  }
  c.reset();  // a flight segment's errors go, the vehicle's bias stays
  EXPECT_TRUE(near(c.wrenchBias_B(), b, 0.0));
}
