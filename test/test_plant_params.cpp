// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

#include "omav_inspection/common/vehicle_model.h"
#include "omav_inspection/sim/plant_params.h"
#include "test_helpers.h"

namespace omav_inspection {
namespace {

using test::near;
using test::refusal;
using test::sourcePath;

const std::string kPlantYaml = "config/plant.yaml";

YAML::Node plantYaml() { return YAML::LoadFile(sourcePath(kPlantYaml)); }
VehicleModel vehicle() { return loadVehicleModel(sourcePath("config/vehicle.yaml")); }

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// The refusal of validate() for the ideal plant spoiled by `spoil`.
std::string refusalOf(const std::function<void(PlantParams&)>& spoil) {
  PlantParams p;
  spoil(p);
  return refusal([&] { p.validate(); });
}

TEST(PlantParams, ConfigFileReadsBack) {
  const PlantParams p = loadPlantParams(sourcePath(kPlantYaml));
  EXPECT_EQ(p.physics_dt_s, 0.0005);
  EXPECT_EQ(p.seed, 1u);
  EXPECT_EQ(p.contact_time_constant_s, 0.005);
  EXPECT_EQ(p.contact_damping_ratio, 4.0);
  EXPECT_TRUE(near(p.com_offset_m, Vector3(0.004, -0.003, -0.008), 0.0));
  EXPECT_EQ(p.mass_error, 0.03);
  EXPECT_EQ(p.inertia_error, 0.10);
  EXPECT_EQ(p.thrust_coefficient_error, -0.03);
  EXPECT_EQ(p.rotor_time_constant_s, std::optional<double>(0.035));  // slower than vehicle.yaml's 0.030 s
  EXPECT_EQ(p.tilt_rate_max_rad_s, std::nullopt);
  EXPECT_EQ(p.command_delay_s, std::optional<double>(0.006));  // later than vehicle.yaml's 0.004 s
  EXPECT_EQ(p.thrust_spread_rel, 0.02);
  EXPECT_EQ(p.coaxial_lower_thrust_ratio, 0.8);
  EXPECT_EQ(p.tilt_bandwidth_hz, 6.0);
  EXPECT_EQ(p.tilt_damping_ratio, 0.8);
  EXPECT_EQ(p.tilt_deadband_deg, 0.2);
  EXPECT_EQ(p.drag_linear_n_s_m, 0.5);
  EXPECT_EQ(p.drag_quadratic_n_s2_m2, 0.3);
  EXPECT_TRUE(near(p.wind_mean_W_m_s, Vector3::Zero(), 0.0));
  EXPECT_TRUE(near(p.wind_gust_amplitude_W_m_s, Vector3::Zero(), 0.0));
  EXPECT_EQ(p.wind_gust_frequency_hz, 0.0);
  EXPECT_EQ(p.odometry_rate_hz, 250.0);
}

TEST(PlantParams, ConfigFileReadsBackSensors) {
  const PlantParams p = loadPlantParams(sourcePath(kPlantYaml));
  const OdometryNoiseParams& o = p.odometry_noise;
  EXPECT_EQ(o.mode, EstimationMode::kExternal);
  EXPECT_EQ(o.external_position_std_m, 0.0005);
  EXPECT_EQ(o.external_attitude_std_rad, 0.0015);
  EXPECT_EQ(o.external_velocity_std_m_s, 0.005);
  EXPECT_EQ(o.external_omega_std_rad_s, 0.01);
  EXPECT_TRUE(near(o.onboard_position_drift_std_m, Vector3(0.01226, 0.01055, 0.00925), 0.0));
  EXPECT_EQ(o.onboard_position_drift_time_constant_s, 1.5);
  EXPECT_EQ(o.onboard_position_white_std_m, 0.001);
  EXPECT_EQ(o.onboard_yaw_drift_std_rad, 0.01285);
  EXPECT_EQ(o.onboard_roll_pitch_drift_std_rad, 0.004);
  EXPECT_EQ(o.onboard_attitude_drift_time_constant_s, 2.0);
  EXPECT_EQ(o.onboard_attitude_white_std_rad, 0.002);
  EXPECT_EQ(o.onboard_roll_pitch_bias_rad.x(), 0.0578);
  EXPECT_EQ(o.onboard_roll_pitch_bias_rad.y(), 0.0488);
  EXPECT_EQ(o.onboard_velocity_white_std_m_s, 0.003);
  EXPECT_EQ(o.onboard_omega_white_std_rad_s, 0.005);
  EXPECT_EQ(p.tof.width_px, 224);
  EXPECT_EQ(p.tof.height_px, 171);
  EXPECT_EQ(p.tof.fov_x_deg, 62.0);
  EXPECT_EQ(p.tof.fov_y_deg, 45.0);
  EXPECT_EQ(p.tof.range_min_m, 0.1);
  EXPECT_EQ(p.tof.range_max_m, 4.0);
  EXPECT_EQ(p.tof.depth_noise_rel, 0.01);
  EXPECT_EQ(p.tof.rate_hz, 45.0);
  EXPECT_EQ(p.tof.flying_pixel_depth_jump_m, 0.05);
  EXPECT_EQ(p.tof.outlier_fraction, 0.005);
  EXPECT_EQ(p.tof.grazing_min_cos, 0.1);
  EXPECT_TRUE(p.tof.see_own_body);
  EXPECT_EQ(p.tof.latency_s, 0.02);
  EXPECT_EQ(p.tof.cast_threads, 2);
}

TEST(PlantParams, ConfigFileReadsBackTheNdtSensor) {
  const NdtSensorParams n = loadPlantParams(sourcePath(kPlantYaml)).ndt_sensor;
  EXPECT_EQ(n.min_force_n, 0.8);
  EXPECT_EQ(n.dwell_s, 0.5);
  EXPECT_EQ(n.period_s, 0.5);
  EXPECT_EQ(n.noise_potential_mv, 4.0);
  EXPECT_EQ(n.noise_resistance_kohm, 0.5);
  EXPECT_EQ(n.reference_force_n, 1.5);
}

TEST(PlantParams, LoaderRequiresTheNdtSensorBlock) {
  YAML::Node root = plantYaml();
  root.remove("ndt_sensor");
  EXPECT_EQ(refusal([&] { plantParamsFromYaml(root, kPlantYaml); }),
            "plant params (config/plant.yaml): missing or malformed keys: ndt_sensor (missing block (the NDT contact "
            "sensor));");
  root = plantYaml();
  root["ndt_sensor"].remove("dwell_s");
  root["ndt_sensor"]["gain"] = 2.0;
  const std::string what = refusal([&] { plantParamsFromYaml(root, kPlantYaml); });
  EXPECT_TRUE(contains(what, "ndt_sensor.gain (unknown key (not read by the loader))")) << what;
  EXPECT_TRUE(contains(what, "ndt_sensor.dwell_s (missing or not a number)")) << what;
  root = plantYaml();
  root["ndt_sensor"]["reference_force_n"] = 0.5;  // validate() includes the sensor's refusal, its prefix kept
  EXPECT_EQ(refusal([&] { plantParamsFromYaml(root, "p.yaml"); }),
            "plant params (p.yaml): ndt sensor: ndt_sensor.reference_force_n = 0.5 is invalid: must be finite and >= "
            "ndt_sensor.min_force_n");
}

TEST(PlantParams, NullActuatorKeysTakeTheVehiclesValue) {
  const VehicleModel v = vehicle();
  YAML::Node nulls = plantYaml();
  for (const char* key : {"rotor_time_constant_s", "tilt_rate_max_rad_s", "command_delay_s", "tilt_bandwidth_hz"})
    nulls["actuators"][key] = YAML::Node(YAML::NodeType::Null);
  const PlantParams file = plantParamsFromYaml(nulls);
  EXPECT_EQ(file.rotorTimeConstant_s(v), 0.03);  // vehicle.yaml rotor_groups.rotor_time_constant_s
  EXPECT_EQ(file.tiltRateMax_rad_s(v), 3.0);     // vehicle.yaml tilt.rate_max_rad_s
  EXPECT_EQ(file.commandDelay_s(v), 0.004);      // vehicle.yaml rotor_groups.command_delay_s
  EXPECT_EQ(file.tilt_bandwidth_hz, 0.0);        // null: the pure rate limit
  YAML::Node root = plantYaml();
  root["actuators"]["rotor_time_constant_s"] = 0.05;
  root["actuators"]["tilt_rate_max_rad_s"] = 2.0;
  root["actuators"]["command_delay_s"] = 0.01;
  const PlantParams own = plantParamsFromYaml(root);
  EXPECT_EQ(own.rotor_time_constant_s, std::optional<double>(0.05));
  EXPECT_EQ(own.tilt_rate_max_rad_s, std::optional<double>(2.0));
  EXPECT_EQ(own.command_delay_s, std::optional<double>(0.01));
  EXPECT_EQ(own.rotorTimeConstant_s(v), 0.05);
  EXPECT_EQ(own.tiltRateMax_rad_s(v), 2.0);
  EXPECT_EQ(own.commandDelay_s(v), 0.01);
}

TEST(PlantParams, OtherValuesShowTheLoaderReadsThem) {
  YAML::Node root = plantYaml();  // values that differ from the struct defaults
  root["physics"]["seed"] = 42;
  root["odometry"]["mode"] = "onboard";
  root["aerodynamics"]["drag_linear_n_s_m"] = 0.7;
  root["aerodynamics"]["wind_mean_m_s"] = YAML::Load("[1.0, -2.0, 0.5]");
  root["aerodynamics"]["wind_gust_frequency_hz"] = 0.2;
  root["odometry"]["rate_hz"] = 100;
  root["actuators"]["thrust_spread_rel"] = 0.05;
  root["actuators"]["coaxial_lower_thrust_ratio"] = 0.7;
  root["actuators"]["tilt_bandwidth_hz"] = 0;  // 0 like null: the pure rate limit
  root["actuators"]["tilt_damping_ratio"] = 0.6;
  root["actuators"]["tilt_deadband_deg"] = 0.5;
  const PlantParams p = plantParamsFromYaml(root);
  EXPECT_EQ(p.thrust_spread_rel, 0.05);
  EXPECT_EQ(p.coaxial_lower_thrust_ratio, 0.7);
  EXPECT_EQ(p.tilt_bandwidth_hz, 0.0);
  EXPECT_EQ(p.tilt_damping_ratio, 0.6);
  EXPECT_EQ(p.tilt_deadband_deg, 0.5);
  EXPECT_EQ(p.seed, 42u);
  EXPECT_EQ(p.odometry_noise.mode, EstimationMode::kOnboard);
  EXPECT_EQ(p.drag_linear_n_s_m, 0.7);
  EXPECT_TRUE(near(p.wind_mean_W_m_s, Vector3(1.0, -2.0, 0.5), 0.0));
  EXPECT_EQ(p.wind_gust_frequency_hz, 0.2);
  EXPECT_EQ(p.odometry_rate_hz, 100.0);
}

// Rotor r of group g is downstream when it lies on the side its partner blows to: a rotor pushes air along -d_g
// (opposite to its thrust), so the rotor further along -d_g sits in the other's wake. From the geometry only.
int downstreamRotor(const VehicleModel& v, int g, double tilt_rad) {
  const Vector3 d = v.thrustAxis_B(g, tilt_rad);
  return d.dot(v.rotorPosition_B(g, 0, tilt_rad)) < d.dot(v.rotorPosition_B(g, 1, tilt_rad)) ? 0 : 1;
}

TEST(PlantParams, IdealRotorsHaveTheVehiclesThrustCoefficient) {
  const VehicleModel v = vehicle();
  PlantParams p;
  p.seed = 99;  // the ideal plant draws nothing, whatever the seed
  for (const double k : p.rotorThrustCoefficients(v)) EXPECT_EQ(k, v.thrust_coefficient_n_s2);
  p.thrust_coefficient_error = -0.03;
  for (const double k : p.rotorThrustCoefficients(v)) EXPECT_DOUBLE_EQ(k, 0.97e-5);
}

TEST(PlantParams, CoaxialLossKeepsTheGroupsMaximumThrust) {
  const VehicleModel v = vehicle();
  PlantParams p;
  p.coaxial_lower_thrust_ratio = 0.8;
  const auto k = p.rotorThrustCoefficients(v);
  const double w_max2 = v.rotor_speed_max_rad_s * v.rotor_speed_max_rad_s;
  for (int g = 0; g < kNumGroups; ++g) {
    for (const double tilt : {0.0, 1.2, -2.5}) {  // the wake side follows the axis: the same rotor at every tilt
      const int down = downstreamRotor(v, g, tilt), up = 1 - down;
      EXPECT_EQ(down, 1) << "group " << g << " tilt " << tilt;
      EXPECT_NEAR(k[2 * g + down] / k[2 * g + up], 0.8, 1e-15);
    }
    EXPECT_NEAR((k[2 * g] + k[2 * g + 1]) * w_max2, 20.0, 1e-12);  // Table I max_group_thrust, both rotors at w_max
    EXPECT_NEAR(k[2 * g], 2.0e-5 / 1.8, 1e-20);                    // hand: 2 k_f / (1 + 0.8)
  }
}

TEST(PlantParams, ThrustSpreadIsSeededGaussianAndClamped) {
  const VehicleModel v = vehicle();
  PlantParams p = loadPlantParams(sourcePath(kPlantYaml));
  p.coaxial_lower_thrust_ratio = 1.0;  // isolate the spread: e_i = k_i / (k_f (1 + error)) - 1
  const double sigma = p.thrust_spread_rel;
  ASSERT_EQ(sigma, 0.02);
  auto spread = [&](std::uint64_t seed) {
    PlantParams q = p;
    q.seed = seed;
    std::array<double, kNumRotors> e{};
    const auto k = q.rotorThrustCoefficients(v);
    for (int i = 0; i < kNumRotors; ++i)
      e[i] = k[i] / (v.thrust_coefficient_n_s2 * (1.0 + q.thrust_coefficient_error)) - 1.0;
    return e;
  };
  EXPECT_EQ(spread(1), spread(1));  // deterministic
  EXPECT_NE(spread(1), spread(2));
  // one airframe: 12 rotors, all different, within 3 sigma, sample std plausible (chi, 11 dof: > 99 % in the band)
  const auto one = spread(1);
  double sum2 = 0.0;
  for (int i = 0; i < kNumRotors; ++i) {
    EXPECT_LE(std::abs(one[i]), 3.0 * sigma + 1e-15);
    for (int j = 0; j < i; ++j) EXPECT_NE(one[i], one[j]);
    sum2 += one[i] * one[i];
  }
  const double std_one = std::sqrt(sum2 / kNumRotors);
  EXPECT_GT(std_one, 0.45 * sigma);
  EXPECT_LT(std_one, 1.55 * sigma);
  // many airframes: N(0, sigma) clamped at 3 sigma (std 0.9975 sigma), 68.3 % within 1 sigma (a uniform: 57.7 %)
  const int airframes = 1000;
  double sum = 0.0, squares = 0.0, largest = 0.0;
  int within_1sigma = 0;
  for (int a = 0; a < airframes; ++a) {
    for (const double e : spread(static_cast<std::uint64_t>(1000 + a))) {
      sum += e;
      squares += e * e;
      largest = std::max(largest, std::abs(e));
      within_1sigma += std::abs(e) <= sigma ? 1 : 0;
    }
  }
  const double n = airframes * kNumRotors;
  EXPECT_NEAR(sum / n, 0.0, 0.05 * sigma);  // 5.5 standard errors
  EXPECT_NEAR(std::sqrt(squares / n), 0.9975 * sigma, 0.03 * sigma);
  EXPECT_NEAR(within_1sigma / n, 0.683, 0.02);
  EXPECT_NEAR(largest, 3.0 * sigma, 1e-15);  // ~32 of 12000 draws beyond 3 sigma: clamped there
}

TEST(PlantParams, ValidateRefusesNamingFieldAndValue) {
  EXPECT_EQ(refusalOf([](PlantParams&) {}), "");
  EXPECT_EQ(refusalOf([](PlantParams& p) { p.physics_dt_s = 0.002; }),
            "plant params: physics.dt_s = 0.002 is invalid: must be in (0, 0.001] s for stiff contact");
  const std::pair<std::function<void(PlantParams&)>, std::string> cases[] = {
      {[](PlantParams& p) { p.physics_dt_s = 0.0; }, "physics.dt_s = 0 "},
      {[](PlantParams& p) { p.odometry_rate_hz = 3000.0; }, "odometry.rate_hz = 3000 "},  // > 1 / 0.0005 s
      {[](PlantParams& p) { p.odometry_noise.external_position_std_m = 2.0; }, "odometry.external.position_std_m = 2"},
      {[](PlantParams& p) { p.tof.width_px = 1; }, "tof.width_px = 1 "},
      {[](PlantParams& p) { p.tof.flying_pixel_depth_jump_m = -0.01; }, "tof.flying_pixel_depth_jump_m = -0.01"},
      {[](PlantParams& p) { p.tof.outlier_fraction = 0.6; }, "tof.outlier_fraction = 0.6"},
      {[](PlantParams& p) { p.tof.grazing_min_cos = 1.0; }, "tof.grazing_min_cos = 1 "},
      {[](PlantParams& p) { p.tof.latency_s = 0.03; }, "tof.latency_s = 0.03"},  // beyond one frame at 45 Hz
      {[](PlantParams& p) { p.tof.cast_threads = 0; }, "tof.cast_threads = 0"},
      {[](PlantParams& p) { p.com_offset_m.y() = 0.2; }, "model_errors.com_offset_m[1] = 0.2"},
      {[](PlantParams& p) { p.mass_error = 0.6; }, "model_errors.mass_error = 0.6"},
      {[](PlantParams& p) { p.inertia_error = -0.6; }, "model_errors.inertia_error = -0.6"},
      {[](PlantParams& p) { p.thrust_coefficient_error = NAN; }, "model_errors.thrust_coefficient_error = nan"},
      {[](PlantParams& p) { p.rotor_time_constant_s = 0.019; }, "actuators.rotor_time_constant_s = 0.019"},
      {[](PlantParams& p) { p.rotor_time_constant_s = INFINITY; }, "actuators.rotor_time_constant_s = inf"},
      {[](PlantParams& p) { p.tilt_rate_max_rad_s = 4.0; }, "actuators.tilt_rate_max_rad_s = 4 "},
      {[](PlantParams& p) { p.tilt_rate_max_rad_s = 0.0; }, "actuators.tilt_rate_max_rad_s = 0 "},
      {[](PlantParams& p) { p.command_delay_s = 0.003; }, "actuators.command_delay_s = 0.003"},
      {[](PlantParams& p) { p.command_delay_s = 0.2; }, "actuators.command_delay_s = 0.2"},
      {[](PlantParams& p) { p.thrust_spread_rel = -0.01; }, "actuators.thrust_spread_rel = -0.01"},
      {[](PlantParams& p) { p.thrust_spread_rel = 0.2; }, "actuators.thrust_spread_rel = 0.2 "},
      {[](PlantParams& p) { p.thrust_spread_rel = NAN; }, "actuators.thrust_spread_rel = nan"},
      {[](PlantParams& p) { p.coaxial_lower_thrust_ratio = 1.1; }, "actuators.coaxial_lower_thrust_ratio = 1.1"},
      {[](PlantParams& p) { p.coaxial_lower_thrust_ratio = 0.4; }, "actuators.coaxial_lower_thrust_ratio = 0.4"},
      {[](PlantParams& p) { p.tilt_bandwidth_hz = 0.3; }, "actuators.tilt_bandwidth_hz = 0.3"},
      {[](PlantParams& p) { p.tilt_bandwidth_hz = 60.0; }, "actuators.tilt_bandwidth_hz = 60 "},
      {[](PlantParams& p) { p.tilt_bandwidth_hz = -1.0; }, "actuators.tilt_bandwidth_hz = -1 "},
      {[](PlantParams& p) { p.tilt_bandwidth_hz = INFINITY; }, "actuators.tilt_bandwidth_hz = inf"},
      {[](PlantParams& p) { p.tilt_damping_ratio = 0.05; }, "actuators.tilt_damping_ratio = 0.05"},
      {[](PlantParams& p) { p.tilt_damping_ratio = NAN; }, "actuators.tilt_damping_ratio = nan"},
      {[](PlantParams& p) { p.tilt_deadband_deg = -0.1; }, "actuators.tilt_deadband_deg = -0.1"},
      {[](PlantParams& p) { p.tilt_deadband_deg = 6.0; }, "actuators.tilt_deadband_deg = 6 "},
      {[](PlantParams& p) { p.drag_linear_n_s_m = -0.1; }, "aerodynamics.drag_linear_n_s_m = -0.1"},
      {[](PlantParams& p) { p.drag_quadratic_n_s2_m2 = -0.1; }, "aerodynamics.drag_quadratic_n_s2_m2 = -0.1"},
      {[](PlantParams& p) { p.wind_mean_W_m_s.z() = NAN; }, "aerodynamics.wind_mean_m_s[2] = nan"},
      {[](PlantParams& p) { p.wind_gust_amplitude_W_m_s.x() = INFINITY; }, "wind_gust_amplitude_m_s[0] = inf"},
      {[](PlantParams& p) { p.wind_gust_frequency_hz = -1.0; }, "aerodynamics.wind_gust_frequency_hz = -1"},
      {[](PlantParams& p) { p.contact_time_constant_s = 0.0009; }, "physics.contact_time_constant_s = 0.0009"},
      {[](PlantParams& p) { p.contact_damping_ratio = 0.0; }, "physics.contact_damping_ratio = 0 "},
  };
  for (const auto& [spoil, expected] : cases) {
    const std::string msg = refusalOf(spoil);
    EXPECT_TRUE(contains(msg, expected)) << "expected '" << expected << "' in '" << msg << "'";
  }
}

TEST(PlantParams, ValidateReportsEveryRefusalAtOnce) {
  const std::string msg = refusalOf([](PlantParams& p) {
    p.physics_dt_s = 0.002;
    p.tof.width_px = 1;
    p.mass_error = 0.6;
  });
  EXPECT_EQ(msg,
            "plant params: physics.dt_s = 0.002 is invalid: must be in (0, 0.001] s for stiff contact; tof camera: "
            "tof.width_px = 1 is invalid: must be in [2, 4096]; model_errors.mass_error = 0.6 is invalid: relative "
            "error must be in [-0.5, 0.5]");
  VehicleModel fast = vehicle();
  fast.rotor_time_constant_s = 0.01;
  PlantParams p;
  p.mass_error = 0.9;
  const std::string both = refusal([&] { p.validateFor(fast); });
  EXPECT_TRUE(contains(both, "model_errors.mass_error = 0.9")) << both;
  EXPECT_TRUE(contains(both, "rotor_groups.rotor_time_constant_s (vehicle) = 0.01")) << both;
  EXPECT_EQ(both.rfind("plant params: model_errors", 0), 0u) << both;  // one prefix, not two
}

TEST(PlantParams, ValidateAcceptsTheBoundaries) {
  EXPECT_EQ(refusalOf([](PlantParams& p) {
              p.physics_dt_s = 0.001;
              p.contact_time_constant_s = 0.002;  // exactly 2 dt
              p.odometry_rate_hz = 1000.0;        // exactly the physics rate
              p.rotor_time_constant_s = 0.020;
              p.tilt_rate_max_rad_s = kMaxTiltRate_rad_s;
              p.command_delay_s = 0.004;
              p.mass_error = -0.5;
              p.com_offset_m = Vector3(0.1, -0.1, 0.1);
              p.thrust_spread_rel = 0.1;
              p.coaxial_lower_thrust_ratio = 0.5;
              p.tilt_bandwidth_hz = 0.5;
              p.tilt_damping_ratio = 0.1;
              p.tilt_deadband_deg = 5.0;
            }),
            "");
  EXPECT_EQ(refusalOf([](PlantParams& p) {
              p.tilt_bandwidth_hz = 50.0;
              p.tilt_damping_ratio = 5.0;
              p.coaxial_lower_thrust_ratio = 1.0;
            }),
            "");
  EXPECT_EQ(refusalOf([](PlantParams& p) { p.command_delay_s = 0.1; }), "");
}

TEST(PlantParams, ValidateForChecksTheVehiclesValuesWhereThePlantHasNone) {
  const VehicleModel v = vehicle();
  auto refusalFor = [](const PlantParams& p, const VehicleModel& veh) { return refusal([&] { p.validateFor(veh); }); };
  EXPECT_EQ(refusalFor(PlantParams(), v), "");
  VehicleModel fast = v;
  fast.rotor_time_constant_s = 0.01;
  EXPECT_EQ(refusalFor(PlantParams(), fast),
            "plant params: rotor_groups.rotor_time_constant_s (vehicle) = 0.01 is invalid: must be >= 0.020 s "
            "(realism floor)");
  PlantParams slow_plant;
  slow_plant.rotor_time_constant_s = 0.05;  // the plant's own value wins over the vehicle's
  EXPECT_EQ(refusalFor(slow_plant, fast), "");
  VehicleModel quick_servo = v;
  quick_servo.tilt_rate_max_rad_s = 4.0;
  EXPECT_TRUE(contains(refusalFor(PlantParams(), quick_servo), "tilt.rate_max_rad_s (vehicle) = 4 "));
  PlantParams slow_servo;
  slow_servo.tilt_rate_max_rad_s = 2.5;
  EXPECT_EQ(refusalFor(slow_servo, quick_servo), "");
  VehicleModel instant = v;
  instant.command_delay_s = 0.002;
  EXPECT_TRUE(contains(refusalFor(PlantParams(), instant), "rotor_groups.command_delay_s (vehicle) = 0.002"));
  PlantParams late;
  late.command_delay_s = 0.008;
  EXPECT_EQ(refusalFor(late, instant), "");
  PlantParams bad_own;  // validateFor includes validate()
  bad_own.mass_error = 0.9;
  EXPECT_TRUE(contains(refusalFor(bad_own, v), "model_errors.mass_error = 0.9"));
}

TEST(PlantParams, LoaderReportsEveryProblemAtOnceWithTheSource) {
  YAML::Node root = plantYaml();
  root["physics"].remove("dt_s");
  root["physics"]["seed"] = 1.5;
  root["actuators"].remove("command_delay_s");  // absent is not null
  root["odometry"]["mode"] = "gps";
  root["odometry"]["onboard"].remove("yaw_drift_std_rad");
  root["odometry"]["onboard"]["roll_pitch_bias_rad"] = YAML::Load("[0.05, 0.04, 0.0]");
  root["tof"]["width_px"] = "wide";
  EXPECT_EQ(refusal([&] { plantParamsFromYaml(root, kPlantYaml); }),
            "plant params (config/plant.yaml): missing or malformed keys: physics.dt_s (missing or not a number);"
            " physics.seed (must be a non-negative integer); actuators.command_delay_s (missing or not a number);"
            " odometry.mode (must be 'external' or 'onboard', got 'gps'); odometry.onboard.yaw_drift_std_rad"
            " (missing or not a number); odometry.onboard.roll_pitch_bias_rad (needs a list of 2 numbers);"
            " tof.width_px (not a number: 'wide');");
  YAML::Node negative = plantYaml();
  negative["physics"]["seed"] = -3;
  EXPECT_TRUE(contains(refusal([&] { plantParamsFromYaml(negative); }), "physics.seed (must be a non-negative"));
}

TEST(PlantParams, LoaderRequiresTheActuatorRealismKeys) {
  YAML::Node root = plantYaml();
  root["actuators"].remove("thrust_spread_rel");
  root["actuators"].remove("tilt_bandwidth_hz");  // absent is not null
  root["actuators"]["tilt_deadband_deg"] = "small";
  const std::string what = refusal([&] { plantParamsFromYaml(root, kPlantYaml); });
  EXPECT_TRUE(contains(what, "actuators.thrust_spread_rel (missing or not a number)")) << what;
  EXPECT_TRUE(contains(what, "actuators.tilt_bandwidth_hz (missing or not a number)")) << what;
  EXPECT_TRUE(contains(what, "actuators.tilt_deadband_deg (not a number: 'small')")) << what;
  root = plantYaml();
  root["actuators"]["coaxial_lower_thrust_ratio"] = 1.2;
  EXPECT_TRUE(contains(refusal([&] { plantParamsFromYaml(root, kPlantYaml); }),
                       "plant params (config/plant.yaml): actuators.coaxial_lower_thrust_ratio = 1.2 is invalid"));
}

TEST(PlantParams, LoaderValidatesNamingTheSource) {
  YAML::Node root = plantYaml();
  root["model_errors"]["mass_error"] = 0.7;
  EXPECT_EQ(refusal([&] { plantParamsFromYaml(root, kPlantYaml); }),
            "plant params (config/plant.yaml): model_errors.mass_error = 0.7 is invalid: relative error must be in "
            "[-0.5, 0.5]");
  root = plantYaml();
  root["actuators"]["rotor_time_constant_s"] = 0.01;
  EXPECT_TRUE(contains(refusal([&] { plantParamsFromYaml(root, kPlantYaml); }),
                       "plant params (config/plant.yaml): actuators.rotor_time_constant_s = 0.01 is invalid"));
  root = plantYaml();
  root["tof"]["rate_hz"] = 0;  // another module's refusal keeps its own prefix behind the context
  EXPECT_EQ(refusal([&] { plantParamsFromYaml(root, "p.yaml"); }),
            "plant params (p.yaml): tof camera: tof.rate_hz = 0 is invalid: must be in (0, 1000]");
  const std::string missing = sourcePath("config/no_such_plant.yaml");
  EXPECT_EQ(refusal([&] { loadPlantParams(missing); }).rfind("plant params: cannot read '" + missing + "'", 0), 0u);
}

TEST(PlantParams, LoaderRequiresTheTofArtefactKeys) {
  YAML::Node root = plantYaml();
  root["tof"].remove("flying_pixel_depth_jump_m");
  root["tof"].remove("outlier_fraction");
  root["tof"]["grazing_min_cos"] = "steep";
  root["tof"]["see_own_body"] = 1.5;
  const std::string what = refusal([&] { plantParamsFromYaml(root, kPlantYaml); });
  EXPECT_TRUE(contains(what, "tof.flying_pixel_depth_jump_m (missing or not a number)")) << what;
  EXPECT_TRUE(contains(what, "tof.outlier_fraction (missing or not a number)")) << what;
  EXPECT_TRUE(contains(what, "tof.grazing_min_cos (not a number: 'steep')")) << what;
  EXPECT_TRUE(contains(what, "tof.see_own_body (missing or not true/false)")) << what;
}

TEST(PlantParams, FractionalPixelsAndAnAbsurdSeedAreRefused) {
  YAML::Node root = YAML::LoadFile(sourcePath("config/plant.yaml"));
  root["tof"]["width_px"] = 224.7;
  root["physics"]["seed"] = ".inf";
  const std::string what = refusal([&] { plantParamsFromYaml(root, "plant.yaml"); });
  EXPECT_NE(what.find("tof.width_px (must be a whole number of pixels)"), std::string::npos) << what;
  EXPECT_NE(what.find("physics.seed (must be a non-negative integer)"), std::string::npos) << what;
}

}  // namespace
}  // namespace omav_inspection
