// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>

#include "omav_inspection/common/vehicle_model.h"
#include "omav_inspection/perception/surface_estimator.h"

namespace YAML {
class Node;
}

namespace omav_inspection {

// config/perception.yaml: the camera, the estimator's limits, the input's age bounds.
struct SurfaceEstimatorConfig {
  TofCameraModel camera;
  SurfaceEstimatorParams estimator;
  double max_age_s = 0.2;      // [s] a cloud older than this (against the clock) is dropped as late
  double max_future_s = 0.25;  // [s] a cloud stamped further ahead is dropped as future
};

// Reads config/perception.yaml; the tool tip in camera coordinates comes from the vehicle (its arm at its pitch
// and the camera's offset): p_C(tip) = R_BT^T (toolTip_B - tofPosition_B). Every missing or malformed key in one
// std::invalid_argument naming `source`; the result is validated (SurfaceEstimatorParams::validate).
SurfaceEstimatorConfig surfaceEstimatorConfigFromYaml(const YAML::Node& root, const VehicleModel& vehicle,
                                                      const std::string& source);

}  // namespace omav_inspection
