// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/control/impedance_controller.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "omav_inspection/common/refusals.h"
#include "omav_inspection/common/yaml_reader.h"

namespace omav_inspection {
namespace {

void requirePositive(Refusals& r, const std::string& field, const Vector3& v) {
  for (int i = 0; i < 3; ++i) r.positive(field + "[" + std::to_string(i) + "]", v[i]);
}

bool normalizedRotation(const Quaternion& q, Matrix3* R) {
  const double n = q.norm();
  if (!std::isfinite(n) || n < 1e-6) return false;
  *R = Quaternion(q.coeffs() / n).toRotationMatrix();
  return true;
}

bool finite(const ControlState& s) { return s.p_W.allFinite() && s.v_B.allFinite() && s.omega_B.allFinite(); }

bool finite(const ControlReference& r) {
  return r.p_W.allFinite() && r.v_W.allFinite() && r.omega_W.allFinite() && r.a_W.allFinite() && r.alpha_W.allFinite();
}

}  // namespace

void ImpedanceController::Params::validate() const {
  Refusals r("impedance controller");
  requirePositive(r, "stiffness_translational_n_m", stiffness_translational_n_m);
  requirePositive(r, "damping_translational_n_s_m", damping_translational_n_s_m);
  requirePositive(r, "stiffness_rotational_nm_rad", stiffness_rotational_nm_rad);
  requirePositive(r, "damping_rotational_nm_s_rad", damping_rotational_nm_s_rad);
  if (!std::isfinite(max_position_error_m) || max_position_error_m <= 0.0)
    r.refuse("max_position_error_m", max_position_error_m, "must be finite and > 0");
  if (!std::isfinite(max_bias_force_n) || max_bias_force_n <= 0.0)
    r.refuse("max_bias_force_n", max_bias_force_n, "must be finite and > 0");
  if (!std::isfinite(max_bias_torque_nm) || max_bias_torque_nm <= 0.0)
    r.refuse("max_bias_torque_nm", max_bias_torque_nm, "must be finite and > 0");
  r.throwIfAny();
}

ImpedanceController::ImpedanceController(const VehicleModel& vehicle, const Params& params,
                                         const ImpedancePreset& preset)
    : dynamics_(vehicle), R_BT_(vehicle.R_BT()), tool_pitch_rad_(vehicle.tool_pitch_rad) {
  setGains(params);
  setPreset(preset);
}

void ImpedanceController::setGains(const Params& params) {
  params.validate();  // throws before anything changes
  params_ = params;
  stiffness_ << params.stiffness_translational_n_m, params.stiffness_rotational_nm_rad;  // Eq. (6): K~
  damping_ << params.damping_translational_n_s_m, params.damping_rotational_nm_s_rad;    // Eq. (6): D~
}

void ImpedanceController::setPreset(const ImpedancePreset& preset) {
  preset.validate();
  checkPresetArmPitch(preset, tool_pitch_rad_);
  const Matrix6 inv = inverseApparentInertiaFor(preset);  // computed before anything changes
  preset_ = preset;
  inv_apparent_inertia_B_ = inv;
}

// R^T M~_v^-1 R with R = blockdiag(R_TB, R_TB), R_TB = R_BT^T: M~_v is diagonal in the preset's frame, a
// base_link wrench has tool coordinates R_BT^T w_B, is scaled there by diag(m*)^-1 and mapped back by R_BT.
Matrix6 ImpedanceController::inverseApparentInertiaFor(const ImpedancePreset& preset) const {
  const Matrix3 R = preset.frame == ImpedancePreset::Frame::kTool ? R_BT_ : Matrix3::Identity();
  const Vector6 inv_m = preset.multipliers.cwiseInverse();  // M~_v^-1, diagonal in the preset frame
  Matrix6 A = Matrix6::Zero();
  A.topLeftCorner<3, 3>() = R * inv_m.head<3>().asDiagonal() * R.transpose();      // Eq. (6): R^T M~^-1 R
  A.bottomRightCorner<3, 3>() = R * inv_m.tail<3>().asDiagonal() * R.transpose();  // Eq. (6): R^T M~^-1 R
  return A;
}

void ImpedanceController::setEnvelope(const Envelope& envelope) {
  envelope.validate();
  envelope_ = envelope;
}

bool ImpedanceController::plausible(const ControlState& s, const ControlReference& r, const Wrench& tau_hat_B) const {
  const Envelope& e = envelope_;
  return e.position(s.p_W) && e.twist(s.v_B, s.omega_B) && e.position(r.p_W) && e.twist(r.v_W, r.omega_W) &&
         r.a_W.norm() <= e.acceleration_m_s2 && r.alpha_W.norm() <= e.angular_acceleration_rad_s2 &&
         e.wrench(tau_hat_B);
}

bool ImpedanceController::setWrenchBias(const Wrench& b_B) {
  if (!params_.biasWithinBounds(b_B)) return false;
  bias_B_ = b_B;
  return true;
}

void ImpedanceController::reset() {
  x_err_B_.setZero();
  v_err_B_.setZero();
}

bool ImpedanceController::compute(const ControlState& state, const ControlReference& reference, const Wrench& tau_hat_B,
                                  Wrench& wrench_B) {
  Matrix3 R_WB;
  Matrix3 R_WR;
  if (!finite(state) || !finite(reference) || !tau_hat_B.allFinite() || !normalizedRotation(state.q_WB, &R_WB) ||
      !normalizedRotation(reference.q_WB, &R_WR) || !plausible(state, reference, tau_hat_B))
    return false;
  const Matrix3 R_BW = R_WB.transpose();

  // x_err = [R_WB^T (p - p_ref) (clamped); log(R_ref^T R_WB)] (Eq. 4: x~)
  Vector3 e_p_B = R_BW * (state.p_W - reference.p_W);
  const double e_p_norm = e_p_B.norm();
  if (e_p_norm > params_.max_position_error_m) e_p_B *= params_.max_position_error_m / e_p_norm;
  Vector6 x_err_B;
  x_err_B << e_p_B, rotationLog(R_WR.transpose() * R_WB);

  // v_err = v - v_ref with the reference twist expressed in base_link (Eq. 4: v~)
  const Vector3 v_ref_B = R_BW * reference.v_W;
  const Vector3 omega_ref_B = R_BW * reference.omega_W;
  Vector6 v_err_B;
  v_err_B << state.v_B - v_ref_B, state.omega_B - omega_ref_B;

  // v_dot_ref: time derivative of (R_WB^T v_ref_W, R_WB^T omega_ref_W) seen in the rotating body frame
  Twist v_dot_ref_B;
  v_dot_ref_B << R_BW * reference.a_W - state.omega_B.cross(v_ref_B),
      R_BW * reference.alpha_W - state.omega_B.cross(omega_ref_B);

  Twist v_B;
  v_B << state.v_B, state.omega_B;
  const Wrench out_B =
      (inv_apparent_inertia_B_ - Matrix6::Identity()) * (tau_hat_B - bias_B_)  // Eq. (6): (R^T M~^-1 R - I) tau_hat
      - bias_B_                                                                // the tare's model term (zero: Eq. 6)
      - damping_.cwiseProduct(v_err_B)                                         // Eq. (6): - D~ v~
      - stiffness_.cwiseProduct(x_err_B)                                       // Eq. (6): - K~ x~
      + dynamics_.coriolis_B(v_B)                                              // Eq. (6): + C v
      + dynamics_.gravity_B(R_WB)                                              // Eq. (6): + g
      + dynamics_.momentum_B(v_dot_ref_B);                                     // M v_dot_ref (Eq. 4 with a reference)
  if (!out_B.allFinite()) return false;  // checked before anything is published or stored
  wrench_B = out_B;
  x_err_B_ = x_err_B;
  v_err_B_ = v_err_B;
  return true;
}

ImpedanceController::Params impedanceControllerParamsFromYaml(const YAML::Node& root, const std::string& source) {
  YamlReader y(root, "controller config", source);
  ImpedanceController::Params p;
  p.stiffness_translational_n_m = y.vector3("impedance_controller.stiffness_translational_n_m");
  p.damping_translational_n_s_m = y.vector3("impedance_controller.damping_translational_n_s_m");
  p.stiffness_rotational_nm_rad = y.vector3("impedance_controller.stiffness_rotational_nm_rad");
  p.damping_rotational_nm_s_rad = y.vector3("impedance_controller.damping_rotational_nm_s_rad");
  p.max_position_error_m = y.number("impedance_controller.max_position_error_m");
  p.max_bias_force_n = y.number("impedance_controller.max_bias_force_n");
  p.max_bias_torque_nm = y.number("impedance_controller.max_bias_torque_nm");
  return y.checked(p);
}

}  // namespace omav_inspection
