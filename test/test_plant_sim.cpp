// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "omav_inspection/allocation/allocator.h"
#include "omav_inspection/common/vehicle_model.h"
#include "omav_inspection/sim/mjcf_builder.h"
#include "omav_inspection/sim/plant_params.h"
#include "omav_inspection/sim/plant_sim.h"
#include "omav_inspection/sim/scene.h"
#include "test_helpers.h"

namespace omav_inspection {
namespace {

using test::near;
using test::sourcePath;

constexpr double kSample_s = 0.004;  // [s] 250 Hz control sample

VehicleModel vehicle() { return loadVehicleModel(sourcePath("config/vehicle.yaml")); }
Scene scene(const std::string& name) { return loadScene(sourcePath("config/scenes/" + name + ".yaml")); }

// Ideal plant: no noise-relevant settings matter for ground truth, no model errors.
PlantParams idealParams() { return PlantParams(); }

std::string refusal(const PlantParams& p, const VehicleModel& v) {
  return test::refusal([&] { p.validateFor(v); });
}

// Holds `command` for `duration_s`, re-sent every control sample like the allocator does.
void hold(PlantSim& sim, const ActuatorState& command, double duration_s) {
  const int samples = static_cast<int>(std::lround(duration_s / kSample_s));
  for (int k = 0; k < samples; ++k) {
    sim.setCommand(command);
    sim.step(kSample_s);
  }
}

TEST(PlantSim, ConfigFilesLoadAndBuild) {
  const VehicleModel v = vehicle();
  const PlantParams p = loadPlantParams(sourcePath("config/plant.yaml"));
  EXPECT_EQ(p.tof.width_px, 224);
  EXPECT_FALSE(p.rotor_time_constant_s.has_value());
  for (const char* name : {"free_flight", "whiteboard", "concrete_block", "ceiling_vault"}) {
    const Scene s = scene(name);
    PlantSim sim(v, p, s);
    EXPECT_TRUE(near(sim.groundTruth().position_W, s.start_position_W_m, 1e-12)) << name;
    EXPECT_EQ(sim.model()->ngeom, 9 + (s.ground ? 1 : 0) + static_cast<int>(s.surfaces.size())) << name;
  }
  // the vault's lowest point is at 4.0 m: a ray straight up from the start hits it at 4.0 - 2.5
  PlantSim sim(v, p, scene("ceiling_vault"));
  const mjtNum start[3] = {0.0, 0.0, 2.5}, up[3] = {0.0, 0.0, 1.0};
  int geom = -1;
  EXPECT_NEAR(mj_ray(sim.model(), sim.data(), start, up, nullptr, 1, sim.vehicleBodyId(), &geom), 1.5, 1e-9);
}

TEST(PlantSim, InvalidParamsAreRefusedNamingTheField) {
  const VehicleModel v = vehicle();
  PlantParams p;
  p.physics_dt_s = 0.01;
  EXPECT_NE(refusal(p, v).find("physics.dt_s"), std::string::npos) << refusal(p, v);
  p = PlantParams();
  p.rotor_time_constant_s = 0.01;
  EXPECT_NE(refusal(p, v).find("actuators.rotor_time_constant_s"), std::string::npos) << refusal(p, v);
  p = PlantParams();
  p.tilt_rate_max_rad_s = 4.0;
  EXPECT_NE(refusal(p, v).find("tilt_rate_max_rad_s"), std::string::npos);
  p = PlantParams();
  p.command_delay_s = 0.001;
  EXPECT_NE(refusal(p, v).find("command_delay_s"), std::string::npos);
  VehicleModel fast = v;  // the vehicle's own value must meet the floor too when the plant does not override it
  fast.rotor_time_constant_s = 0.01;
  EXPECT_NE(refusal(PlantParams(), fast).find("rotor_groups.rotor_time_constant_s"), std::string::npos);
  EXPECT_THROW(PlantSim(fast, PlantParams(), scene("free_flight")), std::invalid_argument);
  EXPECT_EQ(refusal(PlantParams(), v), "");
}

TEST(PlantSim, KnownThrustGivesKnownAcceleration) {
  const VehicleModel v = vehicle();
  PlantParams p = idealParams();
  p.drag_linear_n_s_m = 0.0;
  p.drag_quadratic_n_s2_m2 = 0.0;
  Scene s = scene("free_flight");
  PlantSim sim(v, p, s);
  ActuatorState idle;
  idle.rotor_speed_rad_s.setConstant(v.rotor_speed_min_rad_s);
  const Vector3 start(0.0, 0.0, 3.0);
  sim.reset(start, 0.3, idle);
  const double thrust = kNumRotors * v.thrust_coefficient_n_s2 * std::pow(v.rotor_speed_min_rad_s, 2);
  const double a_expected = (thrust - v.mass_kg * v.gravity_m_s2) / v.mass_kg;
  hold(sim, idle, 0.5);
  const OdometrySample gt = sim.groundTruth();
  ASSERT_NEAR(gt.t, 0.5, 1e-12);
  const Vector3 v_W = gt.q_WB * gt.velocity_B;
  EXPECT_NEAR(v_W.z() / gt.t, a_expected, 1e-3 * v.gravity_m_s2);
  // semi-implicit Euler: z_n = z_0 + a dt^2 n (n + 1) / 2
  const double n = static_cast<double>(sim.stepCount()), dt = sim.physicsDt();
  EXPECT_NEAR(gt.position_W.z() - start.z(), a_expected * dt * dt * n * (n + 1.0) / 2.0, 1e-6);
  EXPECT_TRUE(near(gt.position_W.head<2>(), start.head<2>(), 1e-9));
  EXPECT_TRUE(near(gt.omega_B, Vector3::Zero(), 1e-9));
}

TEST(PlantSim, OpenLoopHoverWithTheAllocatorsCommand) {
  const VehicleModel v = vehicle();
  Allocator::Params ap;
  ap.rate_limit = false;
  Allocator allocator(v, ap);
  Wrench hover_B = Wrench::Zero();
  hover_B[2] = v.mass_kg * v.gravity_m_s2;
  const ActuatorState command = allocator.allocate(hover_B, kSample_s).command;
  const ActuatorState by_hand = nominalHoverCommand(v);
  EXPECT_TRUE(near(command.rotor_speed_rad_s, by_hand.rotor_speed_rad_s, 1e-6));
  EXPECT_TRUE(near(command.tilt_rad, by_hand.tilt_rad, 1e-9));

  PlantSim sim(v, idealParams(), scene("free_flight"));
  const Vector3 start(0.2, -0.1, 1.5);
  sim.reset(start, 0.7, command);
  const Quaternion q0 = sim.groundTruth().q_WB;
  hold(sim, command, 3.0);
  const OdometrySample gt = sim.groundTruth();
  EXPECT_LT((gt.position_W - start).norm(), 0.01);
  EXPECT_LT(q0.angularDistance(gt.q_WB), 1e-3);
  EXPECT_LT(gt.velocity_B.norm(), 0.01);
}

TEST(PlantSim, ActuatorWrenchEqualsTheAllocationForwardModel) {
  const VehicleModel v = vehicle();
  PlantSim sim(v, idealParams(), scene("free_flight"));
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> speed(v.rotor_speed_min_rad_s, v.rotor_speed_max_rad_s);
  std::uniform_real_distribution<double> angle(-3.14159, 3.14159);
  for (int trial = 0; trial < 100; ++trial) {
    ActuatorState s;
    for (int i = 0; i < kNumRotors; ++i) s.rotor_speed_rad_s[i] = speed(rng);
    for (int g = 0; g < kNumGroups; ++g) s.tilt_rad[g] = angle(rng);
    sim.reset(Vector3(angle(rng), angle(rng), 2.0), angle(rng), s);
    const Wrench expected = forwardWrench(v, s);
    const double scale = expected.norm();
    EXPECT_TRUE(near(sim.actuatorWrench_B(), expected, 1e-9 * scale)) << "trial " << trial;
  }
}

TEST(PlantSim, ThrustCoefficientErrorScalesThePlantsThrust) {
  const VehicleModel v = vehicle();
  PlantParams p = idealParams();
  p.thrust_coefficient_error = -0.05;
  PlantSim sim(v, p, scene("free_flight"));
  const ActuatorState hover = nominalHoverCommand(v);
  sim.reset(Vector3(0, 0, 2), 0.0, hover);
  EXPECT_NEAR(sim.actuatorWrench_B()[2], 0.95 * v.mass_kg * v.gravity_m_s2, 1e-9);
}

TEST(PlantSim, CommandDelayRotorLagAndTiltRate) {
  const VehicleModel v = vehicle();
  PlantSim sim(v, idealParams(), scene("free_flight"));
  const ActuatorState hover = nominalHoverCommand(v);
  ActuatorState command = hover;
  command.rotor_speed_rad_s.setConstant(800.0);
  command.tilt_rad.setConstant(1.0);
  command.tilt_rad[0] = 100.0;  // beyond the travel: clamped
  sim.setCommand(command);
  sim.step(v.command_delay_s - 0.0005);
  EXPECT_TRUE(near(sim.actuatorState().rotor_speed_rad_s, hover.rotor_speed_rad_s, 1e-12));
  EXPECT_EQ(sim.actuatorState().tilt_rad[1], 0.0);
  const double t_active = sim.time() + 0.0005;  // the command is active from this step on
  sim.step(v.rotor_time_constant_s);
  // first order: after one time constant 1 - 1/e of the step is covered (the active step itself updates too)
  const double elapsed = sim.time() - t_active;
  const double w0 = hover.rotor_speed_rad_s[0];
  EXPECT_NEAR(sim.actuatorState().rotor_speed_rad_s[0],
              800.0 + (w0 - 800.0) * std::exp(-elapsed / v.rotor_time_constant_s), 1e-9);
  EXPECT_NEAR(sim.actuatorState().tilt_rad[1], v.tilt_rate_max_rad_s * elapsed, 1e-9);
  EXPECT_EQ(sim.activeCommand().tilt_rad[0], v.tilt_max_rad);
  EXPECT_EQ(sim.activeCommand().tilt_rad[1], 1.0);
  sim.step(0.4);
  EXPECT_NEAR(sim.actuatorState().tilt_rad[1], 1.0, 1e-12);
  EXPECT_EQ(sim.instabilityCount(), 0);
}

TEST(PlantSim, OdometryTwistIsInTheBodyFrame) {
  const VehicleModel v = vehicle();
  PlantParams p = idealParams();
  p.drag_linear_n_s_m = 0.0;
  p.drag_quadratic_n_s2_m2 = 0.0;
  PlantSim sim(v, p, scene("free_flight"));
  const ActuatorState hover = nominalHoverCommand(v);
  sim.reset(Vector3(0, 0, 2), 1.5707963267948966, hover);  // yaw 90 deg: x_W = -y_B
  Disturbance push;
  push.force = Vector3(4.75, 0.0, 0.0);  // 1 m/s^2 along x_W
  push.frame = Disturbance::kWorld;
  push.hold_s = 10.0;
  sim.addDisturbance(push);
  hold(sim, hover, 0.5);
  const OdometrySample a = sim.groundTruth();
  EXPECT_TRUE(near(a.velocity_B, Vector3(0.0, -0.5, 0.0), 1e-3));
  sim.step(0.0005);
  const OdometrySample b = sim.groundTruth();
  EXPECT_TRUE(near((b.position_W - a.position_W) / 0.0005, b.q_WB * b.velocity_B, 1e-9));
  EXPECT_TRUE(near(sim.disturbanceWrench_B().head<3>(), Vector3(0.0, -4.75, 0.0), 1e-6));
  push.ramp_s = -1.0;
  EXPECT_THROW(sim.addDisturbance(push), std::invalid_argument);
}

TEST(PlantSim, RestingOnTheGroundTheContactCarriesTheWeight) {
  const VehicleModel v = vehicle();
  PlantSim sim(v, idealParams(), scene("free_flight"));
  ActuatorState idle;
  idle.rotor_speed_rad_s.setConstant(v.rotor_speed_min_rad_s);
  sim.reset(Vector3(0, 0, 0.13), 0.0, idle);
  hold(sim, idle, 1.5);
  const double idle_thrust = kNumRotors * v.thrust_coefficient_n_s2 * std::pow(v.rotor_speed_min_rad_s, 2);
  const Wrench ext = sim.externalWrench_B();
  EXPECT_NEAR(ext[2], v.mass_kg * v.gravity_m_s2 - idle_thrust, 0.01 * v.mass_kg * v.gravity_m_s2);
  EXPECT_LT(ext.head<2>().norm(), 0.05);
  EXPECT_LT(sim.groundTruth().velocity_B.norm(), 1e-3);
}

TEST(PlantSim, PushAgainstTheWhiteboardMeasuresThePush) {
  const VehicleModel v = vehicle();  // phi_t = 90: z_t = x_b
  ASSERT_NEAR(v.tool_pitch_rad, 1.5707963267948966, 1e-12);
  PlantSim sim(v, idealParams(), scene("whiteboard"));
  const ActuatorState hover = nominalHoverCommand(v);
  const double gap = 0.002;  // [m] tip sphere to board at start
  sim.reset(Vector3(1.0 - v.tool_length_m - v.tool_tip_radius_m - gap, 0.0, 1.2), 0.0, hover);
  Disturbance push;
  push.force = Vector3(10.0, 0.0, 0.0);  // [N] along +x_W at O_b
  push.frame = Disturbance::kWorld;
  push.ramp_s = 0.3;
  push.hold_s = 10.0;
  sim.addDisturbance(push);
  hold(sim, hover, 1.5);
  Wrench mean_T = Wrench::Zero(), mean_ext = Wrench::Zero();
  const int n = 100;
  for (int k = 0; k < n; ++k) {
    hold(sim, hover, kSample_s);
    mean_T += sim.contactWrench_T() / n;
    mean_ext += sim.externalWrench_B() / n;
  }
  EXPECT_NEAR(mean_T[5 - 3], -10.0, 0.5);  // the wall pushes back along -z_t
  EXPECT_LT(mean_T.segment<2>(0).norm(), 0.2);
  EXPECT_TRUE(near(mean_ext.head<3>(), Vector3::Zero(), 0.2));  // push and wall cancel at rest
  EXPECT_TRUE(near(sim.disturbanceWrench_B(), (Wrench() << 10, 0, 0, 0, 0, 0).finished(), 1e-6));
  EXPECT_LT(sim.groundTruth().velocity_B.norm(), 0.01);
}

TEST(PlantSim, SameSeedRunsAreBitIdentical) {
  const VehicleModel v = vehicle();
  auto run = [&](std::uint64_t seed) {
    PlantParams p = loadPlantParams(sourcePath("config/plant.yaml"));  // with model errors
    p.odometry_noise.mode = EstimationMode::kOnboard;
    p.seed = seed;
    PlantSim sim(v, p, scene("free_flight"));
    Disturbance pull;
    pull.force = Vector3(3.0, -2.0, 1.0);
    pull.at_tool_tip = true;
    pull.frame = Disturbance::kBody;
    pull.start_s = 0.5;
    pull.ramp_s = 0.2;
    pull.hold_s = 0.5;
    sim.addDisturbance(pull);
    OdometrySample last;
    for (int k = 0; k < 500; ++k) {
      last = sim.measureOdometry();
      sim.setCommand(nominalHoverCommand(v));
      sim.step(kSample_s);
    }
    return std::make_pair(sim.groundTruth(), last);
  };
  const auto a = run(7), b = run(7), c = run(8);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(a.first.position_W[i], b.first.position_W[i]);
    EXPECT_EQ(a.second.position_W[i], b.second.position_W[i]);
    EXPECT_EQ(a.second.velocity_B[i], b.second.velocity_B[i]);
  }
  EXPECT_EQ(a.second.q_WB.coeffs(), b.second.q_WB.coeffs());
  EXPECT_EQ(a.first.position_W, c.first.position_W);  // the seed drives only the noise
  EXPECT_NE(a.second.position_W, c.second.position_W);
  EXPECT_GT((a.first.position_W - Vector3(0, 0, 1)).norm(), 0.01);  // the pull and the model errors moved it
}

}  // namespace
}  // namespace omav_inspection
