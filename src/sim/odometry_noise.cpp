// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/sim/odometry_noise.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "omav_inspection/common/refusals.h"

namespace omav_inspection {
namespace {

void requireStd(Refusals& r, const std::string& field, double value) {
  if (!std::isfinite(value) || value < 0.0 || value > 1.0) r.refuse(field, value, "must be in [0, 1]");
}

void requireTimeConstant(Refusals& r, const std::string& field, double value) {
  if (!std::isfinite(value) || value < 0.01) r.refuse(field, value, "must be >= 0.01 s");
}

// exp of a rotation vector as a quaternion
Quaternion expQ(const Vector3& v) {
  const double angle = v.norm();
  if (angle < 1e-12) return Quaternion(1.0, 0.5 * v.x(), 0.5 * v.y(), 0.5 * v.z()).normalized();
  return Quaternion(Eigen::AngleAxisd(angle, v / angle));
}

}  // namespace

void OdometryNoiseParams::validate() const {
  Refusals r("odometry noise");
  for (const auto& [field, latency] :
       {std::pair<const char*, double>{"odometry.external.latency_s", external_latency_s},
        std::pair<const char*, double>{"odometry.onboard.latency_s", onboard_latency_s}})
    if (!std::isfinite(latency) || latency < 0.0 || latency > 0.1)
      r.refuse(field, latency, "must be in [0, 0.1] s (a sample older than 0.1 s is stale for the stack)");
  requireStd(r, "odometry.external.position_std_m", external_position_std_m);
  requireStd(r, "odometry.external.attitude_std_rad", external_attitude_std_rad);
  requireStd(r, "odometry.external.velocity_std_m_s", external_velocity_std_m_s);
  requireStd(r, "odometry.external.omega_std_rad_s", external_omega_std_rad_s);
  for (int i = 0; i < 3; ++i)
    requireStd(r, "odometry.onboard.position_drift_std_m[" + std::to_string(i) + "]", onboard_position_drift_std_m[i]);
  requireTimeConstant(r, "odometry.onboard.position_drift_time_constant_s", onboard_position_drift_time_constant_s);
  requireStd(r, "odometry.onboard.position_white_std_m", onboard_position_white_std_m);
  requireStd(r, "odometry.onboard.yaw_drift_std_rad", onboard_yaw_drift_std_rad);
  requireStd(r, "odometry.onboard.roll_pitch_drift_std_rad", onboard_roll_pitch_drift_std_rad);
  requireTimeConstant(r, "odometry.onboard.attitude_drift_time_constant_s", onboard_attitude_drift_time_constant_s);
  requireStd(r, "odometry.onboard.attitude_white_std_rad", onboard_attitude_white_std_rad);
  for (int i = 0; i < 2; ++i) {
    const double b = onboard_roll_pitch_bias_rad[i];
    if (!std::isfinite(b) || b < 0.0 || b > 0.3)
      r.refuse("odometry.onboard.roll_pitch_bias_rad[" + std::to_string(i) + "]", b, "magnitude must be in [0, 0.3]");
  }
  requireStd(r, "odometry.onboard.velocity_white_std_m_s", onboard_velocity_white_std_m_s);
  requireStd(r, "odometry.onboard.omega_white_std_rad_s", onboard_omega_white_std_rad_s);
  r.throwIfAny();
}

OdometryNoise::OdometryNoise(const OdometryNoiseParams& params, std::uint64_t seed) : params_(params) {
  params_.validate();
  reset(seed);
}

Vector3 OdometryNoise::gauss3(double std) {
  const double x = normal_(rng_), y = normal_(rng_), z = normal_(rng_);
  return std * Vector3(x, y, z);
}

void OdometryNoise::reset(std::uint64_t seed) {
  rng_.seed(seed);
  normal_.reset();
  const OdometryNoiseParams& p = params_;
  // Second-order Gauss-Markov drift x fed by an OU stage y (same time constant): stationary var(x) = var(y) / 2;
  // start both from a joint draw consistent with that: y ~ N(0, 2 s^2), x = y/2 + N(0, s^2/2).
  const Vector3 att_std(p.onboard_roll_pitch_drift_std_rad, p.onboard_roll_pitch_drift_std_rad,
                        p.onboard_yaw_drift_std_rad);
  for (int i = 0; i < 3; ++i) {
    pos_y_[i] = std::sqrt(2.0) * p.onboard_position_drift_std_m[i] * normal_(rng_);
    pos_x_[i] = 0.5 * pos_y_[i] + std::sqrt(0.5) * p.onboard_position_drift_std_m[i] * normal_(rng_);
    att_y_[i] = std::sqrt(2.0) * att_std[i] * normal_(rng_);
    att_x_[i] = 0.5 * att_y_[i] + std::sqrt(0.5) * att_std[i] * normal_(rng_);
  }
  std::uniform_int_distribution<int> coin(0, 1);
  bias_B_.x() = (coin(rng_) ? 1.0 : -1.0) * p.onboard_roll_pitch_bias_rad.x();
  bias_B_.y() = (coin(rng_) ? 1.0 : -1.0) * p.onboard_roll_pitch_bias_rad.y();
  bias_B_.z() = 0.0;
  if (p.mode == EstimationMode::kExternal) {
    pos_y_.setZero();
    pos_x_.setZero();
    att_y_.setZero();
    att_x_.setZero();
    bias_B_.setZero();
  }
}

// One step of the drift: y is OU (exact), x low-passes y with the same time constant; rate = dx/dt.
void OdometryNoise::advance(Vector3& y, Vector3& x, const Vector3& std_x, double tau_s, double dt_s, Vector3& rate,
                            std::mt19937_64& rng, std::normal_distribution<double>& n) {
  const double a = std::exp(-dt_s / tau_s);
  rate = (y - x) / tau_s;
  const Vector3 x_next = a * x + (1.0 - a) * y;
  const double drive = std::sqrt(2.0 * (1.0 - a * a));  // y's stationary std is sqrt(2) std_x
  for (int i = 0; i < 3; ++i) y[i] = a * y[i] + drive * std_x[i] * n(rng);
  x = x_next;
}

OdometrySample OdometryNoise::apply(const OdometrySample& truth, double dt_s) {
  const OdometryNoiseParams& p = params_;
  OdometrySample out = truth;
  const Matrix3 R_WB = truth.q_WB.toRotationMatrix();
  const Vector3 v_W = R_WB * truth.velocity_B;
  if (p.mode == EstimationMode::kExternal) {
    const Vector3 delta_B = gauss3(p.external_attitude_std_rad);
    out.position_W = truth.position_W + gauss3(p.external_position_std_m);
    out.q_WB = (truth.q_WB * expQ(delta_B)).normalized();
    out.velocity_B = out.q_WB.toRotationMatrix().transpose() * v_W + gauss3(p.external_velocity_std_m_s);
    out.omega_B = truth.omega_B + gauss3(p.external_omega_std_rad_s);
    return out;
  }
  Vector3 pos_rate_W, att_rate_B;
  advance(pos_y_, pos_x_, p.onboard_position_drift_std_m, p.onboard_position_drift_time_constant_s, dt_s, pos_rate_W,
          rng_, normal_);
  const Vector3 att_std(p.onboard_roll_pitch_drift_std_rad, p.onboard_roll_pitch_drift_std_rad,
                        p.onboard_yaw_drift_std_rad);
  advance(att_y_, att_x_, att_std, p.onboard_attitude_drift_time_constant_s, dt_s, att_rate_B, rng_, normal_);
  const Vector3 delta_B = bias_B_ + att_x_ + gauss3(p.onboard_attitude_white_std_rad);
  out.position_W = truth.position_W + pos_x_ + gauss3(p.onboard_position_white_std_m);
  out.q_WB = (truth.q_WB * expQ(delta_B)).normalized();
  out.velocity_B =
      out.q_WB.toRotationMatrix().transpose() * (v_W + pos_rate_W) + gauss3(p.onboard_velocity_white_std_m_s);
  out.omega_B = truth.omega_B + att_rate_B + gauss3(p.onboard_omega_white_std_rad_s);
  return out;
}

}  // namespace omav_inspection
