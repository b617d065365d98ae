// SPDX-License-Identifier: BSD-3-Clause
// Cost of one control cycle's core work: the momentum observer update (Eq. 2) and the impedance law (Eq. 6).
// Run with `make bench`; never asserted in a test.
#include <benchmark/benchmark.h>

#include <cmath>

#include "omav_inspection/common/vehicle_model.h"
#include "omav_inspection/control/impedance_controller.h"
#include "omav_inspection/control/impedance_presets.h"
#include "omav_inspection/estimation/wrench_estimator.h"

namespace {

using omav_inspection::ControlReference;
using omav_inspection::ControlState;
using omav_inspection::ImpedanceController;
using omav_inspection::ImpedancePreset;
using omav_inspection::Quaternion;
using omav_inspection::Twist;
using omav_inspection::Vector3;
using omav_inspection::VehicleModel;
using omav_inspection::Wrench;
using omav_inspection::WrenchEstimator;

constexpr double kDt = 1.0 / 250.0;  // [s]

void BM_WrenchEstimatorUpdate(benchmark::State& bench) {
  const VehicleModel vehicle;
  WrenchEstimator estimator(vehicle, WrenchEstimator::Params());
  const Quaternion q(Eigen::AngleAxisd(0.2, Vector3(1.0, 0.5, 0.2).normalized()));
  Twist v;
  v << 0.3, -0.1, 0.05, 0.2, -0.1, 0.3;
  Wrench tau_a;
  tau_a << 0.5, -0.2, 46.6, 0.01, -0.02, 0.0;
  double t = 0.0;
  for (auto _ : bench) {
    t += kDt;
    v[0] = 0.3 + 0.01 * std::sin(t);  // keep the input changing
    benchmark::DoNotOptimize(estimator.update(t, q, v, tau_a));
    benchmark::DoNotOptimize(estimator.estimate_B().data());
  }
}
BENCHMARK(BM_WrenchEstimatorUpdate);

void BM_ImpedanceControllerCompute(benchmark::State& bench) {
  VehicleModel vehicle;
  vehicle.tool_pitch_rad = 30.0 * M_PI / 180.0;
  ImpedancePreset preset;  // tof_servoing of Table III: tool frame, the full rotation of the apparent inertia
  preset.name = "tof_servoing";
  preset.arm_pitch_rad = vehicle.tool_pitch_rad;
  preset.multipliers << 5.0, 5.0, 0.5, 5.0, 5.0, 5.0;
  preset.frame = ImpedancePreset::Frame::kTool;
  ImpedanceController controller(vehicle, ImpedanceController::Params(), preset);
  ControlState s;
  s.p_W = Vector3(0.05, -0.02, 1.01);
  s.q_WB = Quaternion(Eigen::AngleAxisd(0.1, Vector3(0.2, 1.0, 0.3).normalized()));
  s.v_B = Vector3(0.1, 0.0, -0.05);
  s.omega_B = Vector3(0.02, -0.01, 0.05);
  ControlReference r;
  r.p_W = Vector3(0.0, 0.0, 1.0);
  r.v_W = Vector3(0.1, 0.0, 0.0);
  r.a_W = Vector3(0.2, 0.0, 0.0);
  Wrench tau_hat;
  tau_hat << 1.0, 0.2, -0.3, 0.01, 0.02, 0.0;
  Wrench out = Wrench::Zero();
  for (auto _ : bench) {
    s.p_W.x() += 1e-6;  // keep the input changing
    benchmark::DoNotOptimize(controller.compute(s, r, tau_hat, out));
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_ImpedanceControllerCompute);

}  // namespace

BENCHMARK_MAIN();
