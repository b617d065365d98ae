// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "omav_inspection/common/types.h"
#include "omav_inspection/common/vehicle_model.h"

namespace omav_inspection {

// [N] The largest force along `direction_B` (base_link, normalised here) that the vehicle can produce on top of
// holding its weight (m g along up_B, world up in base_link) with zero torque about O_b: the largest F for which
// Allocator::allocate([m g up_B + F d; 0]) needs no desaturation (every group's thrust within its limit, tilts free:
// rate limit off, so the answer is the static envelope, not a transient). Bisection on F in [0, 6 f_max + m g] to
// 0.05 N. The push of a tool against a surface along d needs exactly this force: the surface pushes back with F.
// 0 if even the weight alone cannot be held; throws std::invalid_argument for a zero or non-finite direction.
double maxForceAlong(const VehicleModel& vehicle, const Vector3& direction_B, const Vector3& up_B);

}  // namespace omav_inspection
