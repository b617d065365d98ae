// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cstdint>
#include <random>

#include "omav_inspection/common/types.h"

namespace omav_inspection {

// One odometry sample: world pose of base_link and its body-frame twist (REP 105, nav_msgs/Odometry).
struct OdometrySample {
  double t = 0.0;                            // [s] sim time
  Vector3 position_W = Vector3::Zero();      // [m] O_b in world
  Quaternion q_WB = Quaternion::Identity();  // base_link orientation in world
  Vector3 velocity_B = Vector3::Zero();      // [m/s] velocity of O_b, expressed in base_link
  Vector3 omega_B = Vector3::Zero();         // [rad/s] angular velocity, expressed in base_link
};

enum class EstimationMode { kExternal, kOnboard };

// Noise of the two state estimators of Section VI-A.
//  external: Vicon + IMU fusion ("external state estimation"): white noise only.
//  onboard:  Rovio visual-inertial odometry ("on-board state estimation"): slowly drifting position and yaw,
//            a constant roll/pitch bias (the paper attributes it to a centre-of-mass offset), white noise.
//            Defaults reproduce Table IV (RMSE x 12.3, y 10.6, z 9.3 mm; roll 0.058, pitch 0.049, yaw 0.013 rad).
struct OdometryNoiseParams {
  EstimationMode mode = EstimationMode::kExternal;
  // latency: a sample keeps the stamp of its measurement time and reaches the stack this much later
  double external_latency_s = 0.0;  // [s] mocap + fusion + radio link (config/plant.yaml: 0.010)
  double onboard_latency_s = 0.0;   // [s] VI estimator on the vehicle computer (config/plant.yaml: 0.005)
  double latency_s() const { return mode == EstimationMode::kExternal ? external_latency_s : onboard_latency_s; }
  // external
  double external_position_std_m = 0.0005;    // [m] per axis, mocap marker noise
  double external_attitude_std_rad = 0.0015;  // [rad] per axis, body-frame small rotation
  double external_velocity_std_m_s = 0.005;   // [m/s] per axis, fused velocity
  double external_omega_std_rad_s = 0.01;     // [rad/s] per axis, gyro
  // onboard: drift = second-order Gauss-Markov process (an OU process low-passed with the same time constant),
  // so the drift is differentiable and its rate (which enters the velocity) is std/time_constant.
  Vector3 onboard_position_drift_std_m = Vector3(0.01226, 0.01055, 0.00925);  // [m] stationary std of the drift, W
  double onboard_position_drift_time_constant_s = 1.5;                        // [s]
  double onboard_position_white_std_m = 0.001;                                // [m] per axis
  double onboard_yaw_drift_std_rad = 0.01285;                                 // [rad] stationary std of the yaw drift
  double onboard_roll_pitch_drift_std_rad = 0.004;      // [rad] stationary std of the roll/pitch drift
  double onboard_attitude_drift_time_constant_s = 2.0;  // [s]
  double onboard_attitude_white_std_rad = 0.002;        // [rad] per axis
  Vector3 onboard_roll_pitch_bias_rad =
      Vector3(0.0578, 0.0488, 0.0);               // [rad] magnitudes, sign drawn per seed; z unused
  double onboard_velocity_white_std_m_s = 0.003;  // [m/s] per axis, on top of the drift rate
  double onboard_omega_white_std_rad_s = 0.005;   // [rad/s] per axis (gyro), on top of the drift rate
  void validate() const;                          // throws std::invalid_argument naming the field and value
};

// Adds estimator noise to ground-truth odometry. Fully deterministic given the seed (std::mt19937_64).
// Attitude noise is a small body-frame rotation: q_meas = q_true * exp(delta_B), delta_B = [roll, pitch, yaw]
// errors about x_b, y_b, z_b. Position drift lives in world. The twist is consistent with the pose:
// velocity_B = R_meas^T (v_W + d/dt drift_W) + white; omega_B = omega_true + d/dt delta_B + white.
class OdometryNoise {
 public:
  OdometryNoise(const OdometryNoiseParams& params, std::uint64_t seed);

  // Restarts the processes: drift drawn from its stationary distribution, bias signs drawn anew.
  void reset(std::uint64_t seed);
  // Advances the noise processes by dt_s and returns the noisy copy of `truth`. No allocation.
  OdometrySample apply(const OdometrySample& truth, double dt_s);

  const OdometryNoiseParams& params() const { return params_; }
  const Vector3& positionDrift_W() const { return pos_x_; }   // [m] current drift
  const Vector3& attitudeDrift_B() const { return att_x_; }   // [rad] current drift (without bias and white)
  const Vector3& rollPitchBias_B() const { return bias_B_; }  // [rad] signed bias of this seed

 private:
  static void advance(Vector3& y, Vector3& x, const Vector3& std_x, double tau_s, double dt_s, Vector3& rate,
                      std::mt19937_64& rng, std::normal_distribution<double>& n);
  Vector3 gauss3(double std);

  OdometryNoiseParams params_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Vector3 pos_y_ = Vector3::Zero(), pos_x_ = Vector3::Zero();  // [m] OU stage and drift, W
  Vector3 att_y_ = Vector3::Zero(), att_x_ = Vector3::Zero();  // [rad] OU stage and drift, B
  Vector3 bias_B_ = Vector3::Zero();                           // [rad]
};

}  // namespace omav_inspection
