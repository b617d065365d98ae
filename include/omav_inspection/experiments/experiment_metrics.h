// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "omav_inspection/common/types.h"
#include "omav_inspection/experiments/experiment.h"

namespace omav_inspection {

// One recorded sample of a closed-loop run (ground truth where it says so).
struct ExperimentSample {
  double t = 0.0;                                  // [s] sim time
  Vector3 position_W = Vector3::Zero();            // [m] ground-truth O_b
  Quaternion q_WB = Quaternion::Identity();        // ground-truth attitude
  Vector3 reference_position_W = Vector3::Zero();  // [m]
  Quaternion reference_q_WB = Quaternion::Identity();
  // [m] the controller's set point at this sample (impedance_controller/reference: the shaped take-off, the
  // planner's trajectory), NaN where it commanded nothing (before its first command, in a failsafe)
  Vector3 setpoint_position_W = Vector3::Constant(std::numeric_limits<double>::quiet_NaN());
  Quaternion setpoint_q_WB = Quaternion(Eigen::Vector4d::Constant(std::numeric_limits<double>::quiet_NaN()));
  Wrench estimate_B = Wrench::Zero();        // [N, N m] wrench_estimate
  Wrench external_truth_B = Wrench::Zero();  // [N, N m] ground_truth/external_wrench
  Wrench disturbance_B = Wrench::Zero();     // [N, N m] ground_truth/disturbance: the pull as applied, at O_b
  Wrench model_error_B = Wrench::Zero();     // [N, N m] ground_truth/model_error_wrench: what the stack's model
                                             // lacks (mass, COM, thrust), which the estimator reports as external
  // What the estimator should report: the external wrench plus the wrench of the plant's model errors.
  Wrench expectedEstimate_B() const { return external_truth_B + model_error_B; }
};

// What one pull did.
struct PullMetrics {
  Vector3 force_B_n = Vector3::Zero();  // [N] applied at the tip
  double yaw_torque_nm = 0.0;           // [N m] about z_b (tip lever), 0 for force pulls
  double peak_translation_m = 0.0;      // [m] max |p - p_ref| from ramp start to ramp end
  double end_hold_translation_m = 0.0;  // [m] |mean(p - p_ref)| over the last 1 s of the hold
  double end_hold_along_pull_m = 0.0;   // [m] that mean along the pull as applied (positive = yielding): the
                                        // mean world direction of the applied force (the actual attitude times
                                        // the file's body direction where no applied force was recorded)
  // [m; rad] mean over the last 1 s of the hold, per axis of base_link: R_WB^T (p - p_ref) and the rotation
  // vector of R_ref^T R — the x of Eq. (4), to compare axis by axis with the law
  Vector6 end_hold_displacement_B = Vector6::Zero();
  double peak_yaw_rad = 0.0;           // [rad] max |yaw - yaw_ref|
  double end_hold_yaw_rad = 0.0;       // [rad] mean signed yaw deviation over the last 1 s (sign of the torque)
  double peak_attitude_rad = 0.0;      // [rad] max angle of R_ref^T R
  double end_hold_attitude_rad = 0.0;  // [rad] mean over the last 1 s
  Wrench end_hold_estimate_B = Wrench::Zero();           // [N, N m] mean estimate over the last 1 s
  Wrench end_hold_truth_B = Wrench::Zero();              // [N, N m] mean ground truth over the last 1 s
  Wrench end_hold_expected_estimate_B = Wrench::Zero();  // [N, N m] mean of truth + model error over the last 1 s
  Wrench end_hold_disturbance_B = Wrench::Zero();        // [N, N m] mean applied pull over the last 1 s, at O_b
};

// What a rotor failure did (`rotor_failure:`, issue 16), from ground truth: over the window after it, the
// displacement from the pose at the failure, and over a window as long before it, the same (the run's own
// motion without the failure: tremor, noise); and the force estimate's error against what it should see.
struct RotorFailureMetrics {
  bool present = false;
  double peak_translation_m = 0.0;            // [m] max |p(t) - p(t_f)| over [t_f, t_f + window]
  double peak_attitude_rad = 0.0;             // [rad] max angle of R(t_f)^T R(t) there
  double before_peak_translation_m = 0.0;     // [m] max |p(t) - p(t_f)| over [t_f - window, t_f]
  double before_peak_attitude_rad = 0.0;      // [rad]
  double end_translation_m = 0.0;             // [m] |mean(p) - p(t_f)| over the window's last 0.5 s
  double peak_estimate_error_n = 0.0;         // [N] max |f_est - f_expected| over [t_f, t_f + window]
  double before_peak_estimate_error_n = 0.0;  // [N] over [t_f - window, t_f]
  double estimate_error_above_s = 0.0;        // [s] time with |f_est - f_expected| > large_force_n in the window
  // [N] |model-error force at the window's end - at the failure|: what the survivor's true thrust coefficient
  // (the plant's, not the stack's k_f) adds to what the estimator must report as external from now on
  double model_error_change_n = 0.0;
};

struct ExperimentMetrics {
  std::vector<PullMetrics> pulls;
  RotorFailureMetrics rotor_failure;
  // [N, N m] per axis over the measured window (t >= measure_from_s): the estimate against what it should see,
  // the external wrench plus the plant's model-error wrench
  Wrench estimate_rmse = Wrench::Zero();
  double max_position_error_m = 0.0;      // [m] over the measured window (t >= measure_from_s)
  double max_attitude_error_rad = 0.0;    // [rad] over the measured window
  double settled_position_error_m = 0.0;  // [m] max |p - p_ref| after settle_s (no pulls in that window)
  double settled_attitude_error_rad = 0.0;
  int samples = 0;
};

// Accumulates samples (preallocated) and computes the metrics of an experiment; writes the results.
class ExperimentRecorder {
 public:
  explicit ExperimentRecorder(const ExperimentSpec& spec, std::size_t expected_samples = 0);
  void add(const ExperimentSample& s);
  // `settle_s`: start of the window for settled_* (runs without pulls only; with pulls settled_* stay 0).
  ExperimentMetrics compute(double settle_s = 5.0) const;
  const std::vector<ExperimentSample>& samples() const { return samples_; }

  // results/<name>.csv: time, pose and reference, estimate and ground truth.
  void writeCsv(const std::string& path) const;

 private:
  PullMetrics pullMetrics(const PullSpec& pull) const;
  RotorFailureMetrics rotorFailureMetrics() const;
  ExperimentSpec spec_;
  std::vector<ExperimentSample> samples_;
};

// Rotation vector [rad] of R_ref^T R in base_link (angle <= pi).
Vector3 rotationVector_B(const Quaternion& q, const Quaternion& q_ref);

// Signed yaw deviation of R from R_ref [rad] (wrapped to (-pi, pi]) and the full attitude error angle [rad].
double yawDeviation(const Quaternion& q, const Quaternion& q_ref);
double attitudeDeviation(const Quaternion& q, const Quaternion& q_ref);

}  // namespace omav_inspection
