// SPDX-License-Identifier: BSD-3-Clause
// The ROS-free lockstep chain, one 4 ms sample per iteration: measureOdometry -> hover PID wrench ->
// Allocator::allocate -> ActuatorPredictor::step -> PlantSim::setCommand -> PlantSim::step(1/250).
// real_time_factor = sim time per wall time (0.004 s / time per sample): the ceiling for the nodelet chain,
// whose ROS-level RTF adds message passing and is measured separately.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <string>

#include "omav_inspection/allocation/actuator_predictor.h"
#include "omav_inspection/allocation/allocator.h"
#include "omav_inspection/sim/plant_sim.h"

namespace omav_inspection {
namespace {

constexpr double kSample_s = 0.004;  // [s] 250 Hz odometry / control sample

std::string path(const std::string& relative) { return std::string(OMAV_SOURCE_DIR) + "/" + relative; }

// The same stand-in controller as test/rostest_plant.cpp: hover feed-forward from vehicle.yaml, PID on
// position in world, PD on attitude (level, yaw 0). Returns the wrench in base_link.
struct HoverPid {
  double mass_kg, gravity_m_s2;
  Vector3 reference_W = Vector3(0.0, 0.0, 1.0);  // [m]
  double kp = 30.0, kd = 15.0, ki = 20.0;        // [N/m], [N s/m], [N/(m s)]
  double kp_att = 5.0, kd_att = 1.0;             // [N m/rad], [N m s/rad]
  Vector3 integral_W = Vector3::Zero();          // [m s]

  Wrench operator()(const OdometrySample& s, double dt_s) {
    const Matrix3 R_WB = s.q_WB.toRotationMatrix();
    const Vector3 error_W = reference_W - s.position_W;
    integral_W += error_W * dt_s;
    const Vector3 force_W =
        Vector3(0.0, 0.0, mass_kg * gravity_m_s2) + kp * error_W - kd * (R_WB * s.velocity_B) + ki * integral_W;
    Wrench w_B;
    w_B.head<3>() = R_WB.transpose() * force_W;
    w_B.tail<3>() = kp_att * rotationLog(R_WB.transpose()) - kd_att * s.omega_B;  // to level, yaw 0
    return w_B;
  }
};

struct Chain {
  explicit Chain(const std::string& scene = "free_flight")
      : sim(vehicle, loadPlantParams(path("config/plant.yaml")), loadScene(path("config/scenes/" + scene + ".yaml"))) {
    ActuatorState idle;
    idle.rotor_speed_rad_s.setConstant(vehicle.rotor_speed_min_rad_s);
    predictor.reset(idle);
    controller.reference_W = sim.groundTruth().position_W;  // hover where the scene starts
    sim.step(kSample_s);                                    // like the nodelet: the first sample at one period
  }

  VehicleModel vehicle = loadVehicleModel(path("config/vehicle.yaml"));
  PlantSim sim;
  Allocator allocator{vehicle, Allocator::Params{}};
  ActuatorPredictor predictor{vehicle};
  HoverPid controller{vehicle.mass_kg, vehicle.gravity_m_s2};

  void sample() {
    const OdometrySample odometry = sim.measureOdometry();
    const AllocationResult result = allocator.allocate(controller(odometry, kSample_s), kSample_s);
    benchmark::DoNotOptimize(predictor.step(result.command, kSample_s));
    sim.setCommand(result.command);
    sim.step(kSample_s);
  }
};

// In free flight (the scene's start at 1 m, nothing near) and in the whiteboard scene (bench/chain_bench.py's
// scene for the nodelet stack: 1.2 m up, the board 0.88 m ahead of the camera).
void BM_LockstepSample(benchmark::State& state, const std::string& scene) {
  Chain chain(scene);
  const auto wall_start = std::chrono::steady_clock::now();
  for (auto _ : state) {
    chain.sample();
    benchmark::DoNotOptimize(chain.sim.data()->qpos[2]);
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  // Sanity: a benchmark of a chain that fell out of the sky measures nothing useful.
  const double z_error_m = chain.sim.groundTruth().position_W.z() - chain.controller.reference_W.z();
  if (!(std::abs(z_error_m) < 0.1) || chain.sim.instabilityCount() > 0)
    state.SkipWithError(("the hover loop diverged: z error " + std::to_string(z_error_m) + " m").c_str());
  const double samples = static_cast<double>(state.iterations());
  state.counters["real_time_factor"] = samples * kSample_s / wall_s;  // [-] sim s per wall s
  state.counters["samples/s"] = benchmark::Counter(samples, benchmark::Counter::kIsRate);
  state.counters["z_error_mm"] = 1000.0 * z_error_m;
}
BENCHMARK_CAPTURE(BM_LockstepSample, free_flight, std::string("free_flight"))->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_LockstepSample, whiteboard, std::string("whiteboard"))->Unit(benchmark::kMicrosecond);

// The physics alone inside the chain: how many MuJoCo steps per wall second the lockstep loop sustains.
void BM_PlantStepsPerSecond(benchmark::State& state) {
  Chain chain;
  const long steps_before = chain.sim.stepCount();
  for (auto _ : state) chain.sample();
  state.counters["physics_steps/s"] =
      benchmark::Counter(static_cast<double>(chain.sim.stepCount() - steps_before), benchmark::Counter::kIsRate);
  state.counters["steps/sample"] =
      static_cast<double>(chain.sim.stepCount() - steps_before) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_PlantStepsPerSecond)->Unit(benchmark::kMicrosecond);

// Same chain run for a fixed 10 s of sim time per iteration: the RTF of a whole scenario, setup included.
void BM_LockstepTenSeconds(benchmark::State& state) {
  const int samples = static_cast<int>(std::lround(10.0 / kSample_s));
  const auto wall_start = std::chrono::steady_clock::now();
  for (auto _ : state) {
    Chain chain;
    for (int k = 0; k < samples; ++k) chain.sample();
    benchmark::DoNotOptimize(chain.sim.data()->qpos[2]);
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  state.counters["real_time_factor"] = static_cast<double>(state.iterations()) * 10.0 / wall_s;  // [-]
}
BENCHMARK(BM_LockstepTenSeconds)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace omav_inspection

BENCHMARK_MAIN();
