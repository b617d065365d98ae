// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/estimation/wrench_estimator.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "omav_inspection/common/refusals.h"
#include "omav_inspection/common/yaml_reader.h"

namespace omav_inspection {
namespace {

// Unit quaternion from an input one; false if it cannot be normalised.
bool normalizedRotation(const Quaternion& q, Matrix3* R) {
  const double n = q.norm();
  if (!std::isfinite(n) || n < 1e-6) return false;
  *R = Quaternion(q.coeffs() / n).toRotationMatrix();
  return true;
}

}  // namespace

void WrenchEstimator::Params::validate() const {
  Refusals r("wrench estimator");
  static const char* const kAxes[6] = {"fx", "fy", "fz", "tx", "ty", "tz"};
  if (!std::isfinite(max_dt_s) || max_dt_s <= 0.0) r.refuse("max_dt_s", max_dt_s, "must be finite and > 0");
  for (int i = 0; i < 6; ++i) {
    const std::string field = std::string("gain_per_s[") + std::to_string(i) + "] (" + kAxes[i] + ")";
    if (!std::isfinite(gain_per_s[i]) || gain_per_s[i] <= 0.0) r.refuse(field, gain_per_s[i], "must be finite and > 0");
    if (gain_per_s[i] * max_dt_s >= 1.0)
      r.refuse(field, gain_per_s[i], "K_I * max_dt_s must be < 1 (lower the gain or max_dt_s)");
  }
  r.throwIfAny();
}

WrenchEstimator::WrenchEstimator(const VehicleModel& vehicle, const Params& params)
    : params_(params), dynamics_(vehicle) {
  params_.validate();
}

void WrenchEstimator::reset() {
  initialized_ = false;
  last_t_s_ = 0.0;
  integral_.setZero();
  estimate_B_.setZero();
  pending_rhs_B_.setZero();
}

void WrenchEstimator::initialize(double t_s, const Matrix3& R_WB, const Twist& v_B, const Wrench& wrench_applied_B) {
  integral_ = dynamics_.momentum_B(v_B);  // Eq. (2) with tau_hat = 0 at the start: integral = M v
  estimate_B_.setZero();
  (void)wrench_applied_B;  // the interval before the first sample is not integrated
  pending_rhs_B_ = -dynamics_.coriolis_B(v_B) - dynamics_.gravity_B(R_WB);
  last_t_s_ = t_s;
  initialized_ = true;
}

bool WrenchEstimator::update(double t_s, const Quaternion& q_WB, const Twist& v_B, const Wrench& wrench_applied_B) {
  Matrix3 R_WB;
  if (!std::isfinite(t_s) || !v_B.allFinite() || !wrench_applied_B.allFinite() || !normalizedRotation(q_WB, &R_WB))
    return false;
  // Finite is not plausible: one twist of 1e30 m/s would poison the integral for a minute.
  if (!envelope_.twist(v_B.head<3>(), v_B.tail<3>()) || !envelope_.wrench(wrench_applied_B)) return false;
  if (!initialized_) {
    initialize(t_s, R_WB, v_B, wrench_applied_B);
    return true;
  }
  const double dt = t_s - last_t_s_;
  if (dt == 0.0) return false;  // a repeated sample carries no new information
  // Negative dt (bag loop), a gap, or a step the forward-Euler form of Eq. (3) would overshoot: restart.
  if (dt < 0.0 || dt > params_.max_dt_s || (params_.gain_per_s * dt).maxCoeff() >= 1.0) {
    ++restart_count_;
    initialize(t_s, R_WB, v_B, wrench_applied_B);
    return true;
  }
  integral_ += dt * (wrench_applied_B + pending_rhs_B_ + estimate_B_);                   // Eq. (2): integral
  estimate_B_ = params_.gain_per_s.cwiseProduct(dynamics_.momentum_B(v_B) - integral_);  // Eq. (2)
  pending_rhs_B_ = -dynamics_.coriolis_B(v_B) - dynamics_.gravity_B(R_WB);               // Eq. (2) integrand
  last_t_s_ = t_s;
  if (!envelope_.wrench(estimate_B_)) {  // no external wrench is this large: the observer diverged, restart
    ++restart_count_;
    initialize(t_s, R_WB, v_B, wrench_applied_B);
  }
  return true;
}

void WrenchEstimator::setEnvelope(const Envelope& envelope) {
  envelope.validate();
  envelope_ = envelope;
}

WrenchEstimator::Params wrenchEstimatorParamsFromYaml(const YAML::Node& root, const std::string& source,
                                                      const std::string& configuration) {
  YamlReader y(root, "controller config", source);
  WrenchEstimator::Params p;
  if (configuration == kPaperEstimatorConfiguration) {
    p.gain_per_s = y.vector6("wrench_estimator.gain_per_s");
  } else if (y.has("wrench_estimator.configurations." + configuration)) {
    p.gain_per_s = y.vector6("wrench_estimator.configurations." + configuration + ".gain_per_s");
  } else {
    std::string known = kPaperEstimatorConfiguration;
    const YAML::Node others = y.node("wrench_estimator.configurations");
    if (others && others.IsMap())
      for (const auto& entry : others)  // a key may be any node (YAML's "? [a, b]"): only a name is listed
        known += ", " + (entry.first.IsScalar() ? entry.first.Scalar() : std::string("(a key that is not a name)"));
    y.fail("wrench_estimator.configurations",
           "has no estimator configuration '" + configuration + "' (known: " + known + ")");
  }
  p.max_dt_s = y.number("wrench_estimator.max_dt_s");
  return y.checked(p);
}

}  // namespace omav_inspection
