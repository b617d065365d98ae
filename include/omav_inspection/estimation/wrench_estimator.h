// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cstddef>

#include "omav_inspection/common/envelope.h"
#include "omav_inspection/common/rigid_body_dynamics.h"
#include "omav_inspection/common/types.h"
#include "omav_inspection/common/vehicle_model.h"

namespace YAML {
class Node;
}

namespace omav_inspection {

// External wrench estimator: the generalised momentum observer of Eq. (2) (Ruggiero 2014),
//   tau_hat = K_I ( M v - integral(tau_a - C v - g + tau_hat) dt ),
// whose estimate follows the true external wrench as the first-order low-pass of Eq. (3),
//   d/dt tau_hat = K_I (tau_e - tau_hat)   (time constant 1/K_I per axis).
// Everything is in base_link at O_b, [force; torque]. No acceleration measurement is needed.
//
// What Eq. (2) leaves implicit, and how it is filled in here:
//  - the initial condition: reset() forgets the integral; the first sample afterwards sets it to M v, so the
//    estimate starts at zero (the observer assumes no external wrench until it sees one);
//  - g depends on the attitude, so update() takes q_WB; with a body-frame twist C v includes m omega x v_B
//    (RigidBodyDynamics);
//  - the discretisation, per odometry sample k with dt = t_k - t_{k-1} (rectangle rule on the previous
//    sample, so the estimate at k uses only the actuator prediction of k-1, as the chain of
//    README.md "Frames and time" requires):
//      I_k       = I_{k-1} + dt (tau_a,{k-1} - C v_{k-1} - g_{k-1} + tau_hat_{k-1})
//      tau_hat_k = K_I (M v_k - I_k)
//    With a plant integrated by the same rule this gives tau_hat_k = tau_hat_{k-1} + K_I dt (tau_e -
//    tau_hat_{k-1}): Eq. (3) by forward Euler, which is monotone only for K_I dt < 1 (checked per sample).
//  - robustness: non-finite inputs, a twist or applied wrench outside the envelope, or a zero dt leave the
//    estimator untouched (update() returns false); time going backwards (bag loop), dt > max_dt_s, K_I dt >= 1
//    or an estimate outside the envelope restart it from this sample (estimate zero).
class WrenchEstimator {
 public:
  struct Params {
    Vector6 gain_per_s = Vector6::Ones();  // [1/s] K_I diagonal, per axis [fx fy fz tx ty tz]; paper: unity
    double max_dt_s = 0.1;                 // [s] a longer gap between samples restarts the observer
    // Throws std::invalid_argument naming the field and value: gains finite > 0, max_dt_s finite > 0 and
    // K_I * max_dt_s < 1 (otherwise the step would never integrate).
    void validate() const;
  };

  // Throws std::invalid_argument if params or the vehicle's mass properties are invalid.
  WrenchEstimator(const VehicleModel& vehicle, const Params& params);

  // One odometry sample: stamp t_s [s], attitude q_WB (normalised here; must be finite and non-zero), body
  // twist v_B = [v_B; omega_B] [m/s; rad/s], and wrench_applied_B [N; N m], the actuators' wrench predicted
  // for the interval that ends at this sample (the allocator's wrench_applied of sample k-1; ignored on the
  // first sample after a reset). Returns false and changes
  // nothing for non-finite inputs, a zero-norm quaternion or a repeated stamp. No allocation.
  bool update(double t_s, const Quaternion& q_WB, const Twist& v_B, const Wrench& wrench_applied_B);

  // The estimate of the external wrench at the last accepted sample (zero before the second sample).
  const Wrench& estimate_B() const { return estimate_B_; }
  // Forgets everything; the next accepted sample initialises.
  void reset();

  // The physical bounds update() holds its inputs to and its estimate within (default: Envelope's
  // defaults): a twist or applied wrench outside them is refused (false, nothing changes), an estimate
  // outside them restarts the observer. Throws std::invalid_argument for an invalid envelope.
  void setEnvelope(const Envelope& envelope);

  bool initialized() const { return initialized_; }
  double lastStamp_s() const { return last_t_s_; }
  // Restarts forced by the input (time going backwards, too large a gap) or by an estimate outside the
  // envelope, for diagnostics.
  std::size_t restartCount() const { return restart_count_; }
  const Params& params() const { return params_; }

 private:
  void initialize(double t_s, const Matrix3& R_WB, const Twist& v_B, const Wrench& wrench_applied_B);

  Params params_;
  Envelope envelope_;
  RigidBodyDynamics dynamics_;
  bool initialized_ = false;
  double last_t_s_ = 0.0;
  Vector6 integral_ = Vector6::Zero();     // I_k [kg m/s; kg m^2/s]
  Wrench estimate_B_ = Wrench::Zero();     // tau_hat_k
  Wrench pending_rhs_B_ = Wrench::Zero();  // -C v_{k-1} - g_{k-1}, integrated at k with tau_a,{k-1}
  std::size_t restart_count_ = 0;
};

// Reads WrenchEstimator::Params from the `wrench_estimator` section of a controller config
// (config/controller.yaml):
//   wrench_estimator:
//     gain_per_s: [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]  # [1/s] the paper's K_I: configuration "paper"
//     max_dt_s: 0.1                                # [s]
//     configurations:                              # other named K_I (optional)
//       fast: {gain_per_s: [...]}                  # [1/s]
// `configuration` names the K_I: "paper" (the section's gain_per_s) or a key of `configurations`; an unknown
// name is refused with the known ones listed. Every missing or malformed key is reported in one
// std::invalid_argument naming `source`; the result is validated.
inline constexpr const char* kPaperEstimatorConfiguration = "paper";
WrenchEstimator::Params wrenchEstimatorParamsFromYaml(const YAML::Node& root, const std::string& source = "",
                                                      const std::string& configuration = kPaperEstimatorConfiguration);

}  // namespace omav_inspection
