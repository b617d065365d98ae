// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/control/setpoint_shaper.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "omav_inspection/common/yaml_reader.h"

namespace omav_inspection {
namespace {

constexpr int kChecks = 64;                        // samples per segment on which the limits are verified
constexpr int kMaxLengthenings = 80;               // x 1.1 each: up to ~2000 x the first guess
constexpr double kPeakSpeed = 1.875;               // max of ds/du of s(u) = 10u^3 - 15u^4 + 6u^5
constexpr double kPeakAccel = 5.7735026918962576;  // max of d2s/du2 (10 / sqrt(3))

// Minimum-jerk profile s(u), u in [0, 1], and its first two derivatives in u.
void minimumJerk(double u, double* s, double* ds, double* dds) {
  const double u2 = u * u, u3 = u2 * u;
  *s = u3 * (10.0 - 15.0 * u + 6.0 * u2);
  *ds = u2 * (30.0 - 60.0 * u + 30.0 * u2);
  *dds = u * (60.0 - 180.0 * u + 120.0 * u2);
}

}  // namespace

void SetpointShaperParams::validate() const {
  auto bad = [](const char* field, double value, const char* rule) {
    std::ostringstream s;
    s << "setpoint_shaping." << field << " = " << value << " " << rule;
    throw std::invalid_argument(s.str());
  };
  const double values[] = {max_speed_m_s, max_acceleration_m_s2, max_rotation_rate_rad_s};
  const char* names[] = {"max_speed_m_s", "max_acceleration_m_s2", "max_rotation_rate_rad_s"};
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(values[i]) || values[i] < 0.0) bad(names[i], values[i], "must be finite and >= 0");
  if (!enabled()) {
    for (int i = 1; i < 3; ++i)
      if (values[i] != 0.0) bad(names[i], values[i], "must be 0 when max_speed_m_s = 0 (shaping disabled)");
    return;
  }
  for (int i = 1; i < 3; ++i)
    if (!(values[i] > 0.0)) bad(names[i], values[i], "must be > 0 when shaping is enabled");
  if (max_speed_m_s > 5.0) bad(names[0], max_speed_m_s, "must be <= 5 m/s (an inspection vehicle near structures)");
  if (max_acceleration_m_s2 > 5.0) bad(names[1], max_acceleration_m_s2, "must be <= 5 m/s^2");
  if (max_rotation_rate_rad_s > 3.0) bad(names[2], max_rotation_rate_rad_s, "must be <= 3 rad/s");
}

SetpointShaperParams setpointShaperParamsFromYaml(const YAML::Node& root, const std::string& source) {
  YamlReader y(root, "controller config", source);
  SetpointShaperParams p;
  p.max_speed_m_s = y.number("setpoint_shaping.max_speed_m_s");
  p.max_acceleration_m_s2 = y.number("setpoint_shaping.max_acceleration_m_s2");
  p.max_rotation_rate_rad_s = y.number("setpoint_shaping.max_rotation_rate_rad_s");
  y.throwIfProblems();
  try {
    p.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(y.context() + ": " + e.what());
  }
  return p;
}

SetpointShaper::SetpointShaper(const SetpointShaperParams& params) : params_(params) { params_.validate(); }

void SetpointShaper::reset(const Vector3& p_W, const Quaternion& q_WB, double t_s) {
  initialized_ = true;
  t0_s_ = last_set_s_ = t_s;
  duration_s_ = 0.0;
  c_.setZero();
  c_.col(0) = p_W;
  target_p_W_ = p_W;
  q_start_ = q_target_ = q_WB.normalized();
  rotation_angle_rad_ = 0.0;
}

void SetpointShaper::fitPosition(const Vector3& p0, const Vector3& v0, const Vector3& a0, const Vector3& p1, double T) {
  // quintic from (p0, v0, a0) at 0 to (p1, 0, 0) at T
  const Vector3 d = p1 - p0;
  const double T2 = T * T, T3 = T2 * T;
  c_.col(0) = p0;
  c_.col(1) = v0;
  c_.col(2) = 0.5 * a0;
  c_.col(3) = (20.0 * d - 12.0 * v0 * T - 3.0 * a0 * T2) / (2.0 * T3);
  c_.col(4) = (-30.0 * d + 16.0 * v0 * T + 3.0 * a0 * T2) / (2.0 * T3 * T);
  c_.col(5) = (12.0 * d - 6.0 * v0 * T - a0 * T2) / (2.0 * T3 * T2);
}

void SetpointShaper::samplePosition(double tau, Vector3* p, Vector3* v, Vector3* a) const {
  const double t2 = tau * tau, t3 = t2 * tau, t4 = t3 * tau, t5 = t4 * tau;
  *p = c_.col(0) + c_.col(1) * tau + c_.col(2) * t2 + c_.col(3) * t3 + c_.col(4) * t4 + c_.col(5) * t5;
  *v = c_.col(1) + 2.0 * c_.col(2) * tau + 3.0 * c_.col(3) * t2 + 4.0 * c_.col(4) * t3 + 5.0 * c_.col(5) * t4;
  *a = 2.0 * c_.col(2) + 6.0 * c_.col(3) * tau + 12.0 * c_.col(4) * t2 + 20.0 * c_.col(5) * t3;
}

void SetpointShaper::setTarget(const Vector3& p_W, const Quaternion& q_WB, double t_s) {
  if (!initialized_) {
    reset(p_W, q_WB, t_s);
    return;
  }
  t_s = std::max(t_s, last_set_s_);
  last_set_s_ = t_s;
  const ControlReference now = sample(t_s);
  const Quaternion q_goal = q_WB.normalized();
  target_p_W_ = p_W;
  q_start_ = now.q_WB;
  q_target_ = q_goal;
  const Eigen::AngleAxisd turn(q_goal * q_start_.conjugate());
  rotation_angle_rad_ = turn.angle();
  rotation_axis_W_ = turn.axis();
  if (rotation_angle_rad_ > M_PI) {  // the shorter way round
    rotation_angle_rad_ = 2.0 * M_PI - rotation_angle_rad_;
    rotation_axis_W_ = -rotation_axis_W_;
  }
  t0_s_ = t_s;
  const double d = (p_W - now.p_W).norm();
  if (!params_.enabled()) {  // a step
    duration_s_ = 0.0;
    c_.setZero();
    c_.col(0) = p_W;
    q_start_ = q_goal;
    rotation_angle_rad_ = 0.0;
    return;
  }
  if (d < 1e-9 && now.v_W.norm() < 1e-9 && now.a_W.norm() < 1e-9 && rotation_angle_rad_ < 1e-9) {
    duration_s_ = 0.0;
    c_.setZero();
    c_.col(0) = p_W;
    return;
  }
  // First guess from the rest-to-rest peaks, then lengthen until the segment itself keeps every limit.
  double T =
      std::max({kPeakSpeed * d / params_.max_speed_m_s, std::sqrt(kPeakAccel * d / params_.max_acceleration_m_s2),
                kPeakSpeed * rotation_angle_rad_ / params_.max_rotation_rate_rad_s,
                2.0 * now.v_W.norm() / params_.max_acceleration_m_s2, 0.05});
  for (int k = 0; k < kMaxLengthenings; ++k) {
    fitPosition(now.p_W, now.v_W, now.a_W, p_W, T);
    double v_peak = 0.0, a_peak = 0.0;
    for (int i = 0; i <= kChecks; ++i) {
      Vector3 p, v, a;
      samplePosition(T * i / kChecks, &p, &v, &a);
      v_peak = std::max(v_peak, v.norm());
      a_peak = std::max(a_peak, a.norm());
    }
    const double w_peak = kPeakSpeed * rotation_angle_rad_ / T;
    // a start faster than the limit can only slow down: accept a peak no higher than the start
    const double v_bound = std::max(params_.max_speed_m_s, now.v_W.norm()) * 1.0001;
    const double a_bound = std::max(params_.max_acceleration_m_s2, now.a_W.norm()) * 1.0001;
    if (v_peak <= v_bound && a_peak <= a_bound && w_peak <= params_.max_rotation_rate_rad_s * 1.0001) break;
    T *= 1.1;
  }
  duration_s_ = T;
}

ControlReference SetpointShaper::sample(double t_s) const {
  ControlReference r;
  if (!initialized_) return r;
  const double tau = std::clamp(t_s - t0_s_, 0.0, duration_s_);
  if (duration_s_ <= 0.0 || t_s - t0_s_ >= duration_s_) {
    r.p_W = target_p_W_;
    r.q_WB = q_target_;
    return r;
  }
  samplePosition(tau, &r.p_W, &r.v_W, &r.a_W);
  double s, ds, dds;
  minimumJerk(tau / duration_s_, &s, &ds, &dds);
  const double angle = s * rotation_angle_rad_;
  r.q_WB = (Quaternion(Eigen::AngleAxisd(angle, rotation_axis_W_)) * q_start_).normalized();
  r.omega_W = rotation_axis_W_ * rotation_angle_rad_ * ds / duration_s_;
  r.alpha_W = rotation_axis_W_ * rotation_angle_rad_ * dds / (duration_s_ * duration_s_);
  return r;
}

}  // namespace omav_inspection
