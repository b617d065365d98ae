// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "omav_inspection/sim/odometry_noise.h"
#include "omav_inspection/sim/plant_params.h"
#include "test_helpers.h"

namespace omav_inspection {
namespace {

constexpr double kRate_hz = 250.0;  // [Hz]

// A slowly rotating, moving truth so frame mistakes show up.
OdometrySample truthAt(double t) {
  OdometrySample s;
  s.t = t;
  s.position_W = Vector3(0.3 * std::sin(0.1 * t), 0.2 * std::cos(0.07 * t), 1.0);
  s.q_WB = Quaternion(Eigen::AngleAxisd(0.2 * std::sin(0.05 * t), Vector3::UnitZ()));
  s.velocity_B = s.q_WB.conjugate() * Vector3(0.03 * std::cos(0.1 * t), -0.014 * std::sin(0.07 * t), 0.0);
  s.omega_B = Vector3(0.0, 0.0, 0.01 * std::cos(0.05 * t));
  return s;
}

struct Errors {
  Vector3 position_rmse = Vector3::Zero();  // [m]
  Vector3 attitude_rmse = Vector3::Zero();  // [rad] body-frame roll, pitch, yaw
  Vector3 velocity_rmse = Vector3::Zero();  // [m/s]
};

Errors run(OdometryNoise& noise, double duration_s) {
  Errors e;
  const int n = static_cast<int>(duration_s * kRate_hz);
  for (int k = 0; k < n; ++k) {
    const OdometrySample truth = truthAt(k / kRate_hz);
    const OdometrySample meas = noise.apply(truth, 1.0 / kRate_hz);
    const Vector3 dp = meas.position_W - truth.position_W;
    const Vector3 da = rotationLog(truth.q_WB.toRotationMatrix().transpose() * meas.q_WB.toRotationMatrix());
    const Vector3 dv = meas.velocity_B - truth.velocity_B;
    e.position_rmse += dp.cwiseAbs2() / n;
    e.attitude_rmse += da.cwiseAbs2() / n;
    e.velocity_rmse += dv.cwiseAbs2() / n;
  }
  e.position_rmse = e.position_rmse.cwiseSqrt();
  e.attitude_rmse = e.attitude_rmse.cwiseSqrt();
  e.velocity_rmse = e.velocity_rmse.cwiseSqrt();
  return e;
}

OdometryNoiseParams onboard() {
  OdometryNoiseParams p = loadPlantParams(test::sourcePath("config/plant.yaml")).odometry_noise;
  p.mode = EstimationMode::kOnboard;
  return p;
}

TEST(OdometryNoise, OnboardModeMatchesTableIV) {
  OdometryNoise noise(onboard(), 3);
  const Errors e = run(noise, 300.0);
  const Vector3 table_position_m(0.0123, 0.0106, 0.0093);  // Table IV
  const Vector3 table_attitude_rad(0.058, 0.049, 0.013);   // Table IV
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(e.position_rmse[i] / table_position_m[i], 1.0, 0.2) << "axis " << i << ": " << e.position_rmse[i];
    EXPECT_NEAR(e.attitude_rmse[i] / table_attitude_rad[i], 1.0, 0.2) << "axis " << i << ": " << e.attitude_rmse[i];
  }
  // velocity noise stays modest: drift rate (std / tau ~ 6 mm/s) plus white noise and the attitude bias
  EXPECT_LT(e.velocity_rmse.maxCoeff(), 0.012);
  EXPECT_GT(e.velocity_rmse.minCoeff(), 0.003);
}

TEST(OdometryNoise, ExternalModeIsWhiteAtTheConfiguredLevels) {
  OdometryNoiseParams p = onboard();
  p.mode = EstimationMode::kExternal;
  OdometryNoise noise(p, 5);
  const Errors e = run(noise, 60.0);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(e.position_rmse[i], p.external_position_std_m, 0.05 * p.external_position_std_m);
    EXPECT_NEAR(e.attitude_rmse[i], p.external_attitude_std_rad, 0.05 * p.external_attitude_std_rad);
    EXPECT_NEAR(e.velocity_rmse[i], p.external_velocity_std_m_s, 0.05 * p.external_velocity_std_m_s);
  }
  EXPECT_TRUE(noise.rollPitchBias_B().isZero());
}

TEST(OdometryNoise, VelocityErrorIsTheRateOfThePositionDrift) {
  OdometryNoiseParams p = onboard();
  p.onboard_velocity_white_std_m_s = 0.0;
  p.onboard_position_white_std_m = 0.0;
  p.onboard_roll_pitch_bias_rad.setZero();
  p.onboard_roll_pitch_drift_std_rad = 0.0;
  p.onboard_yaw_drift_std_rad = 0.0;
  p.onboard_attitude_white_std_rad = 0.0;
  OdometryNoise noise(p, 11);
  const int n = static_cast<int>(10.0 * kRate_hz);
  Vector3 integrated_W = Vector3::Zero();
  const Vector3 drift0 = noise.positionDrift_W();
  for (int k = 0; k < n; ++k) {
    const OdometrySample truth = truthAt(k / kRate_hz);
    const OdometrySample meas = noise.apply(truth, 1.0 / kRate_hz);
    integrated_W += (meas.q_WB * meas.velocity_B - truth.q_WB * truth.velocity_B) / kRate_hz;
  }
  const Vector3 drift_change = noise.positionDrift_W() - drift0;
  EXPECT_GT(drift_change.norm(), 0.003);  // it did drift
  EXPECT_TRUE(test::near(integrated_W, drift_change, 0.05 * drift_change.norm()));
}

TEST(OdometryNoise, SameSeedSameNoiseAndTheBiasSignDependsOnTheSeed) {
  OdometryNoise a(onboard(), 21), b(onboard(), 21);
  for (int k = 0; k < 1000; ++k) {
    const OdometrySample t = truthAt(k / kRate_hz);
    const OdometrySample ma = a.apply(t, 1.0 / kRate_hz), mb = b.apply(t, 1.0 / kRate_hz);
    ASSERT_EQ(ma.position_W, mb.position_W);
    ASSERT_EQ(ma.q_WB.coeffs(), mb.q_WB.coeffs());
    ASSERT_EQ(ma.omega_B, mb.omega_B);
  }
  bool saw_positive = false, saw_negative = false;
  for (std::uint64_t seed = 0; seed < 16; ++seed) {
    OdometryNoise n(onboard(), seed);
    EXPECT_NEAR(std::abs(n.rollPitchBias_B().x()), onboard().onboard_roll_pitch_bias_rad.x(), 1e-15);
    (n.rollPitchBias_B().x() > 0 ? saw_positive : saw_negative) = true;
  }
  EXPECT_TRUE(saw_positive && saw_negative);
}

TEST(OdometryNoise, InvalidParamsAreRefusedNamingTheField) {
  OdometryNoiseParams p;
  p.onboard_position_drift_time_constant_s = 0.0;
  try {
    p.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("position_drift_time_constant_s"), std::string::npos);
  }
  p = OdometryNoiseParams();
  p.external_position_std_m = -1.0;
  EXPECT_THROW(OdometryNoise(p, 1), std::invalid_argument);
}

}  // namespace
}  // namespace omav_inspection
