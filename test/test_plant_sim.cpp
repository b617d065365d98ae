// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "omav_inspection/allocation/allocator.h"
#include "omav_inspection/allocation/forward_model.h"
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
  EXPECT_EQ(p.rotor_time_constant_s, std::optional<double>(0.035));  // the plant is not the stack's model
  for (const char* name : {"free_flight", "whiteboard", "concrete_block", "ceiling_vault"}) {
    const Scene s = scene(name);
    PlantSim sim(v, p, s);
    EXPECT_TRUE(near(sim.groundTruth().position_W, s.start_position_W_m, 1e-12)) << name;
    // hull, 6 rotor groups, 3 landing-gear legs, arm, tip
    EXPECT_EQ(sim.model()->ngeom, 12 + (s.ground ? 1 : 0) + static_cast<int>(s.surfaces.size())) << name;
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
  sim.reset(Vector3(0, 0, kLandingGearHeight_m), 0.0, idle);  // standing on its landing gear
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
  Vector3 mean_board = Vector3::Zero();
  const int board = sim.surfaceGeomId("whiteboard");
  const int n = 100;
  for (int k = 0; k < n; ++k) {
    hold(sim, hover, kSample_s);
    mean_T += sim.contactWrench_T() / n;
    mean_ext += sim.externalWrench_B() / n;
    mean_board += sim.forceOnSurface_W(board) / n;
  }
  EXPECT_NEAR(mean_T[5 - 3], -10.0, 0.5);  // the wall pushes back along -z_t
  EXPECT_TRUE(near(mean_board, Vector3(10.0, 0.0, 0.0), 0.5)) << "the board feels the push: " << mean_board.transpose();
  EXPECT_THROW(sim.surfaceGeomId("hull"), std::invalid_argument) << "a vehicle geom is not a surface";
  EXPECT_THROW(sim.surfaceGeomId("no_such_wall"), std::invalid_argument);
  EXPECT_LT(mean_T.segment<2>(0).norm(), 0.2);
  EXPECT_TRUE(near(mean_ext.head<3>(), Vector3::Zero(), 0.2));  // push and wall cancel at rest
  EXPECT_TRUE(near(sim.disturbanceWrench_B(), (Wrench() << 10, 0, 0, 0, 0, 0).finished(), 1e-6));
  EXPECT_LT(sim.groundTruth().velocity_B.norm(), 0.01);
}

// The board's friction is the plant's Coulomb model (condim 1 in MuJoCo, PlantSim::computeSurfaceFriction): a
// tip pushed with 2 N and dragged sideways beyond mu N slides with a continuous contact and a friction of mu N
// against its slip (mu 0.3, config/scenes/whiteboard.yaml); dragged below mu N it sticks. MuJoCo's own friction
// cone touched one physics step in ten at 30 N here.
TEST(PlantSim, SlidingOnTheWhiteboardIsCoulombFriction) {
  // phi_t = 90: z_t = x_b, y_t = y_b. A vehicle that cannot turn (1000x the inertia): without an attitude
  // controller the real one would pivot about a sticking tip, here the tip carries the whole drag
  VehicleModel v = vehicle();
  v.inertia_kg_m2 *= 1000.0;
  const double mu = 0.3;
  for (const double drag_n : {1.5, 0.3}) {  // beyond and below mu N = 0.6 N
    PlantSim sim(v, idealParams(), scene("whiteboard"));
    const ActuatorState hover = nominalHoverCommand(v);
    sim.reset(Vector3(1.0 - v.tool_length_m - v.tool_tip_radius_m - 0.001, 0.0, 1.2), 0.0, hover);
    Disturbance push;
    push.force = Vector3(2.0, drag_n, 0.0);  // [N] world, at O_b: into the board and along it
    push.frame = Disturbance::kWorld;
    push.ramp_s = 0.1;
    push.hold_s = 10.0;
    sim.addDisturbance(push);
    hold(sim, hover, 0.3);
    const auto tip_y = [&] { return sim.groundTruth().position_W.y() + (sim.groundTruth().q_WB * v.toolTip_B()).y(); };
    const double y0 = tip_y();
    double worst_ratio = 0.0, least_push = 1e9, worst_board = 0.0;
    const int board = sim.surfaceGeomId("whiteboard");
    for (int k = 0; k < 100; ++k) {  // 0.4 s at 250 Hz
      hold(sim, hover, kSample_s);
      const Wrench w_T = sim.contactWrench_T();
      // the board feels the opposite of what the tip feels (z_t = x_W, y_t = y_W at phi_t = 90, yaw 0)
      const Vector3 on_board = sim.forceOnSurface_W(board);
      worst_board = std::max(worst_board, (on_board + Vector3(w_T[2], w_T[1], -w_T[0])).norm());
      const double normal = -w_T[2], friction = w_T.segment<2>(0).norm();
      least_push = std::min(least_push, normal);
      if (drag_n > 1.0) {
        worst_ratio = std::max(worst_ratio, std::abs(friction / normal - mu));
        EXPECT_LT(w_T[1], 0.0) << "friction along -y_t, against the slide";
      }
    }
    EXPECT_GT(least_push, 1.0) << "the contact is kept at every sample, drag " << drag_n << " N";
    EXPECT_LT(worst_board, 1e-3) << "the board's force is the tip's contact and friction, reversed";
    if (drag_n > 1.0) {
      EXPECT_LT(worst_ratio, 0.02) << "friction = mu N while sliding";
      EXPECT_GT(tip_y() - y0, 0.01) << "the tip slides";
    } else {
      EXPECT_LT(std::abs(tip_y() - y0), 0.002) << "the tip sticks below mu N";
    }
  }
}

// ---- the plant is another machine than the stack's model ----

TEST(PlantSim, RotorStepFollowsThePlantsOwnLagAfterItsOwnDelay) {
  const VehicleModel v = vehicle();
  PlantParams p = idealParams();
  p.rotor_time_constant_s = 0.035;  // config/plant.yaml; vehicle.yaml (the stack): 0.030 s, 0.004 s
  p.command_delay_s = 0.006;
  PlantSim sim(v, p, scene("free_flight"));
  const ActuatorState hover = nominalHoverCommand(v);
  sim.reset(Vector3(0, 0, 20), 0.0, hover);
  ActuatorState command = hover;
  command.rotor_speed_rad_s.setConstant(1000.0);
  sim.setCommand(command);
  const double w0 = hover.rotor_speed_rad_s[0], dt = sim.physicsDt();  // 623 rad/s
  double w_at_41ms = 0.0;
  for (int n = 1; n <= 400; ++n) {  // 0.2 s
    sim.step(dt);
    const double t = n * dt, w = sim.actuatorState().rotor_speed_rad_s[5];
    if (n <= 12)  // 6 ms: nothing yet
      EXPECT_EQ(w, w0) << "t = " << t;
    else  // closed form of the first-order lag: 1 - exp(-(t - 6 ms) / 35 ms) of the step
      EXPECT_NEAR(w, 1000.0 + (w0 - 1000.0) * std::exp(-(t - 0.006) / 0.035), 1e-9) << "t = " << t;
    if (n == 82) w_at_41ms = w;
  }
  // one plant time constant after the plant's delay, the stack's model (30 ms, 4 ms) expects 7.7 % of the step
  // more: (1 - exp(-37/30)) - (1 - exp(-1)) = 0.0766
  const double model = 1000.0 + (w0 - 1000.0) * std::exp(-(0.041 - 0.004) / 0.030);
  EXPECT_GT(model - w_at_41ms, 0.07 * (1000.0 - w0));
}

// A failed rotor (issue 16) ignores its command and spins down with the plant's time constant: after n physics
// steps w0 exp(-n dt / tau) by the closed form of the lag; its partner and the others follow their commands; it
// restarts on restoreRotor; a bad index is refused.
TEST(PlantSim, AFailedRotorSpinsDownWithTheRotorTimeConstant) {
  const VehicleModel v = vehicle();
  PlantParams p = idealParams();
  p.rotor_time_constant_s = 0.035;
  PlantSim sim(v, p, scene("free_flight"));
  const ActuatorState hover = nominalHoverCommand(v);
  sim.reset(Vector3(0, 0, 20), 0.0, hover);
  EXPECT_THROW(sim.failRotor(12, 0.0), std::invalid_argument);
  EXPECT_THROW(sim.failRotor(-1, 0.0), std::invalid_argument);
  EXPECT_THROW(sim.failRotor(3, std::nan("")), std::invalid_argument);
  const double dt = sim.physicsDt(), w0 = hover.rotor_speed_rad_s[4];
  sim.failRotor(4, 0.01);  // 20 physics steps from now
  EXPECT_FALSE(sim.rotorFailed(4));
  for (int n = 1; n <= 220; ++n) {  // 0.11 s
    sim.setCommand(hover);
    sim.step(dt);
    const ActuatorState a = sim.actuatorState();
    const int down = std::max(0, n - 20);  // steps since the failure
    EXPECT_NEAR(a.rotor_speed_rad_s[4], w0 * std::exp(-down * dt / 0.035), 1e-9) << "step " << n;
    EXPECT_EQ(a.rotor_speed_rad_s[5], w0) << "the partner follows its command";
  }
  EXPECT_TRUE(sim.rotorFailed(4));
  EXPECT_LT(sim.actuatorState().rotor_speed_rad_s[4], 0.06 * w0);  // 0.1 s = 2.9 tau
  // The thrust is gone from the applied wrench: the group gives half, the drag no longer cancels.
  const Wrench w = sim.actuatorWrench_B();
  EXPECT_LT(w[2], 46.5975 - 0.99 * 3.883) << "one rotor's hover thrust missing";
  sim.restoreRotor(4);
  for (int n = 0; n < 400; ++n) {
    sim.setCommand(hover);
    sim.step(dt);
  }
  EXPECT_NEAR(sim.actuatorState().rotor_speed_rad_s[4], w0, 0.01 * w0) << "restarted: follows its command again";
  sim.failRotor(2, 0.0);
  sim.reset(Vector3(0, 0, 20), 0.0, hover);
  EXPECT_FALSE(sim.rotorFailed(2)) << "reset clears failures";
}

TEST(PlantSim, RotorThrustUsesThePlantsPerRotorCoefficients) {
  const VehicleModel v = vehicle();
  const PlantParams file = loadPlantParams(sourcePath("config/plant.yaml"));
  ActuatorState full;
  full.rotor_speed_rad_s.setConstant(v.rotor_speed_max_rad_s);
  {
    PlantSim sim(v, file, scene("free_flight"));
    EXPECT_EQ(sim.thrustCoefficients(), file.rotorThrustCoefficients(v));
    sim.reset(Vector3(0, 0, 20), 0.0, full);
    double fz = 0.0;  // all axes along z_b: the sum of the per-rotor thrusts
    for (const double k : sim.thrustCoefficients()) fz += k * 1.0e6;
    EXPECT_NEAR(sim.actuatorWrench_B()[2], fz, 1e-9);
    EXPECT_GT(std::abs(fz - 0.97 * 120.0), 0.05);  // the spread shows against (1 + error) 6 x 20 N
  }
  PlantParams coaxial = idealParams();  // no spread: group 0 rotor 0 or rotor 1 alone at w_max
  coaxial.coaxial_lower_thrust_ratio = 0.8;
  PlantSim sim(v, coaxial, scene("free_flight"));
  sim.reset(Vector3(0, 0, 20), 0.0, full);
  EXPECT_TRUE(near(sim.actuatorWrench_B(), test::wrench(0, 0, 120.0, 0, 0, 0), 1e-9));  // 6 groups x 20 N
  ActuatorState a;
  a.rotor_speed_rad_s.setConstant(v.rotor_speed_min_rad_s);
  ActuatorState b = a;
  a.rotor_speed_rad_s[0] = v.rotor_speed_max_rad_s;
  b.rotor_speed_rad_s[1] = v.rotor_speed_max_rad_s;
  sim.reset(Vector3(0, 0, 20), 0.0, a);
  const double fz_a = sim.actuatorWrench_B()[2];
  sim.reset(Vector3(0, 0, 20), 0.0, b);
  const double fz_b = sim.actuatorWrench_B()[2];
  // hand: (k_up - k_down) (w_max^2 - w_min^2) = 2e-5 (1 - 0.8) / 1.8 * (1e6 - 150^2)
  EXPECT_NEAR(fz_a - fz_b, 2.0e-5 * 0.2 / 1.8 * (1.0e6 - 22500.0), 1e-9);
}

// Tilt of group 2 after each physics step, with `command_rad` sent once at t = 0 from rest at `start_rad`.
std::vector<double> tiltResponse(const PlantParams& p, double start_rad, double command_rad, double duration_s,
                                 std::vector<double>* rates = nullptr) {
  const VehicleModel v = vehicle();
  PlantSim sim(v, p, scene("free_flight"));
  ActuatorState s = nominalHoverCommand(v);
  s.tilt_rad.setConstant(start_rad);
  sim.reset(Vector3(0, 0, 50), 0.0, s);
  s.tilt_rad.setConstant(command_rad);
  sim.setCommand(s);
  std::vector<double> tilt;
  while (sim.time() < duration_s - 1e-9) {
    sim.step(sim.physicsDt());
    tilt.push_back(sim.actuatorState().tilt_rad[2]);
    if (rates) rates->push_back(sim.tiltRates_rad_s()[2]);
  }
  return tilt;
}

TEST(PlantSim, TiltServoStepIsTheSecondOrderResponse) {
  const double dt = 0.0005, delay = 0.004, wn = 2.0 * M_PI * 6.0, step = 0.05;  // small: the rate limit never acts
  for (const double zeta : {0.5, 0.8}) {
    PlantParams p = idealParams();
    p.tilt_bandwidth_hz = 6.0;
    p.tilt_damping_ratio = zeta;
    std::vector<double> rates;
    const std::vector<double> tilt = tiltResponse(p, 0.0, step, 0.6, &rates);
    const double wd = wn * std::sqrt(1.0 - zeta * zeta);
    double peak = 0.0, fastest = 0.0;
    for (std::size_t n = 0; n < tilt.size(); ++n) {
      const double tau = (static_cast<double>(n) + 1.0) * dt - delay;  // time since the command became active
      const double analytic =
          tau <= 0.0
              ? 0.0
              : step * (1.0 - std::exp(-zeta * wn * tau) *
                                  (std::cos(wd * tau) + zeta / std::sqrt(1.0 - zeta * zeta) * std::sin(wd * tau)));
      EXPECT_NEAR(tilt[n], analytic, 1e-9) << "zeta " << zeta << " tau " << tau;
      peak = std::max(peak, tilt[n]);
      fastest = std::max(fastest, std::abs(rates[n]));
    }
    EXPECT_NEAR(peak / step - 1.0, std::exp(-zeta * M_PI / std::sqrt(1.0 - zeta * zeta)), 0.002) << zeta;
    EXPECT_LT(fastest, 0.5 * 3.0);  // far from the 3 rad/s limit
    EXPECT_NEAR(tilt.back(), step, 1e-5);
  }
}

TEST(PlantSim, TiltServoNeverExceedsItsRateAndStopsWithinTheDeadband) {
  const VehicleModel v = vehicle();
  PlantParams p = idealParams();
  p.tilt_bandwidth_hz = 6.0;
  p.tilt_damping_ratio = 0.8;
  p.tilt_deadband_deg = 0.2;
  const double dt = 0.0005, rate_max = v.tilt_rate_max_rad_s, deadband = 0.2 * M_PI / 180.0, command = 1.5;
  std::vector<double> rates;
  const std::vector<double> tilt = tiltResponse(p, 0.0, command, 2.0, &rates);
  double previous = 0.0, fastest = 0.0;
  for (std::size_t n = 0; n < tilt.size(); ++n) {
    EXPECT_LE(std::abs(tilt[n] - previous), rate_max * dt * (1.0 + 1e-12)) << n;
    EXPECT_LE(std::abs(rates[n]), rate_max) << n;
    fastest = std::max(fastest, std::abs(tilt[n] - previous) / dt);
    previous = tilt[n];
  }
  EXPECT_GT(fastest, 0.999 * rate_max);            // the limit binds (unlimited: ~25 rad/s)
  EXPECT_LE(tilt[599], rate_max * (0.3 - 0.004));  // 0.3 s after the command: slewing at most 3 rad/s
  EXPECT_LE(std::abs(command - tilt.back()), deadband + 1e-12);
  EXPECT_LT(std::abs(rates.back()), 1e-6);
}

TEST(PlantSim, TiltServoIgnoresACommandInsideItsDeadband) {
  PlantParams p = idealParams();
  p.tilt_bandwidth_hz = 6.0;
  p.tilt_damping_ratio = 0.8;
  p.tilt_deadband_deg = 0.2;
  const double deg = M_PI / 180.0;
  for (const double t : tiltResponse(p, 0.3, 0.3 + 0.15 * deg, 1.0)) EXPECT_EQ(t, 0.3);
  for (const double t : tiltResponse(p, 0.3, 0.3 - 0.19 * deg, 1.0)) EXPECT_EQ(t, 0.3);
  const double end = tiltResponse(p, 0.3, 0.3 + 0.5 * deg, 1.0).back();  // beyond it: moves, stops within it
  EXPECT_GE(end - 0.3, (0.5 - 0.2) * deg - 1e-12);
  EXPECT_LE(std::abs(0.3 + 0.5 * deg - end), 0.2 * deg + 1e-12);
  p.tilt_bandwidth_hz = 0.0;  // pure rate limit with a deadband: stops at its edge
  EXPECT_NEAR(tiltResponse(p, 0.3, 0.3 + 0.5 * deg, 1.0).back(), 0.3 + 0.3 * deg, 1e-12);
}

TEST(PlantSim, TiltServoOvershootStopsAtTheTravelLimit) {
  const VehicleModel v = vehicle();
  PlantParams p = idealParams();
  p.tilt_bandwidth_hz = 6.0;
  p.tilt_damping_ratio = 0.3;  // 37 % overshoot
  std::vector<double> rates;
  const std::vector<double> tilt = tiltResponse(p, v.tilt_max_rad - 0.05, v.tilt_max_rad, 1.0, &rates);
  for (const double t : tilt) EXPECT_LE(t, v.tilt_max_rad);
  EXPECT_EQ(tilt.back(), v.tilt_max_rad);
  EXPECT_EQ(rates.back(), 0.0);
}

// Rotor speeds uniform within their limits, tilts uniform in [-3, 3] rad.
ActuatorState randomActuators(const VehicleModel& v, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> speed(v.rotor_speed_min_rad_s, v.rotor_speed_max_rad_s), angle(-3.0, 3.0);
  ActuatorState s;
  for (int i = 0; i < kNumRotors; ++i) s.rotor_speed_rad_s[i] = speed(rng);
  for (int g = 0; g < kNumGroups; ++g) s.tilt_rad[g] = angle(rng);
  return s;
}

TEST(PlantSim, ModelErrorWrenchOfAnIdealPlantIsZero) {
  const VehicleModel v = vehicle();
  PlantSim sim(v, idealParams(), scene("free_flight"));
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> angle(-3.0, 3.0);
  for (int trial = 0; trial < 20; ++trial) {
    const ActuatorState s = randomActuators(v, rng);
    sim.reset(Vector3(0, 0, 20), angle(rng), s);
    EXPECT_TRUE(near(sim.modelErrorWrench_B(), Wrench::Zero(), 0.0));
  }
}

TEST(PlantSim, ModelErrorWrenchOfMassAndComErrors) {
  const VehicleModel v = vehicle();
  PlantParams p = idealParams();
  p.mass_error = 0.2;
  p.com_offset_m = Vector3(0.01, -0.02, 0.005);
  PlantSim sim(v, p, scene("free_flight"));
  sim.reset(Vector3(0, 0, 20), 0.4, nominalHoverCommand(v));
  // hand: -0.2 * 4.75 * 9.81 = -9.3195 N; c x (0, 0, -1.2 * 4.75 * 9.81) = (-c_y, c_x, 0) * 55.917 N
  EXPECT_TRUE(near(sim.modelErrorWrench_B(), test::wrench(0, 0, -9.3195, 1.11834, 0.55917, 0), 1e-9));
  Disturbance roll;  // tilt the vehicle: the weight turns in base_link
  roll.torque = Vector3(0.5, 0.25, 0.0);
  roll.frame = Disturbance::kBody;
  roll.hold_s = 0.3;
  sim.addDisturbance(roll);
  hold(sim, nominalHoverCommand(v), 0.4);
  const Vector3 down_B = -(sim.groundTruth().q_WB.conjugate() * Vector3::UnitZ());
  ASSERT_GT(down_B.z(), -0.99);  // tilted by more than 8 deg
  EXPECT_TRUE(near(sim.modelErrorWrench_B().head<3>(), 9.3195 * down_B, 1e-9));
  EXPECT_TRUE(near(sim.modelErrorWrench_B().tail<3>(), p.com_offset_m.cross(55.917 * down_B), 1e-9));
}

TEST(PlantSim, ModelErrorWrenchOfAThrustCoefficientError) {
  const VehicleModel v = vehicle();
  PlantParams p = idealParams();
  p.thrust_coefficient_error = -0.03;
  PlantSim sim(v, p, scene("free_flight"));
  sim.reset(Vector3(0, 0, 20), 0.0, nominalHoverCommand(v));
  EXPECT_TRUE(near(sim.modelErrorWrench_B(), test::wrench(0, 0, -0.03 * 4.75 * 9.81, 0, 0, 0), 1e-9));
  VehicleModel thrust_only = v;  // the drag coefficient is the same in plant and model: no drag error
  thrust_only.drag_coefficient_nm_s2 = 0.0;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> angle(-3.0, 3.0);
  for (int trial = 0; trial < 20; ++trial) {
    const ActuatorState s = randomActuators(v, rng);
    sim.reset(Vector3(0, 0, 20), angle(rng), s);
    const Wrench expected = -0.03 * forwardWrench(thrust_only, s);  // the allocator's model, thrust part
    EXPECT_TRUE(near(sim.modelErrorWrench_B(), expected, 1e-12 * forwardWrench(v, s).norm())) << trial;
  }
  PlantParams coaxial = idealParams();  // equal speeds: the pair's thrust is the model's, on the same line
  coaxial.coaxial_lower_thrust_ratio = 0.8;
  PlantSim pair(v, coaxial, scene("free_flight"));
  ActuatorState s = nominalHoverCommand(v);
  s.tilt_rad << 0.3, -1.0, 2.0, 0.0, 0.5, -2.5;
  pair.reset(Vector3(0, 0, 20), 0.0, s);
  EXPECT_TRUE(near(pair.modelErrorWrench_B(), Wrench::Zero(), 1e-12));
}

// ---- the rope ----

Disturbance rope(const Vector3& anchor_W, double tension_n, double tremor_rms_n, std::uint64_t seed) {
  Disturbance d;
  d.frame = Disturbance::kRope;
  d.anchor_W = anchor_W;
  d.tension_n = tension_n;
  d.tremor_rms_n = tremor_rms_n;
  d.tremor_seed = seed;
  d.hold_s = 100.0;
  return d;
}

PlantParams noDrag() {
  PlantParams p = idealParams();
  p.drag_linear_n_s_m = 0.0;
  p.drag_quadratic_n_s2_m2 = 0.0;
  return p;
}

TEST(PlantSim, RopePullsTheTipTowardTheAnchorWhereverTheVehicleIs) {
  const VehicleModel v = vehicle();
  PlantSim sim(v, noDrag(), scene("free_flight"));
  const Vector3 anchor_W(3.0, 1.0, 0.5);
  const std::pair<Vector3, double> poses[] = {
      {Vector3(0, 0, 2), 0.0}, {Vector3(1.0, -2.0, 3.0), 1.2}, {Vector3(-2.0, 0.5, 1.5), -2.8}};
  for (const auto& [position_W, yaw] : poses) {
    sim.reset(position_W, yaw, nominalHoverCommand(v));
    const int id = sim.addDisturbance(rope(anchor_W, 5.0, 0.0, 1));
    for (int k = 0; k < 3; ++k) {  // the applied force uses the pose at the start of each step
      hold(sim, nominalHoverCommand(v), 0.2);
      const OdometrySample gt = sim.groundTruth();
      sim.step(sim.physicsDt());
      const Vector3 tip_W = gt.position_W + gt.q_WB * v.toolTip_B();
      const Vector3 expected_W = 5.0 * (anchor_W - tip_W).normalized();
      EXPECT_TRUE(near(sim.disturbanceForce_W(id), expected_W, 1e-9)) << "yaw " << yaw << " k " << k;
      const Vector3 f_B = gt.q_WB.conjugate() * expected_W;
      Wrench expected_B;
      expected_B << f_B, v.toolTip_B().cross(f_B);  // at the tip, about O_b
      EXPECT_TRUE(near(sim.disturbanceWrench_B(), expected_B, 1e-9));
      EXPECT_TRUE(near(sim.externalWrench_B(), expected_B, 1e-9));  // in the air, no drag: the rope alone
    }
  }
}

TEST(PlantSim, RopeRampsAndStopsNearTheAnchor) {
  const VehicleModel v = vehicle();
  PlantSim sim(v, noDrag(), scene("free_flight"));
  sim.reset(Vector3(0, 0, 2), 0.0, nominalHoverCommand(v));
  Disturbance d = rope(Vector3(0, 5, 2), 4.0, 0.0, 1);
  d.start_s = 0.1;
  d.ramp_s = 0.2;
  d.hold_s = 0.5;
  const int id = sim.addDisturbance(d);
  const double dt = sim.physicsDt();
  auto appliedAt = [&](double t_s) {  // the force of the step that starts at t_s
    sim.step(t_s - sim.time());
    sim.step(dt);
    return sim.disturbanceForce_W(id).norm();
  };
  EXPECT_EQ(appliedAt(0.05), 0.0);
  EXPECT_NEAR(appliedAt(0.2), 2.0, 1e-9);  // half way up the ramp
  EXPECT_NEAR(appliedAt(0.5), 4.0, 1e-9);
  EXPECT_NEAR(appliedAt(0.85), 3.0, 1e-9);  // a quarter down (ramp down 0.8 .. 1.0 s)
  EXPECT_NEAR(appliedAt(0.9), 2.0, 1e-9);   // half way down
  EXPECT_EQ(appliedAt(1.05), 0.0);
  EXPECT_NEAR(sim.ropeTension_n(id, 0.2), 2.0, 1e-12);
  // the tip within 1 cm of the anchor: no force; 2 cm: the tension
  for (const auto& [offset_m, expected_n] :
       {std::make_pair(0.0, 0.0), std::make_pair(0.009, 0.0), std::make_pair(0.02, 4.0)}) {
    sim.reset(Vector3(0, 0, 2), 0.0, nominalHoverCommand(v));
    const Vector3 tip_W = sim.groundTruth().position_W + v.toolTip_B();
    const int r = sim.addDisturbance(rope(tip_W + Vector3(0, offset_m, 0), 4.0, 0.0, 1));
    sim.step(dt);
    EXPECT_NEAR(sim.disturbanceForce_W(r).norm(), expected_n, 1e-12) << offset_m;
  }
}

// Amplitude of the component of x (sampled every dt_s) at f_hz, Hann window (leakage ~ nothing 3 bins away).
double amplitudeAt(const std::vector<double>& x, double dt_s, double f_hz) {
  std::complex<double> sum = 0.0;
  double window_sum = 0.0;
  for (std::size_t n = 0; n < x.size(); ++n) {
    const double w = 0.5 - 0.5 * std::cos(2.0 * M_PI * static_cast<double>(n) / static_cast<double>(x.size()));
    sum += w * x[n] * std::exp(std::complex<double>(0.0, -2.0 * M_PI * f_hz * static_cast<double>(n) * dt_s));
    window_sum += w;
  }
  return 2.0 * std::abs(sum) / window_sum;
}

TEST(PlantSim, RopeTremorIsAHandsTremor) {
  const VehicleModel v = vehicle();
  const double dt = 0.001, tension = 5.0, rms = 0.3;  // the tension never goes slack: tremor = tension - 5 N
  for (const std::uint64_t seed : {1u, 2u, 3u, 4u, 5u}) {
    PlantSim sim(v, noDrag(), scene("free_flight"));
    Disturbance d = rope(Vector3(0, 5, 2), tension, rms, seed);
    d.start_s = 0.5;
    d.ramp_s = 0.5;
    const int id = sim.addDisturbance(d);
    std::vector<double> tremor;
    for (int n = 0; n < 10000; ++n) tremor.push_back(sim.ropeTension_n(id, 1.0 + n * dt) - tension);  // 10 s
    double squares = 0.0;
    for (const double x : tremor) squares += x * x;
    EXPECT_NEAR(std::sqrt(squares / tremor.size()), rms, 0.15 * rms) << "seed " << seed;
    double in_band = 0.0;
    for (double f = 1.0; f <= 4.0; f += 0.02) in_band = std::max(in_band, amplitudeAt(tremor, dt, f));
    EXPECT_GT(in_band, 0.3 * rms) << seed;  // each of 3 sinusoids has 0.82 rms of amplitude
    for (const double f : {0.3, 0.6, 5.0, 8.0, 15.0}) EXPECT_LT(amplitudeAt(tremor, dt, f), 0.01 * rms) << f;
  }
}

TEST(PlantSim, RopeNeverPushesAndIsDeterministicPerSeed) {
  const VehicleModel v = vehicle();
  auto tensions = [&](std::uint64_t seed) {
    PlantSim sim(v, noDrag(), scene("free_flight"));
    const int id = sim.addDisturbance(rope(Vector3(0, 5, 2), 0.1, 0.3, seed));  // tremor beyond the tension
    std::vector<double> t;
    for (int n = 0; n < 5000; ++n) t.push_back(sim.ropeTension_n(id, n * 0.001));
    return t;
  };
  const std::vector<double> a = tensions(9), b = tensions(9), c = tensions(10);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_EQ(*std::min_element(a.begin(), a.end()), 0.0);  // slack, never negative
  EXPECT_GT(*std::max_element(a.begin(), a.end()), 0.3);
  PlantSim sim(v, noDrag(), scene("free_flight"));
  for (const auto& spoil : std::vector<std::function<void(Disturbance&)>>{
           [](Disturbance& d) { d.tension_n = -1.0; }, [](Disturbance& d) { d.tremor_rms_n = NAN; },
           [](Disturbance& d) { d.anchor_W.x() = INFINITY; }, [](Disturbance& d) { d.tremor_min_hz = 5.0; },
           [](Disturbance& d) { d.tremor_min_hz = 0.0; }, [](Disturbance& d) { d.tremor_max_hz = INFINITY; }}) {
    Disturbance d = rope(Vector3(0, 5, 2), 1.0, 0.3, 1);
    spoil(d);
    EXPECT_THROW(sim.addDisturbance(d), std::invalid_argument);
  }
}

TEST(PlantSim, SameSeedRunsAreBitIdentical) {
  const VehicleModel v = vehicle();
  auto run = [&](std::uint64_t seed, double thrust_spread_rel) {
    PlantParams p = loadPlantParams(sourcePath("config/plant.yaml"));  // with model errors
    p.odometry_noise.mode = EstimationMode::kOnboard;
    p.seed = seed;
    p.thrust_spread_rel = thrust_spread_rel;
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
  const auto a = run(7, 0.0), b = run(7, 0.0), c = run(8, 0.0);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(a.first.position_W[i], b.first.position_W[i]);
    EXPECT_EQ(a.second.position_W[i], b.second.position_W[i]);
    EXPECT_EQ(a.second.velocity_B[i], b.second.velocity_B[i]);
  }
  EXPECT_EQ(a.second.q_WB.coeffs(), b.second.q_WB.coeffs());
  EXPECT_EQ(a.first.position_W, c.first.position_W);  // without thrust spread the seed drives only the noise
  EXPECT_NE(a.second.position_W, c.second.position_W);
  EXPECT_GT((a.first.position_W - Vector3(0, 0, 1)).norm(), 0.01);  // the pull and the model errors moved it
  // with it, the seed also draws the airframe's rotors: same seed, same flight; another seed, another airframe
  const auto d = run(7, 0.02), e = run(7, 0.02), f = run(8, 0.02);
  EXPECT_EQ(d.first.position_W, e.first.position_W);
  EXPECT_NE(d.first.position_W, a.first.position_W);
  EXPECT_NE(d.first.position_W, f.first.position_W);
}

}  // namespace
}  // namespace omav_inspection
