// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "omav_inspection/common/types.h"
#include "omav_inspection/common/vehicle_model.h"
#include "omav_inspection/sim/ndt_sensor.h"
#include "omav_inspection/sim/odometry_noise.h"
#include "omav_inspection/sim/tof_raycaster.h"

namespace YAML {
class Node;
}

namespace omav_inspection {

// Everything the MuJoCo plant needs beyond the vehicle model: integration, sensors, model errors (the plant is
// the "real" vehicle, the stack keeps believing vehicle.yaml), actuator realism and aerodynamics.
// Struct defaults are an ideal plant (no model errors, no wind); config/plant.yaml holds the realistic values.
struct PlantParams {
  // integration
  double physics_dt_s = 0.0005;  // [s] MuJoCo timestep; <= 0.001 for stiff contact
  std::uint64_t seed = 1;        // [-] seeds odometry noise, ToF noise and the rotors' thrust spread
  // sensors
  double odometry_rate_hz = 250.0;     // [Hz] Section VI-A: 250 Hz IMU-rate state estimate
  OdometryNoiseParams odometry_noise;  // estimation mode and noise levels
  TofRaycasterParams tof;
  NdtSensorParams ndt_sensor;  // the tool's NDT contact electrode (Section VI-E)
  // model errors of the plant relative to vehicle.yaml
  Vector3 com_offset_m = Vector3::Zero();  // [m] true COM relative to O_b, in base_link
  double mass_error = 0.0;                 // [-] relative: plant mass = vehicle mass (1 + mass_error)
  double inertia_error = 0.0;              // [-] relative: plant inertia = vehicle inertia (1 + inertia_error)
  double thrust_coefficient_error = 0.0;   // [-] relative: plant k_f = vehicle k_f (1 + error)
  // actuator realism; empty = take the vehicle's value. Floors: see validateFor().
  std::optional<double> rotor_time_constant_s;  // [s] first-order rotor speed response, >= 0.020
  std::optional<double> tilt_rate_max_rad_s;    // [rad/s] tilt servo rate, <= pi
  std::optional<double> command_delay_s;        // [s] command to actuator, >= 0.004 (rounded to whole steps)
  // Per-rotor thrust coefficient spread: rotor i's k_f is multiplied by (1 + e_i), e_i ~ N(0, sigma) clamped to
  // +/- 3 sigma, drawn from rotor i's own stream of `seed` (SeededStream). 0 = identical rotors.
  double thrust_spread_rel = 0.0;  // [-] sigma, in [0, 0.1]
  // Coaxial loss: the downstream rotor of a group (rotor 1, in the wake of rotor 0, see rotorThrustCoefficients)
  // gives this fraction of the upstream rotor's thrust at the same speed; the pair's thrust at equal speeds stays
  // 2 k_f w^2 (so max_group_thrust at w_max). 1 = no loss.
  double coaxial_lower_thrust_ratio = 1.0;  // [-] in [0.5, 1]
  // Tilt servo position loop (sim/tilt_servo.h) on top of the rate limit: theta'' = w_n^2 e_eff - 2 zeta w_n theta'.
  double tilt_bandwidth_hz = 0.0;   // [Hz] natural frequency; 0 = pure rate limit (YAML null = 0); else [0.5, 50]
  double tilt_damping_ratio = 1.0;  // [-] zeta, in [0.1, 5] (used when tilt_bandwidth_hz > 0)
  double tilt_deadband_deg = 0.0;   // [deg] half-width of the error band that drives nothing, in [0, 5]
  // aerodynamics: body drag on the air-relative velocity of O_b, F = -(c1 + c2 |v|) v
  double drag_linear_n_s_m = 0.5;                       // [N/(m/s)]
  double drag_quadratic_n_s2_m2 = 0.3;                  // [N/(m/s)^2]
  Vector3 wind_mean_W_m_s = Vector3::Zero();            // [m/s] constant wind, world
  Vector3 wind_gust_amplitude_W_m_s = Vector3::Zero();  // [m/s] sinusoidal gust amplitude, world
  double wind_gust_frequency_hz = 0.0;                  // [Hz]
  // contact (MuJoCo soft constraint): solref = [time constant, damping ratio]
  double contact_time_constant_s = 0.005;  // [s] >= 2 physics_dt_s for stability
  double contact_damping_ratio = 1.0;      // [-]

  // Checks the plant's own values (std::invalid_argument naming the field and value).
  void validate() const;
  // validate() plus the realism floors on the resolved actuator values (own or the vehicle's).
  void validateFor(const VehicleModel& vehicle) const;

  double rotorTimeConstant_s(const VehicleModel& v) const {
    return rotor_time_constant_s.value_or(v.rotor_time_constant_s);
  }
  double tiltRateMax_rad_s(const VehicleModel& v) const { return tilt_rate_max_rad_s.value_or(v.tilt_rate_max_rad_s); }
  double commandDelay_s(const VehicleModel& v) const { return command_delay_s.value_or(v.command_delay_s); }

  // [N/(rad/s)^2] the plant's true thrust coefficient of each rotor (index 2 g + r):
  //   k_up = 2 k_f / (1 + ratio), k_down = ratio k_up, each times (1 + e_i) (1 + thrust_coefficient_error).
  // Which rotor is downstream: VehicleModel::rotorPosition_B puts rotor 0 at +rotor_axial_offset along the thrust
  // axis d_g and rotor 1 at -offset; a rotor pushes its air along -d_g (opposite to its thrust), so rotor 0's
  // wake flows onto rotor 1: rotor 0 is upstream, rotor 1 downstream, at any tilt. Deterministic in `seed`.
  std::array<double, kNumRotors> rotorThrustCoefficients(const VehicleModel& v) const;
};

constexpr double kMinRotorTimeConstant_s = 0.020;              // [s] realism floor
constexpr double kMaxTiltRate_rad_s = 3.14159265358979323846;  // [rad/s] realism ceiling
constexpr double kMinCommandDelay_s = 0.004;                   // [s] realism floor
constexpr double kMaxPhysicsDt_s = 0.001;                      // [s]

// Reads PlantParams (schema: config/plant.yaml). Every missing or malformed key is reported in one
// std::invalid_argument; the result is validated. The `ndt_sensor` block is required (every key, unknown keys
// refused: ndtSensorParamsFromYaml). actuators.rotor_time_constant_s, tilt_rate_max_rad_s and
// command_delay_s accept `null` (= the vehicle's value), actuators.tilt_bandwidth_hz `null` (= 0, pure rate limit).
PlantParams plantParamsFromYaml(const YAML::Node& root, const std::string& source = "");
PlantParams loadPlantParams(const std::string& path);

}  // namespace omav_inspection
