// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>

namespace YAML {
class Node;
}

namespace omav_inspection {

// What the controller does when its state estimate goes stale: a controller without state cannot hold a
// pose, so it commands a slow level descent, thrust_fraction m g along the last known world z and no torque,
// until odometry returns.
struct FailsafeParams {
  double odometry_timeout_s = 0.1;  // [s] odometry older than this is stale (25 samples at 250 Hz)
  double thrust_fraction = 0.9;     // [-] of the weight m g: below 1 so the vehicle sinks, near 1 so slowly
  // Throws std::invalid_argument naming the field and value: timeout finite > 0, fraction in (0, 1).
  void validate() const;
};

// Reads FailsafeParams from the `failsafe` section of a controller config (config/controller.yaml):
//   failsafe:
//     odometry_timeout_s: 0.1   # [s]
//     thrust_fraction: 0.9      # [-] of m g
// Every missing or malformed key is reported in one std::invalid_argument naming `source`; validated.
FailsafeParams failsafeParamsFromYaml(const YAML::Node& root, const std::string& source = "");

}  // namespace omav_inspection
