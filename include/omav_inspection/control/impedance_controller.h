// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "omav_inspection/common/envelope.h"
#include "omav_inspection/common/rigid_body_dynamics.h"
#include "omav_inspection/common/types.h"
#include "omav_inspection/common/vehicle_model.h"
#include "omav_inspection/control/impedance_presets.h"

namespace YAML {
class Node;
}

namespace omav_inspection {

// The vehicle as odometry reports it.
struct ControlState {
  Vector3 p_W = Vector3::Zero();             // [m] position of O_b in world
  Quaternion q_WB = Quaternion::Identity();  // attitude, base_link in world
  Vector3 v_B = Vector3::Zero();             // [m/s] linear velocity of O_b, in base_link
  Vector3 omega_B = Vector3::Zero();         // [rad/s] angular velocity, in base_link
};

// The set point as command/trajectory gives it (pose, twist and acceleration of base_link, in world).
struct ControlReference {
  Vector3 p_W = Vector3::Zero();             // [m]
  Quaternion q_WB = Quaternion::Identity();  // reference attitude R_WR
  Vector3 v_W = Vector3::Zero();             // [m/s]
  Vector3 omega_W = Vector3::Zero();         // [rad/s] reference angular velocity, in world
  Vector3 a_W = Vector3::Zero();             // [m/s^2]
  Vector3 alpha_W = Vector3::Zero();         // [rad/s^2] reference angular acceleration, in world
};

// Selective impedance controller, Eq. (4)-(6). Desired closed loop (Eq. 4)
//   M_v (v_dot - v_dot_ref) + D_v v_err + K_v x_err = tau_e,
// substituted into Eq. (1) with tau_e ~ tau_hat_e gives Eq. (5),
//   tau_a = (M M_v^-1 - I) tau_hat_e - M M_v^-1 (D_v v_err + K_v x_err) + C v + g + M v_dot_ref;
// normalised as M~_v = M^-1 M_v (the Table III multipliers), D~_v = M~_v^-1 D_v, K~_v = M~_v^-1 K_v (the
// gains below) and rotated into the preset's frame, this is Eq. (6) plus the reference feed-forward
// M v_dot_ref (which vanishes for a constant set point; the paper numbers (4) closed loop, (5) law,
// (6) normalised and rotated law):
//   tau_a = (R^T M~_v^-1 R - I) tau_hat_e - D~ v_err - K~ x_err + C v + g + M v_dot_ref.
// Steady state in contact: tau_e = M~_v K~ x_err (e.g. 0.25 * 72 N/m * 0.10 m = 1.8 N, Sec. VI-E).
//
// Frame of M~_v (the paper's R is ambiguous): M~_v is diagonal in the preset's frame F (body or tool). A
// base_link wrench w_B has tool coordinates w_T = R_BT^T w_B (R_BT maps tool coordinates to body ones, its
// columns are x_t, y_t, z_t in base_link); scaling in tool coordinates and mapping back gives the base_link
// operator R_BT diag(m*)^-1 R_BT^T per 3x3 block, i.e. the paper's R must be R_TB = R_BT^T. This puts the
// compliant axis on z_t. (R = R_BT would give R_BT^T diag^-1 R_BT, compliant along R_BT^T z_b, the third
// row of R_BT: (-0.5, 0, -0.866) at phi_t = 30 deg, the mirror image of z_t = (0.5, 0, -0.866). The two
// agree up to sign at phi_t = 90 deg, where R_BT is a quarter turn about y_b.)
// D~ and K~ act in base_link as Eq. (6) is written (they are not rotated); with equal values per axis,
// the defaults, the frame does not matter.
//
// Errors (all in base_link):
//   x_err = [R_WB^T (p_W - p_ref_W); e_R],  e_R = log(R_ref^T R_WB) (rotation vector, rotationLog),
//     the position part clamped to max_position_error_m in norm; |e_R| <= pi by construction (at exactly pi
//     the axis sign is arbitrary);
//   v_err = [v_B - R_WB^T v_ref_W; omega_B - R_WB^T omega_ref_W]  (reference twist expressed in body);
//   v_dot_ref = d/dt of the reference twist in body = [R_WB^T a_ref_W - omega_B x R_WB^T v_ref_W;
//     R_WB^T alpha_ref_W - omega_B x R_WB^T omega_ref_W], so that C v + M v_dot_ref is exactly the
//     Newton-Euler wrench of the reference motion when tracking is perfect.
class ImpedanceController {
 public:
  // D~ and K~ of Eq. (6). Defaults: K~_t pinned by the paper (1.8 N = 0.25 * K~ * 0.10 m); K~_r from
  // Sec. VI-B (3 N m pulls the yaw 0.5 rad while the estimate has not caught up: 3 / 5.5 = 0.55 rad);
  // dampings for zeta = 0.8 with the real inertia, D = 2 zeta sqrt(K~ m) (independent of the multiplier,
  // since the closed loop is m* (m s^2 + D~ s + K~)). To be tuned in closed loop.
  struct Params {
    Vector3 stiffness_translational_n_m = Vector3::Constant(72.0);    // [N/m] K~_t
    Vector3 damping_translational_n_s_m = Vector3::Constant(29.6);    // [N s/m] D~_t, 2*0.8*sqrt(72*4.75)
    Vector3 stiffness_rotational_nm_rad = Vector3::Constant(5.5);     // [N m/rad] K~_r
    Vector3 damping_rotational_nm_s_rad = Vector3(1.19, 1.19, 1.59);  // [N m s/rad] D~_r, 2*0.8*sqrt(5.5 J)
    double max_position_error_m = 1.0;                                // [m] clamp on |R^T (p - p_ref)|
    // [N], [N m] the largest wrench bias (setWrenchBias) accepted: the vehicle's own model error, a few per cent
    // of its weight and a CoM offset of a few cm, never a contact force
    double max_bias_force_n = 10.0;
    double max_bias_torque_nm = 3.0;
    // A bias setWrenchBias accepts: finite and within max_bias_force_n / max_bias_torque_nm (the one check, also
    // for the nodelets that send or receive one).
    bool biasWithinBounds(const Wrench& b_B) const {
      return b_B.allFinite() && b_B.head<3>().norm() <= max_bias_force_n && b_B.tail<3>().norm() <= max_bias_torque_nm;
    }
    // Throws std::invalid_argument naming the field and value: every entry finite and > 0.
    void validate() const;
  };

  // Throws std::invalid_argument for invalid params, preset, mass properties, or a preset made for another
  // arm than vehicle.tool_pitch_rad.
  ImpedanceController(const VehicleModel& vehicle, const Params& params, const ImpedancePreset& preset);

  // One control step: the wrench to apply, [N; N m] in base_link at O_b, from odometry `state`, set point
  // `reference` and the external wrench estimate tau_hat_B (WrenchEstimator at the same sample; pass zero
  // to fly without it). Returns false and leaves wrench_B and the stored errors untouched if any input is
  // non-finite, outside the envelope (position, speed, rate, reference acceleration, estimate magnitude) or
  // a quaternion has zero norm (quaternions are normalised here), or if the result would not be finite. Stateless apart
  // from the stored errors; no allocation.
  bool compute(const ControlState& state, const ControlReference& reference, const Wrench& tau_hat_B, Wrench& wrench_B);

  // The physical bounds compute() holds its inputs to (default: Envelope's defaults). Throws
  // std::invalid_argument for an invalid envelope and keeps the old one.
  void setEnvelope(const Envelope& envelope);
  const Envelope& envelope() const { return envelope_; }

  // Validate first, then swap; on failure they throw std::invalid_argument and keep the old values
  // (dynamic_reconfigure calls them). setPreset also refuses a preset for another arm.
  void setGains(const Params& params);
  void setPreset(const ImpedancePreset& preset);
  // The wrench bias b_B [N; N m] in base_link: what the wrench estimate shows in free flight, at rest, out of
  // contact (a tare: the vehicle's own model error — mass, thrust, CoM — which the observer cannot tell from an
  // external wrench). compute() then treats tau_hat - b as the external wrench of Eq. (6) and cancels b like a
  // model term:  (R^T M~^-1 R - I)(tau_hat - b) - b  in place of  (R^T M~^-1 R - I) tau_hat.  In free flight
  // (tau_hat = b) the command is unchanged at the moment of the tare; afterwards a compliant axis no longer sags
  // by M~^-1 b / K~, and a contact force f gives the law's m* K~ d exactly. b is held in base_link: valid near
  // the attitude it was taken at. Returns false and keeps the old bias if b is not finite or exceeds
  // max_bias_force_n / max_bias_torque_nm. Zero (the default) is the paper's law.
  bool setWrenchBias(const Wrench& b_B);
  const Wrench& wrenchBias_B() const { return bias_B_; }
  // Clears the stored errors (the wrench bias stays: it belongs to the vehicle, not to a flight segment).
  void reset();

  const Params& params() const { return params_; }
  const ImpedancePreset& preset() const { return preset_; }
  // R^T M~_v^-1 R of Eq. (6) in base_link.
  const Matrix6& inverseApparentInertia_B() const { return inv_apparent_inertia_B_; }
  const Vector6& poseError_B() const { return x_err_B_; }   // x_err of the last successful compute
  const Vector6& twistError_B() const { return v_err_B_; }  // v_err of the last successful compute

 private:
  Matrix6 inverseApparentInertiaFor(const ImpedancePreset& preset) const;
  bool plausible(const ControlState& s, const ControlReference& r, const Wrench& tau_hat_B) const;

  RigidBodyDynamics dynamics_;
  Matrix3 R_BT_;
  double tool_pitch_rad_;
  Params params_;
  Envelope envelope_;
  ImpedancePreset preset_;
  Vector6 stiffness_ = Vector6::Zero();  // K~ diagonal
  Vector6 damping_ = Vector6::Zero();    // D~ diagonal
  Matrix6 inv_apparent_inertia_B_ = Matrix6::Identity();
  Vector6 x_err_B_ = Vector6::Zero();
  Vector6 v_err_B_ = Vector6::Zero();
  Wrench bias_B_ = Wrench::Zero();
};

// Reads ImpedanceController::Params from the `impedance_controller` section of a controller config
// (config/controller.yaml; keys are the field names, vectors as lists of 3). Every missing or malformed key is
// reported in one std::invalid_argument naming `source`; the result is validated.
ImpedanceController::Params impedanceControllerParamsFromYaml(const YAML::Node& root, const std::string& source = "");

}  // namespace omav_inspection
