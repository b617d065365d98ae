// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "omav_inspection/common/types.h"
#include "omav_inspection/common/vehicle_model.h"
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
  std::uint64_t seed = 1;        // [-] seeds odometry noise and ToF noise
  // sensors
  double odometry_rate_hz = 250.0;     // [Hz] Section VI-A: 250 Hz IMU-rate state estimate
  OdometryNoiseParams odometry_noise;  // estimation mode and noise levels
  TofRaycasterParams tof;
  // model errors of the plant relative to vehicle.yaml
  Vector3 com_offset_m = Vector3::Zero();  // [m] true COM relative to O_b, in base_link
  double mass_error = 0.0;                 // [-] relative: plant mass = vehicle mass (1 + mass_error)
  double inertia_error = 0.0;              // [-] relative: plant inertia = vehicle inertia (1 + inertia_error)
  double thrust_coefficient_error = 0.0;   // [-] relative: plant k_f = vehicle k_f (1 + error)
  // actuator realism; empty = take the vehicle's value. Floors: see validateFor().
  std::optional<double> rotor_time_constant_s;  // [s] first-order rotor speed response, >= 0.020
  std::optional<double> tilt_rate_max_rad_s;    // [rad/s] tilt servo rate, <= pi
  std::optional<double> command_delay_s;        // [s] command to actuator, >= 0.004 (rounded to whole steps)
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
};

constexpr double kMinRotorTimeConstant_s = 0.020;              // [s] realism floor
constexpr double kMaxTiltRate_rad_s = 3.14159265358979323846;  // [rad/s] realism ceiling
constexpr double kMinCommandDelay_s = 0.004;                   // [s] realism floor
constexpr double kMaxPhysicsDt_s = 0.001;                      // [s]

// Reads PlantParams (schema: config/plant.yaml). Every missing or malformed key is reported in one
// std::invalid_argument; the result is validated. The three actuator keys accept `null` (= vehicle's value).
PlantParams plantParamsFromYaml(const YAML::Node& root, const std::string& source = "");
PlantParams loadPlantParams(const std::string& path);

}  // namespace omav_inspection
