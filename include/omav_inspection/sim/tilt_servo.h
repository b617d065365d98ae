// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "omav_inspection/common/types.h"

namespace omav_inspection {

struct TiltServoParams {
  double dt_s = 0.0005;         // [s] update period (the plant's physics step)
  double rate_max_rad_s = 3.0;  // [rad/s] slew-rate limit, > 0
  double bandwidth_hz = 0.0;    // [Hz] natural frequency f_n of the position loop; 0 = pure rate limit
  double damping_ratio = 1.0;   // [-] zeta of the position loop (used when bandwidth_hz > 0)
  double deadband_rad = 0.0;    // [rad] half-width: errors up to this drive nothing
  double min_rad = -1e9;        // [rad] travel limits
  double max_rad = 1e9;         // [rad]
};

// The position-controlled tilt servos of the six groups. Per group, with the error e = cmd - theta and the
// deadband db: e_eff = 0 if |e| <= db, else e - sign(e) db, and
//   theta'' = w_n^2 e_eff - 2 zeta w_n theta',   w_n = 2 pi bandwidth_hz,
// integrated exactly over each step for the step's e_eff (zero-order hold: the linear system's matrix
// exponential, precomputed; unconditionally stable, exact for a constant command); then |theta'| and the
// step's |delta theta| are limited to rate_max (and rate_max dt), and theta to the travel (the rate is zeroed
// when it pushes into a limit). bandwidth_hz = 0 is the pure rate limit: theta moves toward cmd -/+ db by at
// most rate_max dt per step. No allocation in step().
class TiltServos {
 public:
  TiltServos() : TiltServos(TiltServoParams()) {}
  explicit TiltServos(const TiltServoParams& p) : p_(p) {
    if (!(p.dt_s > 0.0) || !(p.rate_max_rad_s > 0.0) || !(p.bandwidth_hz >= 0.0) || !(p.damping_ratio > 0.0) ||
        !(p.deadband_rad >= 0.0) || !(p.min_rad < p.max_rad) ||
        !std::isfinite(p.dt_s + p.rate_max_rad_s + p.bandwidth_hz + p.damping_ratio + p.deadband_rad))
      throw std::invalid_argument("tilt servos: invalid parameters (dt " + std::to_string(p.dt_s) + " s, rate " +
                                  std::to_string(p.rate_max_rad_s) + " rad/s, bandwidth " +
                                  std::to_string(p.bandwidth_hz) + " Hz, damping " + std::to_string(p.damping_ratio) +
                                  ", deadband " + std::to_string(p.deadband_rad) + " rad)");
    step_max_rad_ = p.rate_max_rad_s * p.dt_s;
    if (p.bandwidth_hz > 0.0) {
      const double wn = 2.0 * 3.14159265358979323846 * p.bandwidth_hz;  // [rad/s]
      const double c = 2.0 * p.damping_ratio * wn;                      // [1/s]
      Eigen::Matrix3d m = Eigen::Matrix3d::Zero();                      // d/dt [theta, rate, target] (target held)
      m << 0.0, 1.0, 0.0, -wn * wn, -c, wn * wn, 0.0, 0.0, 0.0;
      const Eigen::Matrix3d e = expm(m * p.dt_s);
      phi_ = e.topLeftCorner<2, 2>();
      gamma_ = e.topRightCorner<2, 1>();
      coast_decay_ = std::exp(-c * p.dt_s);      // rate factor without drive
      coast_gain_s_ = (1.0 - coast_decay_) / c;  // [s] angle change per unit rate without drive
    }
    reset(TiltAngles::Zero());
  }

  // At rest at `tilt_rad` (clamped to the travel).
  void reset(const TiltAngles& tilt_rad) {
    for (int g = 0; g < kNumGroups; ++g) angle_rad_[g] = std::clamp(tilt_rad[g], p_.min_rad, p_.max_rad);
    rate_rad_s_.setZero();
  }

  // One period toward `command_rad` (within the travel).
  void step(const TiltAngles& command_rad) {
    for (int g = 0; g < kNumGroups; ++g) stepGroup(g, command_rad[g]);
  }

  const TiltAngles& angle_rad() const { return angle_rad_; }
  const TiltAngles& rate_rad_s() const { return rate_rad_s_; }
  const TiltServoParams& params() const { return p_; }

 private:
  void stepGroup(int g, double command_rad) {
    double& theta = angle_rad_[g];
    double& rate = rate_rad_s_[g];
    const double e = command_rad - theta;
    const double e_eff = std::abs(e) > p_.deadband_rad ? e - std::copysign(p_.deadband_rad, e) : 0.0;
    if (p_.bandwidth_hz == 0.0) {  // pure rate limit
      const double delta = std::clamp(e_eff, -step_max_rad_, step_max_rad_);
      theta += delta;
      rate = delta / p_.dt_s;
    } else {
      // x+ = Phi x + Gamma target with target = theta + e_eff; since Phi [u, 0] + Gamma u = [u, 0], this is
      // delta = Gamma_0 e_eff + Phi_01 rate, rate+ = Gamma_1 e_eff + Phi_11 rate (no cancellation).
      // Inside the deadband (e_eff = 0) only the damping acts: the exact coasting solution.
      const bool driven = e_eff != 0.0;
      const double delta = driven ? gamma_(0) * e_eff + phi_(0, 1) * rate : coast_gain_s_ * rate;
      const double next_rate = driven ? gamma_(1) * e_eff + phi_(1, 1) * rate : coast_decay_ * rate;
      theta += std::clamp(delta, -step_max_rad_, step_max_rad_);
      rate = std::clamp(next_rate, -p_.rate_max_rad_s, p_.rate_max_rad_s);
    }
    if (theta >= p_.max_rad) {
      theta = p_.max_rad;
      rate = std::min(rate, 0.0);
    } else if (theta <= p_.min_rad) {
      theta = p_.min_rad;
      rate = std::max(rate, 0.0);
    }
  }

  // exp(a) by scaling and squaring of a Taylor series (constructor only).
  static Eigen::Matrix3d expm(const Eigen::Matrix3d& a) {
    int squarings = 0;
    double norm = a.cwiseAbs().rowwise().sum().maxCoeff();
    while (norm > 0.25) {
      norm *= 0.5;
      ++squarings;
    }
    const Eigen::Matrix3d x = a / std::pow(2.0, squarings);
    Eigen::Matrix3d term = Eigen::Matrix3d::Identity(), sum = Eigen::Matrix3d::Identity();
    for (int k = 1; k <= 16; ++k) {
      term = term * x / k;
      sum += term;
    }
    for (int k = 0; k < squarings; ++k) sum = sum * sum;
    return sum;
  }

  TiltServoParams p_;
  double step_max_rad_ = 0.0;  // [rad] rate_max dt
  Eigen::Matrix2d phi_ = Eigen::Matrix2d::Identity();
  Eigen::Vector2d gamma_ = Eigen::Vector2d::Zero();
  double coast_decay_ = 1.0;   // [-]
  double coast_gain_s_ = 0.0;  // [s]
  TiltAngles angle_rad_ = TiltAngles::Zero();
  TiltAngles rate_rad_s_ = TiltAngles::Zero();
};

}  // namespace omav_inspection
