// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/allocation/force_envelope.h"

#include <stdexcept>

#include "omav_inspection/allocation/allocator.h"

namespace omav_inspection {

double maxForceAlong(const VehicleModel& vehicle, const Vector3& direction_B, const Vector3& up_B) {
  if (!(direction_B.allFinite() && direction_B.norm() > 1e-9))
    throw std::invalid_argument("maxForceAlong: direction_B must be finite and non-zero");
  const Vector3 d = direction_B.normalized();
  const Vector3 up = up_B.allFinite() && up_B.norm() > 1e-9 ? Vector3(up_B.normalized()) : Vector3(Vector3::UnitZ());
  Allocator::Params params;
  params.rate_limit = false;
  Allocator allocator(vehicle, params);
  const double weight_n = vehicle.mass_kg * vehicle.gravity_m_s2;
  const auto fits = [&](double force_n) {
    Wrench w = Wrench::Zero();
    w.head<3>() = weight_n * up + force_n * d;
    allocator.reset();
    const AllocationResult r = allocator.allocate(w, params.nominal_dt_s, up);
    return !r.saturated() && !r.request_limited;
  };
  if (!fits(0.0)) return 0.0;
  double lo = 0.0, hi = kNumGroups * vehicle.groupThrustMax_n() + weight_n;
  if (fits(hi)) return hi;
  while (hi - lo > 0.05) {
    const double mid = 0.5 * (lo + hi);
    (fits(mid) ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace omav_inspection
