// SPDX-License-Identifier: BSD-3-Clause
// Plant simulation speed: one physics step, one 4 ms control sample, one full ToF frame.
#include <benchmark/benchmark.h>

#include <string>

#include "omav_inspection/sim/plant_sim.h"
#include "omav_inspection/sim/tof_raycaster.h"

namespace omav_inspection {
namespace {

std::string path(const std::string& relative) { return std::string(OMAV_SOURCE_DIR) + "/" + relative; }

void BM_PlantStep(benchmark::State& state) {
  const VehicleModel v = loadVehicleModel(path("config/vehicle.yaml"));
  PlantSim sim(v, loadPlantParams(path("config/plant.yaml")), loadScene(path("config/scenes/free_flight.yaml")));
  const ActuatorState hover = nominalHoverCommand(v);
  for (auto _ : state) {
    sim.setCommand(hover);
    sim.step(sim.physicsDt());
    benchmark::DoNotOptimize(sim.data()->qpos[0]);
  }
  state.counters["steps/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PlantStep);

void BM_PlantSample(benchmark::State& state) {
  const VehicleModel v = loadVehicleModel(path("config/vehicle.yaml"));
  PlantSim sim(v, loadPlantParams(path("config/plant.yaml")), loadScene(path("config/scenes/whiteboard.yaml")));
  const ActuatorState hover = nominalHoverCommand(v);
  const long steps_per_sample = std::lround(0.004 / sim.physicsDt());
  for (auto _ : state) {
    sim.setCommand(hover);
    sim.step(0.004);
    benchmark::DoNotOptimize(sim.measureOdometry());
    benchmark::DoNotOptimize(sim.externalWrench_B());
  }
  state.counters["samples/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["steps/s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * steps_per_sample), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PlantSample);

// One frame of config/plant.yaml's camera on the whiteboard, cast by state.range(0) threads (tof.cast_threads):
// wall time per frame (UseRealTime: the helpers' time is not the caller's CPU time).
void BM_TofCast(benchmark::State& state) {
  const VehicleModel v = loadVehicleModel(path("config/vehicle.yaml"));
  PlantParams p = loadPlantParams(path("config/plant.yaml"));
  PlantSim sim(v, p, loadScene(path("config/scenes/whiteboard.yaml")));
  sim.reset(Vector3(0.0, 0.0, 1.2), 0.0, nominalHoverCommand(v));  // board 0.88 m from the camera
  p.tof.cast_threads = static_cast<int>(state.range(0));
  TofRaycaster camera(p.tof, p.seed + 1);
  Vector3 p_WC;
  Matrix3 R_WC;
  sim.tofPose_W(p_WC, R_WC);
  for (auto _ : state) {
    benchmark::DoNotOptimize(camera.cast(sim.model(), sim.data(), sim.vehicleBodyId(), p_WC, R_WC));
  }
  const double rays = static_cast<double>(p.tof.width_px * p.tof.height_px);
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["rays/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * rays, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TofCast)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime();

}  // namespace
}  // namespace omav_inspection

BENCHMARK_MAIN();
