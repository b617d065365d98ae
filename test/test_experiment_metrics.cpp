// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>
#include <stdlib.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "omav_inspection/experiments/experiment_metrics.h"
#include "test_helpers.h"

using omav_inspection::attitudeDeviation;
using omav_inspection::ExperimentMetrics;
using omav_inspection::ExperimentRecorder;
using omav_inspection::ExperimentSample;
using omav_inspection::ExperimentSpec;
using omav_inspection::PullMetrics;
using omav_inspection::PullSpec;
using omav_inspection::Quaternion;
using omav_inspection::Vector3;
using omav_inspection::Wrench;
using omav_inspection::yawDeviation;
using omav_inspection::test::near;
using omav_inspection::test::refusal;
using omav_inspection::test::wrench;

namespace {

constexpr double kDeg = M_PI / 180.0;

Quaternion yaw(double rad) { return Quaternion(Eigen::AngleAxisd(rad, Vector3::UnitZ())); }
Quaternion roll(double rad) { return Quaternion(Eigen::AngleAxisd(rad, Vector3::UnitX())); }

PullSpec pull(const Vector3& force_B, double torque, double start, double ramp, double hold) {
  PullSpec p;
  p.force_B_n = force_B;
  p.yaw_torque_nm = torque;
  p.start_s = start;
  p.ramp_s = ramp;
  p.hold_s = hold;
  return p;
}

// A sample around a reference at (0, 0, 1) with yaw `ref_yaw`: offset p - p_ref, then yaw `dev` and roll `r`
// relative to the reference (R = R_ref Rz(dev) Rx(r): yaw deviation dev, attitude 2 acos(cos(dev/2) cos(r/2))).
ExperimentSample sample(double t, const Vector3& offset, double dev, double r, double ref_yaw = 0.0,
                        const Wrench& est = Wrench::Zero(), const Wrench& truth = Wrench::Zero()) {
  ExperimentSample s;
  s.t = t;
  s.reference_position_W = Vector3(0, 0, 1);
  s.position_W = s.reference_position_W + offset;
  s.reference_q_WB = yaw(ref_yaw);
  s.q_WB = s.reference_q_WB * yaw(dev) * roll(r);
  s.estimate_B = est;
  s.external_truth_B = truth;
  return s;
}

}  // namespace

TEST(ExperimentMetrics, YawAndAttitudeDeviation) {
  // Wrapped: 179 deg against -179 deg is -2 deg, not 358 deg; -3 rad against 3 rad is 2 pi - 6 = 0.283185.
  EXPECT_NEAR(yawDeviation(yaw(179 * kDeg), yaw(-179 * kDeg)), -2 * kDeg, 1e-12);
  EXPECT_NEAR(yawDeviation(yaw(-179 * kDeg), yaw(179 * kDeg)), 2 * kDeg, 1e-12);
  EXPECT_NEAR(yawDeviation(yaw(-3.0), yaw(3.0)), 0.2831853, 1e-6);
  // Pitch leaves the heading: Rz(0.3) Ry(0.5) has first column (cos 0.3 cos 0.5, sin 0.3 cos 0.5, .) -> yaw 0.3.
  const Quaternion pitched = yaw(0.3) * Quaternion(Eigen::AngleAxisd(0.5, Vector3::UnitY()));
  EXPECT_NEAR(yawDeviation(pitched, yaw(-0.2)), 0.5, 1e-12);
  // The full angle: R_ref Rx(0.4) is 0.4 from R_ref; Rz(0.3) Rx(0.4) is 2 acos(cos 0.15 cos 0.2) = 0.498794.
  EXPECT_NEAR(attitudeDeviation(yaw(1.0) * roll(0.4), yaw(1.0)), 0.4, 1e-12);
  EXPECT_NEAR(attitudeDeviation(yaw(0.3) * roll(0.4), Quaternion::Identity()), 0.4987935, 1e-6);
  EXPECT_NEAR(attitudeDeviation(Quaternion::Identity(), yaw(0.3) * roll(0.4)), 0.4987935, 1e-6);
  // -q is the same attitude.
  const Quaternion q = yaw(0.3) * roll(0.4);
  EXPECT_NEAR(attitudeDeviation(Quaternion(-q.w(), -q.x(), -q.y(), -q.z()), q), 0.0, 1e-7);
}

// One pull of -5 N along x_b, the reference turned 90 deg in yaw: the pull points along -y_W.
// Pull from 1 s (ramp 0.5, hold 2): end of hold 3.5 s, end 4 s; the last second of the hold is [2.5, 3.5].
TEST(ExperimentMetrics, PullMetricsByHand) {
  ExperimentSpec spec;
  spec.pulls.push_back(pull(Vector3(-5, 0, 0), 0.0, 1.0, 0.5, 2.0));
  ExperimentRecorder rec(spec, 16);
  const double ref = 90 * kDeg;
  const Wrench outside = wrench(100, 100, 100, 100, 100, 100);                 // must not reach the end-of-hold means
  rec.add(sample(0.0, Vector3(0.5, 0, 0), 1.0, 0.0, ref, outside, -outside));  // before the pull
  rec.add(sample(0.5, Vector3::Zero(), 0.0, 0.0, ref, outside, -outside));
  rec.add(sample(1.25, Vector3::Zero(), 0.0, 0.0, ref, outside, -outside));
  rec.add(sample(1.5, Vector3(0, -0.3, 0.4), -0.5, 0.0, ref, outside, -outside));  // peak |yaw| 0.5
  rec.add(sample(2.0, Vector3(0, -0.6, 0.8), 0.0, 0.7, ref, outside, -outside));   // peak 1.0 m, 0.7 rad
  // The last second of the hold: estimate (-4 - i, 0.5 i, 1, 0, -i, 0.25 + i), truth (-5, 0.5 (i - 1), 0, 0.1, 0, 0).
  const Vector3 offsets[] = {Vector3(0.1, -0.2, 0), Vector3(0, -0.3, 0.1), Vector3(-0.1, -0.4, 0.2)};
  const double devs[] = {0.3, -0.1, 0.4};
  for (int i = 0; i < 3; ++i)
    rec.add(sample(2.75 + 0.25 * i, offsets[i], devs[i], 0.0, ref, wrench(-4 - i, 0.5 * i, 1, 0, -i, 0.25 + i),
                   wrench(-5, 0.5 * (i - 1), 0, 0.1, 0, 0)));
  rec.add(sample(3.75, Vector3(0, -0.1, 0), 0.0, 0.0, ref, outside, -outside));  // ramp down
  rec.add(sample(4.5, Vector3(2, 0, 0), 0.0, 1.2, ref, outside, -outside));      // after the pull
  rec.add(sample(5.0, Vector3::Zero(), 0.0, 0.0, ref, outside, -outside));
  EXPECT_EQ(rec.samples().size(), 11u);

  const ExperimentMetrics m = rec.compute(0.1);
  ASSERT_EQ(m.pulls.size(), 1u);
  const PullMetrics& p = m.pulls[0];
  EXPECT_TRUE(near(p.force_B_n, Vector3(-5, 0, 0), 0.0));
  EXPECT_EQ(p.yaw_torque_nm, 0.0);
  EXPECT_NEAR(p.peak_translation_m, 1.0, 1e-12);  // 2.0 m at 4.5 s is after the pull
  // mean offset (0, -0.3, 0.1): |.| = sqrt(0.1) = 0.316228. No applied force was recorded, so "along the pull" is
  // along the file's -x_b turned by the ACTUAL attitudes Rz(90 deg + dev): (sin dev, -cos dev, 0), averaged over
  // dev = 0.3, -0.1, 0.4 and normalised; the reference's (0, -1, 0) would give exactly 0.3.
  EXPECT_NEAR(p.end_hold_translation_m, 0.3162278, 1e-6);
  const double sx = std::sin(0.3) + std::sin(-0.1) + std::sin(0.4), cy = std::cos(0.3) + std::cos(0.1) + std::cos(0.4);
  EXPECT_NEAR(p.end_hold_along_pull_m, 0.3 * cy / std::hypot(sx, cy), 1e-12);
  EXPECT_GT(std::abs(p.end_hold_along_pull_m - 0.3), 1e-3);
  // per body axis: R^T (0.1, -0.2, 0) etc. with R = Rz(90 deg + dev); rotation vector (0, 0, dev)
  Vector3 disp = Vector3::Zero();
  for (int i = 0; i < 3; ++i) disp += yaw(ref + devs[i]).conjugate() * offsets[i];
  EXPECT_TRUE(near(p.end_hold_displacement_B.head<3>(), disp / 3.0, 1e-12));
  EXPECT_TRUE(near(p.end_hold_displacement_B.tail<3>(), Vector3(0, 0, 0.2), 1e-12));
  EXPECT_NEAR(p.peak_yaw_rad, 0.5, 1e-12);                 // 1.0 rad at 0 s is before the pull
  EXPECT_NEAR(p.end_hold_yaw_rad, 0.2, 1e-12);             // (0.3 - 0.1 + 0.4) / 3, signed
  EXPECT_NEAR(p.peak_attitude_rad, 0.7, 1e-12);            // 1.2 rad at 4.5 s is after the pull
  EXPECT_NEAR(p.end_hold_attitude_rad, 0.8 / 3.0, 1e-12);  // (0.3 + 0.1 + 0.4) / 3, unsigned
  EXPECT_TRUE(near(p.end_hold_estimate_B, wrench(-5, 0.5, 1, 0, -1, 1.25), 1e-12));
  EXPECT_TRUE(near(p.end_hold_truth_B, wrench(-5, 0, 0, 0.1, 0, 0), 1e-12));
  EXPECT_NEAR(m.max_position_error_m, 2.0, 1e-12);
  EXPECT_NEAR(m.max_attitude_error_rad, 1.2, 1e-12);
  EXPECT_EQ(m.samples, 11);
  // A run with pulls has no settled window.
  EXPECT_EQ(m.settled_position_error_m, 0.0);
  EXPECT_EQ(m.settled_attitude_error_rad, 0.0);
}

// Yaw pulls: the end-of-hold yaw carries the sign of the torque (positive = yielding), across the +-180 deg seam.
TEST(ExperimentMetrics, YawSignFollowsTheTorqueAndWraps) {
  ExperimentSpec spec;
  spec.pulls.push_back(pull(Vector3(0, 1.0 / 0.55, 0), 1.0, 0.0, 0.0, 1.0));    // hold [0, 1]
  spec.pulls.push_back(pull(Vector3(0, -1.0 / 0.55, 0), -1.0, 2.0, 0.0, 1.0));  // hold [2, 3]
  ExperimentRecorder rec(spec);
  const double ref = 179 * kDeg;  // 179 deg + 0.3 rad is past 180 deg
  rec.add(sample(0.25, Vector3::Zero(), 0.1, 0.0, ref));
  rec.add(sample(0.75, Vector3::Zero(), 0.3, 0.0, ref));
  rec.add(sample(2.25, Vector3::Zero(), -0.2, 0.0, ref));
  rec.add(sample(2.75, Vector3::Zero(), -0.4, 0.0, ref));
  const ExperimentMetrics m = rec.compute();
  ASSERT_EQ(m.pulls.size(), 2u);
  EXPECT_NEAR(m.pulls[0].end_hold_yaw_rad, 0.2, 1e-9);  // +1 N m, mean deviation +0.2
  EXPECT_NEAR(m.pulls[1].end_hold_yaw_rad, 0.3, 1e-9);  // -1 N m, mean deviation -0.3
  EXPECT_NEAR(m.pulls[0].peak_yaw_rad, 0.3, 1e-9);
  EXPECT_NEAR(m.pulls[1].peak_yaw_rad, 0.4, 1e-9);
  EXPECT_EQ(m.pulls[1].yaw_torque_nm, -1.0);
  EXPECT_TRUE(near(m.pulls[1].force_B_n, Vector3(0, -1.818182, 0), 1e-6));
}

TEST(ExperimentMetrics, SettledErrorsAndRmseWithoutPulls) {
  ExperimentRecorder rec(ExperimentSpec{});
  // estimate - truth per axis over 4 samples: fx (1, -1, 1, -1) -> 1; fy (3, 4, 0, 0) -> sqrt(25 / 4) = 2.5;
  // fz 0 -> 0; tx (2, 2, 2, 2) -> 2; ty (0, 0, 0, 6) -> 3; tz (1, 1, 1, 5) -> sqrt(28 / 4) = 2.645751.
  const Wrench truth = wrench(10, -5, 3, 0.5, 1, -2);
  const Wrench diff[] = {wrench(1, 3, 0, 2, 0, 1), wrench(-1, 4, 0, 2, 0, 1), wrench(1, 0, 0, 2, 0, 1),
                         wrench(-1, 0, 0, 2, 6, 5)};
  // |p - p_ref| 1.0, 0.5, 0.05, 0.04 and roll 0.6, 0.3, 0.02, 0.03 at t = 0, 1, 2, 3.
  const Vector3 offsets[] = {Vector3(0, 0, 1), Vector3(0.3, 0.4, 0), Vector3(0.03, 0.04, 0), Vector3(0, 0.04, 0)};
  const double rolls[] = {0.6, 0.3, 0.02, 0.03};
  for (int i = 0; i < 4; ++i) rec.add(sample(i, offsets[i], 0.0, rolls[i], 0.3, truth + diff[i], truth));
  const ExperimentMetrics m = rec.compute(1.5);  // settled window: t = 2, 3
  EXPECT_TRUE(m.pulls.empty());
  EXPECT_EQ(m.samples, 4);
  EXPECT_NEAR(m.settled_position_error_m, 0.05, 1e-12);
  EXPECT_NEAR(m.settled_attitude_error_rad, 0.03, 1e-12);
  EXPECT_NEAR(m.max_position_error_m, 1.0, 1e-12);
  EXPECT_NEAR(m.max_attitude_error_rad, 0.6, 1e-12);
  EXPECT_TRUE(near(m.estimate_rmse, wrench(1, 2.5, 0, 2, 3, 2.6457513), 1e-6));
  // A settle time after the last sample: nothing settled to measure.
  EXPECT_EQ(rec.compute(5.0).settled_position_error_m, 0.0);
  // No samples at all: zeros, not NaN.
  EXPECT_TRUE(near(ExperimentRecorder(ExperimentSpec{}).compute().estimate_rmse, Wrench::Zero(), 0.0));
}

// A rope turns the pull: "along the pull" follows the force as applied (ground_truth/disturbance, base_link,
// turned into the world by the actual attitude), and the estimate is expected to see truth + model error.
TEST(ExperimentMetrics, AlongTheAppliedForceAndTheExpectedEstimate) {
  ExperimentSpec spec;
  spec.measure_from_s = 2.0;
  spec.pulls.push_back(pull(Vector3(-5, 0, 0), 0.0, 2.0, 0.5, 2.0));  // last second of the hold: [3.5, 4.5]
  ExperimentRecorder rec(spec);
  // before the measured window: a huge estimate error that must not reach the RMSE
  ExperimentSample early = sample(1.0, Vector3::Zero(), 0.0, 0.0, 0.0, wrench(100, 0, 0, 0, 0, 0));
  rec.add(early);
  for (int i = 0; i < 3; ++i) {
    // applied 3 N along -x_b and 4 N along +y_b with the body yawed by 0.5 rad: world direction Rz(0.5) (-3, 4, 0) / 5
    ExperimentSample s = sample(3.5 + 0.5 * i, Vector3(-0.6, 0.8, 0.0), 0.5, 0.0);
    s.disturbance_B = wrench(-3, 4, 0, 0, 0, 2);
    s.external_truth_B = wrench(-3, 4, 0, 0, 0, 2.2);  // + drag on tz, say
    s.model_error_B = wrench(0, 0, -2.8, 0.1, 0, 0);
    s.estimate_B = s.external_truth_B + s.model_error_B + wrench(i - 1.0, 0, 0, 0, 0, 0);  // error -1, 0, 1 on fx
    rec.add(s);
  }
  const ExperimentMetrics m = rec.compute();
  const PullMetrics& p = m.pulls[0];
  const Vector3 dir_W = yaw(0.5) * Vector3(-0.6, 0.8, 0.0);
  EXPECT_NEAR(p.end_hold_along_pull_m, Vector3(-0.6, 0.8, 0.0).dot(dir_W), 1e-12);
  EXPECT_TRUE(near(p.end_hold_expected_estimate_B, wrench(-3, 4, -2.8, 0.1, 0, 2.2), 1e-12));
  EXPECT_TRUE(near(p.end_hold_disturbance_B, wrench(-3, 4, 0, 0, 0, 2), 1e-12));
  // RMSE over t >= 2 s against truth + model error: fx sqrt(2/3), the rest 0
  EXPECT_TRUE(near(m.estimate_rmse, wrench(std::sqrt(2.0 / 3.0), 0, 0, 0, 0, 0), 1e-12));
}

TEST(ExperimentMetrics, RotationVectorOfTheAttitudeError) {
  using omav_inspection::rotationVector_B;
  const Quaternion ref = yaw(0.7);
  const Quaternion q = ref * Quaternion(Eigen::AngleAxisd(0.4, Vector3(0, 0.6, 0.8)));
  EXPECT_TRUE(near(rotationVector_B(q, ref), 0.4 * Vector3(0, 0.6, 0.8), 1e-12));
  // -q is the same attitude; beyond pi the shorter way round
  EXPECT_TRUE(
      near(rotationVector_B(Quaternion(-q.w(), -q.x(), -q.y(), -q.z()), ref), 0.4 * Vector3(0, 0.6, 0.8), 1e-12));
  EXPECT_TRUE(near(rotationVector_B(ref * roll(1.5 * M_PI), ref), Vector3(-0.5 * M_PI, 0, 0), 1e-9));
}

TEST(ExperimentMetrics, RefusesAPullWithoutSamplesInTheLastSecondOfItsHold) {
  ExperimentSpec spec;
  spec.pulls.push_back(pull(Vector3(-5, 0, 0), 0.0, 1.0, 0.5, 2.0));  // last second of the hold: [2.5, 3.5]
  ExperimentRecorder rec(spec);
  for (double t : {0.0, 1.0, 2.0, 4.0}) rec.add(sample(t, Vector3::Zero(), 0.0, 0.0));
  const std::string msg = refusal([&] { rec.compute(); });
  EXPECT_NE(msg.find("no samples in the last second of the hold ending at t = 3.5"), std::string::npos) << msg;
  rec.add(sample(3.0, Vector3(-0.1, 0, 0), 0.0, 0.0));  // one sample in it is enough
  EXPECT_EQ(refusal([&] { rec.compute(); }), "");
}

TEST(ExperimentMetrics, CsvHeaderAndRowReadBackByName) {
  char name[] = "/tmp/omav_test_metrics_XXXXXX";
  ASSERT_NE(mkdtemp(name), nullptr);
  const std::string dir = name, path = dir + "/run.csv";
  ExperimentRecorder rec(ExperimentSpec{});
  ExperimentSample s;
  s.t = 1.25;
  s.position_W = Vector3(1.5, -2, 3);
  s.q_WB = Quaternion(0.7, 0.1, -0.5, 0.5);  // unit: 0.49 + 0.01 + 0.25 + 0.25
  s.reference_position_W = Vector3(0.25, 0.5, 1);
  s.reference_q_WB = Quaternion(0.1, 0.7, 0.5, -0.5);
  s.estimate_B = wrench(0.5, 1, 1.5, 2, 2.5, 3);
  s.external_truth_B = wrench(-7, -8, -9, -10, -11, -12);
  s.model_error_B = wrench(0.1, 0.2, 0.3, 0.4, 0.5, 0.6);
  s.disturbance_B = wrench(-1, -2, -3, -4, -5, -6);
  s.setpoint_position_W = Vector3(0.125, 0.375, 0.875);
  s.setpoint_q_WB = Quaternion(0.5, 0.5, 0.5, -0.5);
  rec.add(s);
  s.t = 1.5;
  s.setpoint_position_W = ExperimentSample().setpoint_position_W;
  s.setpoint_q_WB = ExperimentSample().setpoint_q_WB;
  rec.add(s);
  rec.writeCsv(path);

  std::ifstream f(path);
  std::vector<std::vector<std::string>> lines;
  for (std::string line; std::getline(f, line);) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    lines.push_back(cells);
  }
  std::filesystem::remove_all(dir);
  ASSERT_EQ(lines.size(), 3u);  // header and two samples
  // The columns of config/experiments/README.md.
  const std::vector<std::string> header = {
      "t",      "x",      "y",      "z",       "qw",      "qx",      "qy",      "qz",      "x_ref",   "y_ref",
      "z_ref",  "qw_ref", "qx_ref", "qy_ref",  "qz_ref",  "est_fx",  "est_fy",  "est_fz",  "est_tx",  "est_ty",
      "est_tz", "gt_fx",  "gt_fy",  "gt_fz",   "gt_tx",   "gt_ty",   "gt_tz",   "me_fx",   "me_fy",   "me_fz",
      "me_tx",  "me_ty",  "me_tz",  "pull_fx", "pull_fy", "pull_fz", "pull_tx", "pull_ty", "pull_tz", "x_sp",
      "y_sp",   "z_sp",   "qw_sp",  "qx_sp",   "qy_sp",   "qz_sp"};
  ASSERT_EQ(lines[0], header);
  ASSERT_EQ(lines[1].size(), header.size());
  std::map<std::string, double> row;
  for (std::size_t i = 0; i < header.size(); ++i) row[header[i]] = std::stod(lines[1][i]);
  const std::map<std::string, double> expected = {
      {"t", 1.25},     {"x", 1.5},      {"y", -2},        {"z", 3},        {"qw", 0.7},     {"qx", 0.1},
      {"qy", -0.5},    {"qz", 0.5},     {"x_ref", 0.25},  {"y_ref", 0.5},  {"z_ref", 1},    {"qw_ref", 0.1},
      {"qx_ref", 0.7}, {"qy_ref", 0.5}, {"qz_ref", -0.5}, {"est_fx", 0.5}, {"est_fy", 1},   {"est_fz", 1.5},
      {"est_tx", 2},   {"est_ty", 2.5}, {"est_tz", 3},    {"gt_fx", -7},   {"gt_fy", -8},   {"gt_fz", -9},
      {"gt_tx", -10},  {"gt_ty", -11},  {"gt_tz", -12},   {"me_fx", 0.1},  {"me_fy", 0.2},  {"me_fz", 0.3},
      {"me_tx", 0.4},  {"me_ty", 0.5},  {"me_tz", 0.6},   {"pull_fx", -1}, {"pull_fy", -2}, {"pull_fz", -3},
      {"pull_tx", -4}, {"pull_ty", -5}, {"pull_tz", -6},  {"x_sp", 0.125}, {"y_sp", 0.375}, {"z_sp", 0.875},
      {"qw_sp", 0.5},  {"qx_sp", 0.5},  {"qy_sp", 0.5},   {"qz_sp", -0.5}};
  for (const auto& [column, value] : expected) EXPECT_NEAR(row.at(column), value, 1e-9) << column;
  EXPECT_NEAR(std::stod(lines[2][0]), 1.5, 1e-12);
  // The second sample has no set point (the controller commanded nothing): NaN, as the CSV's readers expect.
  for (std::size_t i = header.size() - 7; i < header.size(); ++i) EXPECT_EQ(lines[2][i], "nan") << header[i];
  EXPECT_THROW(rec.writeCsv("/nonexistent_dir_omav/run.csv"), std::runtime_error);
}

// rotor_failure metrics (issue 16) on hand-made samples at 250 Hz: the vehicle holds still until the failure at
// 2 s (2 mm off in x over its last 0.5 s), then sags 1 cm and rolls 0.05 rad for 0.1 s, back by the window's end;
// the estimate is 1.2 N off for
// 0.2 s (above the 1 N "large" for 0.2 s), and the model error changes by 0.9 N.
TEST(ExperimentMetrics, RotorFailureFromThePoseAtTheFailure) {
  ExperimentSpec spec;
  spec.name = "rotor_out";
  spec.duration_s = 6.0;
  spec.rotor_failure.rotor = 2;
  spec.rotor_failure.at_s = 2.0;
  spec.rotor_failure.declared_at_s = 2.05;
  spec.rotor_failure.window_s = 1.0;
  spec.rotor_failure.large_force_n = 1.0;
  ExperimentRecorder rec(spec);
  for (int k = 0; k <= 1500; ++k) {
    const double t = k * 0.004;
    const bool sag = t > 2.1 && t <= 2.2;
    ExperimentSample s = sample(t, Vector3(0, 0, sag ? -0.01 : 0.0), 0.0, sag ? 0.05 : 0.0);
    if (t <= 2.0 && t > 1.5) s.position_W.x() += 0.002;  // the run's own motion before
    if (t > 2.0) s.model_error_B = wrench(0, 0, -0.9, 0, 0, 0);
    s.estimate_B = s.model_error_B;
    if (t > 2.3 && t <= 2.5) s.estimate_B[2] -= 1.2;
    rec.add(s);
  }
  const auto f = rec.compute().rotor_failure;
  ASSERT_TRUE(f.present);
  // from the pose at 2.0 s, itself 2 mm along x: the sag is hypot(10, 2) mm away, the window's end 2 mm
  EXPECT_NEAR(f.peak_translation_m, std::hypot(0.01, 0.002), 1e-12);
  EXPECT_NEAR(f.peak_attitude_rad, 0.05, 1e-9);
  EXPECT_NEAR(f.end_translation_m, 0.002, 1e-12);
  EXPECT_NEAR(f.before_peak_translation_m, 0.002, 1e-12);
  EXPECT_NEAR(f.peak_estimate_error_n, 1.2, 1e-9);
  EXPECT_NEAR(f.estimate_error_above_s, 0.2, 0.004 + 1e-9);
  EXPECT_NEAR(f.model_error_change_n, 0.9, 1e-12);
  // no block: nothing
  spec.rotor_failure.rotor = -1;
  EXPECT_FALSE(ExperimentRecorder(spec).compute().rotor_failure.present);
}
