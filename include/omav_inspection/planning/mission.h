// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>
#include <vector>

#include "omav_inspection/planning/contact_state.h"
#include "omav_inspection/planning/surface_planner.h"

namespace YAML {
class Node;
}

namespace omav_inspection {

// controller.yaml's `surface_planner` block; every field required, an unknown key in the block refused, then
// SurfacePlannerParams::validate(); every problem in one std::invalid_argument naming `source`, the field and the
// value. Other top-level blocks are not looked at.
SurfacePlannerParams surfacePlannerParamsFromYaml(const YAML::Node& root, const std::string& source);
// controller.yaml's `contact` block, the same way.
ContactDetectorParams contactDetectorParamsFromYaml(const YAML::Node& root, const std::string& source);

// A mission: a YAML sequence of steps, each a map with `step:` (approach | contact | slide | path | dwell |
// measure | retreat | land) and that step's fields, with units in the names:
//   - {step: approach, position_m: [0, 0, 1.2], yaw_deg: 0, attitude_rpy_deg: [0, 0, 0], standoff_m: 0.3}
//   - {step: contact, depth_m: 0.1, speed_m_s: 0.05, tare_s: 1.0}   (the speed at which the tool goes in;
//     tare_s: hold at the stand-off first and tare the wrench estimate, SurfacePlanner::tareRequest())
//   - {step: contact, force_n: 2.5, speed_m_s: 0.05}   (a push instead of a depth: MissionStep::force_n)
//   - {step: slide, depth_m: 0.1, direction_t: [0, 1], speed_m_s: 0.1, length_m: 0.5}
//   - {step: path, depth_m: 0.1, speed_m_s: 0.1, points_t_m: [[0, 0], [0, 0.2], ...]}
//   - {step: dwell, duration_s: 2.0}
//   - {step: measure, timeout_s: 5.0, attempts: 2}   (after a contact: hold it until an NDT reading is accepted)
//   - {step: retreat, standoff_m: 0.3}
//   - {step: land, height_m: 0.25}
// attitude_rpy_deg (roll, pitch, yaw about the fixed world axes, applied x then y then z) overrides yaw_deg.
// Omitted fields keep MissionStep's defaults. The loader refuses what is structurally wrong: a step that is not a
// map, an unknown or missing `step`, an unknown key, a value that is not a finite number (a quoted "5" is text),
// a list of the wrong length. Every problem at once, in one std::invalid_argument naming `source`, the step's
// index (0 = the first) and kind, the key and the value as written:
//   "mission (m.yaml): missing or malformed keys: step 2 (slide).direction_t (= [0, 1, 0]: needs a list of 2
//    finite numbers);"
// Ranges (standoff, depth against max_depth_m, speed against max_speed_m_s, a zero direction, fewer than two
// path points, ...) depend on SurfacePlannerParams and are left to SurfacePlanner::setMission, which refuses
// them naming the step and field.
std::vector<MissionStep> missionFromYaml(const YAML::Node& steps, const std::string& source);

}  // namespace omav_inspection
