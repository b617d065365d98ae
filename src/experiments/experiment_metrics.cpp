// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/experiments/experiment_metrics.h"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <stdexcept>

namespace omav_inspection {
namespace {

double yawOf(const Quaternion& q) {
  const Matrix3 R = q.toRotationMatrix();
  return std::atan2(R(1, 0), R(0, 0));
}

}  // namespace

double yawDeviation(const Quaternion& q, const Quaternion& q_ref) {
  return std::remainder(yawOf(q) - yawOf(q_ref), 2.0 * M_PI);
}

double attitudeDeviation(const Quaternion& q, const Quaternion& q_ref) { return q_ref.angularDistance(q); }

Vector3 rotationVector_B(const Quaternion& q, const Quaternion& q_ref) {
  Quaternion e = q_ref.conjugate() * q;
  if (e.w() < 0.0) e.coeffs() = -e.coeffs();  // the shorter way round
  const Eigen::AngleAxisd aa(e.normalized());
  return aa.angle() * aa.axis();
}

ExperimentRecorder::ExperimentRecorder(const ExperimentSpec& spec, std::size_t expected_samples) : spec_(spec) {
  samples_.reserve(expected_samples);
}

void ExperimentRecorder::add(const ExperimentSample& s) { samples_.push_back(s); }

PullMetrics ExperimentRecorder::pullMetrics(const PullSpec& pull) const {
  PullMetrics m;
  m.force_B_n = pull.force_B_n;
  m.yaw_torque_nm = pull.yaw_torque_nm;
  const double sign_yaw = pull.yaw_torque_nm >= 0.0 ? 1.0 : -1.0;
  Vector3 mean_offset = Vector3::Zero();
  double mean_yaw = 0.0, mean_att = 0.0;
  Wrench mean_est = Wrench::Zero(), mean_truth = Wrench::Zero(), mean_expected = Wrench::Zero();
  Wrench mean_dist = Wrench::Zero();
  Vector6 mean_disp = Vector6::Zero();
  int n = 0;
  Vector3 applied_W = Vector3::Zero(), file_dir_W = Vector3::Zero();
  for (const auto& s : samples_) {
    if (s.t < pull.start_s || s.t > pull.end_s()) continue;
    const Vector3 offset = s.position_W - s.reference_position_W;
    const double yaw = yawDeviation(s.q_WB, s.reference_q_WB);
    const double att = attitudeDeviation(s.q_WB, s.reference_q_WB);
    m.peak_translation_m = std::max(m.peak_translation_m, offset.norm());
    m.peak_yaw_rad = std::max(m.peak_yaw_rad, std::abs(yaw));
    m.peak_attitude_rad = std::max(m.peak_attitude_rad, att);
    if (s.t >= pull.holdEnd_s() - 1.0 && s.t <= pull.holdEnd_s()) {
      mean_offset += offset;
      mean_yaw += sign_yaw * yaw;
      mean_att += att;
      mean_est += s.estimate_B;
      mean_truth += s.external_truth_B;
      mean_expected += s.expectedEstimate_B();
      mean_dist += s.disturbance_B;
      mean_disp.head<3>() += s.q_WB.conjugate() * offset;
      mean_disp.tail<3>() += rotationVector_B(s.q_WB, s.reference_q_WB);
      applied_W += s.q_WB * s.disturbance_B.head<3>();
      file_dir_W += s.q_WB * pull.force_B_n.normalized();
      ++n;
    }
  }
  if (n == 0)
    throw std::invalid_argument("experiment metrics: no samples in the last second of the hold ending at t = " +
                                std::to_string(pull.holdEnd_s()) + " s (" + std::to_string(samples_.size()) +
                                " samples up to t = " + std::to_string(samples_.empty() ? 0.0 : samples_.back().t) +
                                " s)");
  mean_offset /= n;
  const Vector3 pull_dir_W = applied_W.norm() > 1e-9 ? applied_W.normalized() : file_dir_W.normalized();
  m.end_hold_translation_m = mean_offset.norm();
  m.end_hold_along_pull_m = mean_offset.dot(pull_dir_W);
  m.end_hold_displacement_B = mean_disp / n;
  m.end_hold_expected_estimate_B = mean_expected / n;
  m.end_hold_disturbance_B = mean_dist / n;
  m.end_hold_yaw_rad = mean_yaw / n;
  m.end_hold_attitude_rad = mean_att / n;
  m.end_hold_estimate_B = mean_est / n;
  m.end_hold_truth_B = mean_truth / n;
  return m;
}

RotorFailureMetrics ExperimentRecorder::rotorFailureMetrics() const {
  RotorFailureMetrics m;
  const ExperimentSpec::RotorFailure& f = spec_.rotor_failure;
  if (f.rotor < 0) return m;
  // the pose at the failure: the last sample at or before it
  const ExperimentSample* at = nullptr;
  for (const auto& s : samples_)
    if (s.t <= f.at_s) at = &s;
  if (at == nullptr) return m;
  m.present = true;
  const double end_s = f.at_s + f.window_s;
  Vector3 end_sum = Vector3::Zero();
  int end_n = 0;
  double previous_t = at->t;
  const ExperimentSample* last = at;  // the window's last sample
  for (const auto& s : samples_) {
    const double dt = s.t - previous_t;
    previous_t = s.t;
    if (s.t < f.at_s - f.window_s || s.t > end_s) continue;
    last = &s;
    const double translation = (s.position_W - at->position_W).norm();
    const double attitude = attitudeDeviation(s.q_WB, at->q_WB);
    const double error = (s.estimate_B - s.expectedEstimate_B()).head<3>().norm();
    if (s.t <= f.at_s) {
      m.before_peak_translation_m = std::max(m.before_peak_translation_m, translation);
      m.before_peak_attitude_rad = std::max(m.before_peak_attitude_rad, attitude);
      m.before_peak_estimate_error_n = std::max(m.before_peak_estimate_error_n, error);
      continue;
    }
    m.peak_translation_m = std::max(m.peak_translation_m, translation);
    m.peak_attitude_rad = std::max(m.peak_attitude_rad, attitude);
    m.peak_estimate_error_n = std::max(m.peak_estimate_error_n, error);
    if (error > f.large_force_n) m.estimate_error_above_s += dt;
    if (s.t >= end_s - 0.5) {
      end_sum += s.position_W - at->position_W;
      ++end_n;
    }
  }
  if (end_n > 0) m.end_translation_m = (end_sum / end_n).norm();
  m.model_error_change_n = (last->model_error_B - at->model_error_B).head<3>().norm();
  return m;
}

ExperimentMetrics ExperimentRecorder::compute(double settle_s) const {
  ExperimentMetrics out;
  out.samples = static_cast<int>(samples_.size());
  for (const auto& pull : spec_.pulls) out.pulls.push_back(pullMetrics(pull));
  out.rotor_failure = rotorFailureMetrics();
  const double quiet_from = spec_.pulls.empty() ? settle_s : 1e300;
  Wrench sq = Wrench::Zero();
  int measured = 0;
  for (const auto& s : samples_) {
    if (s.t < spec_.measure_from_s) continue;  // the take-off: the hold pose is not the reference yet
    const double pos = (s.position_W - s.reference_position_W).norm();
    const double att = attitudeDeviation(s.q_WB, s.reference_q_WB);
    out.max_position_error_m = std::max(out.max_position_error_m, pos);
    out.max_attitude_error_rad = std::max(out.max_attitude_error_rad, att);
    if (s.t >= quiet_from) {
      out.settled_position_error_m = std::max(out.settled_position_error_m, pos);
      out.settled_attitude_error_rad = std::max(out.settled_attitude_error_rad, att);
    }
    sq += (s.estimate_B - s.expectedEstimate_B()).cwiseAbs2();
    ++measured;
  }
  if (measured > 0) out.estimate_rmse = (sq / static_cast<double>(measured)).cwiseSqrt();
  return out;
}

void ExperimentRecorder::writeCsv(const std::string& path) const {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write " + path);
  f << "t,x,y,z,qw,qx,qy,qz,x_ref,y_ref,z_ref,qw_ref,qx_ref,qy_ref,qz_ref,"
       "est_fx,est_fy,est_fz,est_tx,est_ty,est_tz,gt_fx,gt_fy,gt_fz,gt_tx,gt_ty,gt_tz,"
       "me_fx,me_fy,me_fz,me_tx,me_ty,me_tz,pull_fx,pull_fy,pull_fz,pull_tx,pull_ty,pull_tz,"
       "x_sp,y_sp,z_sp,qw_sp,qx_sp,qy_sp,qz_sp\n";
  f << std::setprecision(9);
  for (const auto& s : samples_) {
    f << s.t << ',' << s.position_W.x() << ',' << s.position_W.y() << ',' << s.position_W.z() << ',' << s.q_WB.w()
      << ',' << s.q_WB.x() << ',' << s.q_WB.y() << ',' << s.q_WB.z() << ',' << s.reference_position_W.x() << ','
      << s.reference_position_W.y() << ',' << s.reference_position_W.z() << ',' << s.reference_q_WB.w() << ','
      << s.reference_q_WB.x() << ',' << s.reference_q_WB.y() << ',' << s.reference_q_WB.z();
    for (int i = 0; i < 6; ++i) f << ',' << s.estimate_B[i];
    for (int i = 0; i < 6; ++i) f << ',' << s.external_truth_B[i];
    for (int i = 0; i < 6; ++i) f << ',' << s.model_error_B[i];
    for (int i = 0; i < 6; ++i) f << ',' << s.disturbance_B[i];
    f << ',' << s.setpoint_position_W.x() << ',' << s.setpoint_position_W.y() << ',' << s.setpoint_position_W.z() << ','
      << s.setpoint_q_WB.w() << ',' << s.setpoint_q_WB.x() << ',' << s.setpoint_q_WB.y() << ',' << s.setpoint_q_WB.z();
    f << '\n';
  }
}

}  // namespace omav_inspection
