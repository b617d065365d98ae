// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/sim/plant_params.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "omav_inspection/common/refusals.h"
#include "omav_inspection/common/yaml_reader.h"
#include "omav_inspection/sim/seeded_stream.h"

namespace omav_inspection {
namespace {

constexpr std::uint64_t kThrustSpreadStream = 0x7468727573742121ull;  // SeededStream purpose: thrust spread

void relativeError(Refusals& r, const std::string& field, double value) {
  if (!std::isfinite(value) || std::abs(value) > 0.5) r.refuse(field, value, "relative error must be in [-0.5, 0.5]");
}

Vector3 rollPitch(const std::vector<double>& v) { return Vector3(v[0], v[1], 0.0); }

void readOdometry(YamlReader& y, OdometryNoiseParams& o) {
  const std::string mode = y.text("odometry.mode");
  if (mode == "external") {
    o.mode = EstimationMode::kExternal;
  } else if (mode == "onboard") {
    o.mode = EstimationMode::kOnboard;
  } else {
    y.fail("odometry.mode", "must be 'external' or 'onboard', got '" + mode + "'");
  }
  o.external_latency_s = y.number("odometry.external.latency_s");
  o.onboard_latency_s = y.number("odometry.onboard.latency_s");
  o.external_position_std_m = y.number("odometry.external.position_std_m");
  o.external_attitude_std_rad = y.number("odometry.external.attitude_std_rad");
  o.external_velocity_std_m_s = y.number("odometry.external.velocity_std_m_s");
  o.external_omega_std_rad_s = y.number("odometry.external.omega_std_rad_s");
  o.onboard_position_drift_std_m = y.vector3("odometry.onboard.position_drift_std_m");
  o.onboard_position_drift_time_constant_s = y.number("odometry.onboard.position_drift_time_constant_s");
  o.onboard_position_white_std_m = y.number("odometry.onboard.position_white_std_m");
  o.onboard_yaw_drift_std_rad = y.number("odometry.onboard.yaw_drift_std_rad");
  o.onboard_roll_pitch_drift_std_rad = y.number("odometry.onboard.roll_pitch_drift_std_rad");
  o.onboard_attitude_drift_time_constant_s = y.number("odometry.onboard.attitude_drift_time_constant_s");
  o.onboard_attitude_white_std_rad = y.number("odometry.onboard.attitude_white_std_rad");
  o.onboard_roll_pitch_bias_rad = rollPitch(y.numbers("odometry.onboard.roll_pitch_bias_rad", 2));
  o.onboard_velocity_white_std_m_s = y.number("odometry.onboard.velocity_white_std_m_s");
  o.onboard_omega_white_std_rad_s = y.number("odometry.onboard.omega_white_std_rad_s");
}

void readTof(YamlReader& y, TofRaycasterParams& t) {
  t.width_px = static_cast<int>(y.integer("tof.width_px", -999999, 999999, "must be a whole number of pixels"));
  t.height_px = static_cast<int>(y.integer("tof.height_px", -999999, 999999, "must be a whole number of pixels"));
  t.fov_x_deg = y.number("tof.fov_x_deg");
  t.fov_y_deg = y.number("tof.fov_y_deg");
  t.range_min_m = y.number("tof.range_min_m");
  t.range_max_m = y.number("tof.range_max_m");
  t.depth_noise_rel = y.number("tof.depth_noise_rel");
  t.rate_hz = y.number("tof.rate_hz");
  t.flying_pixel_depth_jump_m = y.number("tof.flying_pixel_depth_jump_m");
  t.outlier_fraction = y.number("tof.outlier_fraction");
  t.grazing_min_cos = y.number("tof.grazing_min_cos");
  t.see_own_body = y.flag("tof.see_own_body");
  t.latency_s = y.number("tof.latency_s");
  t.cast_threads = static_cast<int>(y.integer("tof.cast_threads", -999, 999, "must be a whole number of threads"));
}

}  // namespace

void PlantParams::validate() const {
  Refusals r("plant params");
  if (!std::isfinite(physics_dt_s) || physics_dt_s <= 0.0 || physics_dt_s > kMaxPhysicsDt_s)
    r.refuse("physics.dt_s", physics_dt_s, "must be in (0, 0.001] s for stiff contact");
  if (!std::isfinite(odometry_rate_hz) || odometry_rate_hz <= 0.0 || odometry_rate_hz > 1.0 / physics_dt_s)
    r.refuse("odometry.rate_hz", odometry_rate_hz, "must be > 0 and at most the physics rate");
  r.include([&] { odometry_noise.validate(); });
  r.include([&] { tof.validate(); });
  r.include([&] { ndt_sensor.validate(); });
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(com_offset_m[i]) || std::abs(com_offset_m[i]) > 0.1)
      r.refuse("model_errors.com_offset_m[" + std::to_string(i) + "]", com_offset_m[i], "must be within +/- 0.1 m");
  }
  relativeError(r, "model_errors.mass_error", mass_error);
  relativeError(r, "model_errors.inertia_error", inertia_error);
  relativeError(r, "model_errors.thrust_coefficient_error", thrust_coefficient_error);
  if (rotor_time_constant_s &&
      !(*rotor_time_constant_s >= kMinRotorTimeConstant_s && std::isfinite(*rotor_time_constant_s)))
    r.refuse("actuators.rotor_time_constant_s", *rotor_time_constant_s, "must be >= 0.020 s (realism floor)");
  if (tilt_rate_max_rad_s && !(*tilt_rate_max_rad_s > 0.0 && *tilt_rate_max_rad_s <= kMaxTiltRate_rad_s))
    r.refuse("actuators.tilt_rate_max_rad_s", *tilt_rate_max_rad_s, "must be in (0, pi] rad/s (realism ceiling)");
  if (command_delay_s && !(*command_delay_s >= kMinCommandDelay_s && *command_delay_s <= 0.1))
    r.refuse("actuators.command_delay_s", *command_delay_s, "must be in [0.004, 0.1] s (realism floor)");
  if (!(thrust_spread_rel >= 0.0 && thrust_spread_rel <= 0.1))
    r.refuse("actuators.thrust_spread_rel", thrust_spread_rel, "must be in [0, 0.1] (1 sigma, relative)");
  if (!(coaxial_lower_thrust_ratio >= 0.5 && coaxial_lower_thrust_ratio <= 1.0))
    r.refuse("actuators.coaxial_lower_thrust_ratio", coaxial_lower_thrust_ratio, "must be in [0.5, 1]");
  if (!(tilt_bandwidth_hz == 0.0 || (tilt_bandwidth_hz >= 0.5 && tilt_bandwidth_hz <= 50.0)))
    r.refuse("actuators.tilt_bandwidth_hz", tilt_bandwidth_hz, "must be 0 (pure rate limit) or in [0.5, 50] Hz");
  if (!(tilt_damping_ratio >= 0.1 && tilt_damping_ratio <= 5.0))
    r.refuse("actuators.tilt_damping_ratio", tilt_damping_ratio, "must be in [0.1, 5]");
  if (!(tilt_deadband_deg >= 0.0 && tilt_deadband_deg <= 5.0))
    r.refuse("actuators.tilt_deadband_deg", tilt_deadband_deg, "must be in [0, 5] deg");
  r.nonNegative("aerodynamics.drag_linear_n_s_m", drag_linear_n_s_m);
  r.nonNegative("aerodynamics.drag_quadratic_n_s2_m2", drag_quadratic_n_s2_m2);
  for (int i = 0; i < 3; ++i) {
    r.finite("aerodynamics.wind_mean_m_s[" + std::to_string(i) + "]", wind_mean_W_m_s[i]);
    r.finite("aerodynamics.wind_gust_amplitude_m_s[" + std::to_string(i) + "]", wind_gust_amplitude_W_m_s[i]);
  }
  r.nonNegative("aerodynamics.wind_gust_frequency_hz", wind_gust_frequency_hz);
  if (!std::isfinite(contact_time_constant_s) || contact_time_constant_s < 2.0 * physics_dt_s)
    r.refuse("physics.contact_time_constant_s", contact_time_constant_s, "must be >= 2 physics.dt_s (stability)");
  if (!std::isfinite(contact_damping_ratio) || contact_damping_ratio <= 0.0)
    r.refuse("physics.contact_damping_ratio", contact_damping_ratio, "must be > 0");
  r.throwIfAny();
}

void PlantParams::validateFor(const VehicleModel& vehicle) const {
  Refusals r("plant params");
  r.include([&] { validate(); });
  // The vehicle's values are used where the plant does not override them: they must meet the same floors.
  const double tau = rotorTimeConstant_s(vehicle);
  if (!(tau >= kMinRotorTimeConstant_s))
    r.refuse(rotor_time_constant_s ? "actuators.rotor_time_constant_s" : "rotor_groups.rotor_time_constant_s (vehicle)",
             tau, "must be >= 0.020 s (realism floor)");
  const double rate = tiltRateMax_rad_s(vehicle);
  if (!(rate > 0.0 && rate <= kMaxTiltRate_rad_s))
    r.refuse(tilt_rate_max_rad_s ? "actuators.tilt_rate_max_rad_s" : "tilt.rate_max_rad_s (vehicle)", rate,
             "must be in (0, pi] rad/s (realism ceiling)");
  const double delay = commandDelay_s(vehicle);
  if (!(delay >= kMinCommandDelay_s && delay <= 0.1))
    r.refuse(command_delay_s ? "actuators.command_delay_s" : "rotor_groups.command_delay_s (vehicle)", delay,
             "must be in [0.004, 0.1] s (realism floor)");
  r.throwIfAny();
}

std::array<double, kNumRotors> PlantParams::rotorThrustCoefficients(const VehicleModel& v) const {
  const double k_up = 2.0 * v.thrust_coefficient_n_s2 / (1.0 + coaxial_lower_thrust_ratio);  // rotor 0
  const double k_down = coaxial_lower_thrust_ratio * k_up;                                   // rotor 1
  std::array<double, kNumRotors> k{};
  for (int i = 0; i < kNumRotors; ++i) {
    double e = 0.0;  // the ideal plant draws nothing
    if (thrust_spread_rel > 0.0) {
      SeededStream stream(seed, kThrustSpreadStream, static_cast<std::uint64_t>(i));
      e = std::clamp(thrust_spread_rel * stream.normal(), -3.0 * thrust_spread_rel, 3.0 * thrust_spread_rel);
    }
    k[static_cast<std::size_t>(i)] =
        (i % kRotorsPerGroup == 0 ? k_up : k_down) * (1.0 + e) * (1.0 + thrust_coefficient_error);
  }
  return k;
}

PlantParams plantParamsFromYaml(const YAML::Node& root, const std::string& source) {
  YamlReader y(root, "plant params", source);
  PlantParams p;
  p.physics_dt_s = y.number("physics.dt_s");
  p.seed = static_cast<std::uint64_t>(y.integer("physics.seed", 0, 8999999999999999, "must be a non-negative integer"));
  p.contact_time_constant_s = y.number("physics.contact_time_constant_s");
  p.contact_damping_ratio = y.number("physics.contact_damping_ratio");
  p.com_offset_m = y.vector3("model_errors.com_offset_m");
  p.mass_error = y.number("model_errors.mass_error");
  p.inertia_error = y.number("model_errors.inertia_error");
  p.thrust_coefficient_error = y.number("model_errors.thrust_coefficient_error");
  p.rotor_time_constant_s = y.optionalNumber("actuators.rotor_time_constant_s");
  p.tilt_rate_max_rad_s = y.optionalNumber("actuators.tilt_rate_max_rad_s");
  p.command_delay_s = y.optionalNumber("actuators.command_delay_s");
  p.thrust_spread_rel = y.number("actuators.thrust_spread_rel");
  p.coaxial_lower_thrust_ratio = y.number("actuators.coaxial_lower_thrust_ratio");
  p.tilt_bandwidth_hz = y.optionalNumber("actuators.tilt_bandwidth_hz").value_or(0.0);
  p.tilt_damping_ratio = y.number("actuators.tilt_damping_ratio");
  p.tilt_deadband_deg = y.number("actuators.tilt_deadband_deg");
  p.drag_linear_n_s_m = y.number("aerodynamics.drag_linear_n_s_m");
  p.drag_quadratic_n_s2_m2 = y.number("aerodynamics.drag_quadratic_n_s2_m2");
  p.wind_mean_W_m_s = y.vector3("aerodynamics.wind_mean_m_s");
  p.wind_gust_amplitude_W_m_s = y.vector3("aerodynamics.wind_gust_amplitude_m_s");
  p.wind_gust_frequency_hz = y.number("aerodynamics.wind_gust_frequency_hz");
  p.odometry_rate_hz = y.number("odometry.rate_hz");
  readOdometry(y, p.odometry_noise);
  readTof(y, p.tof);
  if (y.has("ndt_sensor")) {
    YamlReader ndt = y.at("ndt_sensor");
    p.ndt_sensor = ndtSensorParamsFromYaml(ndt);
  } else {
    y.fail("ndt_sensor", "missing block (the NDT contact sensor)");
  }
  return y.checked(p);
}

PlantParams loadPlantParams(const std::string& path) {
  return plantParamsFromYaml(loadYamlFile(path, "plant params"), path);
}

}  // namespace omav_inspection
