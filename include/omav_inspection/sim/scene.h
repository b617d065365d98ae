// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>
#include <vector>

#include "omav_inspection/common/types.h"
#include "omav_inspection/sim/force_sensor.h"
#include "omav_inspection/sim/ndt_field.h"

namespace YAML {
class Node;
}

namespace omav_inspection {

// A static surface of the environment (wall, block, vault), a MuJoCo geom of the world body.
struct SceneSurface {
  enum class Type { kBox, kCylinder };
  std::string name;
  Type type = Type::kBox;
  Vector3 position_W_m = Vector3::Zero();  // [m] geom centre in world
  Vector3 rpy_rad = Vector3::Zero();       // [rad] roll, pitch, yaw: R_WS = Rz(yaw) Ry(pitch) Rx(roll)
  Vector3 size_m = Vector3::Zero();        // [m] box: half-extents; cylinder: [radius, half_length, unused]
  double friction = 0.8;                   // [-] sliding friction coefficient (the surface's value wins)
  Matrix3 R_WS() const;
};

// The world the plant flies in (config/scenes/<name>.yaml). A new scene is a new file, never new code.
struct Scene {
  std::string name;
  bool ground = true;            // infinite ground plane at z = 0
  double ground_friction = 1.0;  // [-]
  std::vector<SceneSurface> surfaces;
  Vector3 start_position_W_m = Vector3(0.0, 0.0, 1.0);  // [m] O_b at reset
  double start_yaw_rad = 0.0;                           // [rad]
  // the wall's force sensor of the force evaluation (optional `force_sensor` block; surface empty: none)
  ForceSensorParams force_sensor;
  NdtField ndt_field;  // what the NDT electrode reads on the specimen (present = false: no `ndt_field` block)
  // Throws std::invalid_argument naming the field and value; includes ndt_field.validate() when present.
  void validate() const;
};

// YAML schema:
//   name: whiteboard
//   ground: {enabled: true, friction: 1.0}
//   vehicle_start: {position_m: [0, 0, 1.2], yaw_deg: 0}
//   surfaces:
//     - {name: board, type: box, position_m: [1.01, 0, 1], rpy_deg: [0, 0, 0], size_m: [0.01, 1, 1], friction: 0.3}
//   ndt_field:                         # optional (sim/ndt_field.h): the specimen's corrosion field
//     background_potential_mv: -100    # [mV vs CSE]
//     background_resistance_kohm: 30   # [kOhm]
//     spots:
//       - {name: spot, centre_m: [1.0, -0.125, 1.2], radius_m: 0.045, falloff_m: 0.02, potential_mv: -450,
//          resistance_kohm: 8}
// size_m has 3 entries for a box (half-extents), 2 for a cylinder ([radius, half_length], axis = local z).
// `surfaces` may be empty or absent. `ndt_field` may be absent; if present, every key of it is required and unknown
// keys are refused. Every missing or malformed key is reported in one std::invalid_argument.
Scene sceneFromYaml(const YAML::Node& root, const std::string& source = "");
Scene loadScene(const std::string& path);

}  // namespace omav_inspection
