// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>

#include "omav_inspection/common/vehicle_model.h"
#include "omav_inspection/sim/plant_params.h"
#include "omav_inspection/sim/scene.h"

namespace omav_inspection {

// Names of the MJCF elements the plant and the ToF camera look up.
constexpr const char* kVehicleBodyName = "vehicle";
constexpr const char* kToolTipGeomName = "tool_tip";
// [m] height of O_b above flat ground when the vehicle stands on its landing gear (three legs below the hull;
// assumption: the rotor discs clear the ground by ~13 cm at any tilt). At phi_t = 30 deg the tool tip hangs
// 0.48 m below O_b, under the gear: such a vehicle cannot stand and starts in the air.
constexpr double kLandingGearHeight_m = 0.25;

// Builds the MJCF model of the plant: one free body "vehicle" (frame = base_link, origin O_b) carrying the
// plant's mass m (1 + mass_error) and diagonal inertia J (1 + inertia_error) about its true COM at com_offset_m,
// with collision geoms for the hull, the six rotor groups (spheres enclosing the discs at any tilt), three
// landing-gear legs (feet kLandingGearHeight_m below O_b), the tool arm and the tool tip sphere "tool_tip"; the scene's
// ground and surfaces as static geoms. The surfaces have priority, so their friction and contact settings decide every
// contact. Numbers are written with 17 significant digits so the hover balance is exact. Rotor forces are applied by
// PlantSim, not by MJCF actuators.
std::string buildMjcf(const VehicleModel& vehicle, const PlantParams& params, const Scene& scene);

}  // namespace omav_inspection
