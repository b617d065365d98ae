// SPDX-License-Identifier: BSD-3-Clause
// Allocation speed: the precomputed pseudo-inverse with limits vs a per-call SVD pseudo-inverse.
#include <Eigen/SVD>
#include <benchmark/benchmark.h>

#include "omav_inspection/allocation/allocator.h"

namespace omav_inspection {
namespace {

Wrench feasibleWrench() {
  Wrench w;
  w << 3.0, -2.0, 48.0, 0.4, -0.3, 0.8;
  return w;
}

void BM_Allocation(benchmark::State& state) {
  Allocator alloc(VehicleModel{}, Allocator::Params{});
  const Wrench w = feasibleWrench();
  for (int i = 0; i < 200; ++i) alloc.allocate(w, 0.004);  // tilts settled: a steady-state call
  for (auto _ : state) {
    AllocationResult r = alloc.allocate(w, 0.004);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_Allocation);

void BM_AllocationSaturated(benchmark::State& state) {
  Allocator alloc(VehicleModel{}, Allocator::Params{});
  Wrench w;
  w << 80.0, -30.0, 60.0, 1.0, -0.5, 2.0;
  for (int i = 0; i < 200; ++i) alloc.allocate(w, 0.004);
  for (auto _ : state) {
    AllocationResult r = alloc.allocate(w, 0.004);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_AllocationSaturated);

// The textbook approach: pseudo-inverse by SVD on every call, then per-group tilt and speed.
void BM_AllocationSvdBaseline(benchmark::State& state) {
  Allocator alloc(VehicleModel{}, Allocator::Params{});
  const AllocationMatrix A = alloc.matrix();
  const VehicleModel v;
  const Wrench w = feasibleWrench();
  for (auto _ : state) {
    Eigen::MatrixXd A_call = A;
    benchmark::DoNotOptimize(A_call.data());  // the matrix is "new" on every call: no hoisting
    // The usual robotics pseudo-inverse helper: full SVD, singular values below a tolerance dropped.
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(A_call, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const double tolerance = 1e-9 * svd.singularValues()(0);
    Eigen::MatrixXd inv_sigma = Eigen::MatrixXd::Zero(A_call.cols(), A_call.rows());
    for (Eigen::Index i = 0; i < svd.singularValues().size(); ++i)
      if (svd.singularValues()(i) > tolerance) inv_sigma(i, i) = 1.0 / svd.singularValues()(i);
    const Eigen::MatrixXd A_pinv = svd.matrixV() * inv_sigma * svd.matrixU().transpose();
    const Eigen::VectorXd u = A_pinv * w;
    ActuatorState cmd;
    for (int g = 0; g < kNumGroups; ++g) {
      cmd.tilt_rad[g] = std::atan2(u[2 * g + 1], u[2 * g]);
      const double f = std::hypot(u[2 * g], u[2 * g + 1]);
      cmd.rotor_speed_rad_s.segment<2>(2 * g).setConstant(std::sqrt(f / (2.0 * v.thrust_coefficient_n_s2)));
    }
    benchmark::DoNotOptimize(cmd);
  }
}
BENCHMARK(BM_AllocationSvdBaseline);

}  // namespace
}  // namespace omav_inspection

BENCHMARK_MAIN();
