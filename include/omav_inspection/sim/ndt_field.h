// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>
#include <vector>

#include "omav_inspection/common/types.h"

namespace YAML {
class Node;
}

namespace omav_inspection {

class YamlReader;

// A corroding patch of the reinforcement under the specimen's face (Section VI-E): more negative half-cell
// potential and lower electrical resistance than the passive steel around it.
struct CorrosionSpot {
  std::string name;
  Vector3 centre_W_m = Vector3::Zero();  // [m] on the specimen's face, world
  double radius_m = 0.04;                // [m] full anomaly within this distance of the centre
  double falloff_m = 0.02;               // [m] then a smooth (raised-cosine) blend to the background over this band
  double potential_mv = -450.0;          // [mV vs CSE] inside the radius; below the field's background
  double resistance_kohm = 8.0;          // [kOhm] inside the radius

  // [-] w(d) with d = |p_W - centre_W_m| (3-D): 1 for d <= radius_m, 0.5 (1 + cos(pi (d - radius_m) / falloff_m))
  // for radius_m < d < radius_m + falloff_m, 0 beyond (falloff_m = 0: a step at radius_m).
  double weight(double distance_m) const;
  double weightAt(const Vector3& p_W) const { return weight((p_W - centre_W_m).norm()); }
};

// The specimen's corrosion field, what the NDT electrode reads where it touches (a scene's `ndt_field:` block).
// Each spot blends from the background toward its own values: b_i(p) = background + w_i(p) (spot_i - background).
// The most anomalous spot wins: the potential is the minimum (most negative) of the b_i, the background where no
// spot reaches; the resistance is the blended resistance of that same winning spot (not the minimum over spots),
// so the two readings at a point always describe one spot.
struct NdtField {
  bool present = false;                      // the scene has an `ndt_field:` block
  double background_potential_mv = -100.0;   // [mV vs CSE] passive steel
  double background_resistance_kohm = 30.0;  // [kOhm]
  std::vector<CorrosionSpot> spots;

  double potentialAt_mv(const Vector3& p_W) const;     // [mV vs CSE] true value at p_W
  double resistanceAt_kohm(const Vector3& p_W) const;  // [kOhm] true value at p_W
  // Potentials in [-1000, 200] mV with every spot below the background, resistances in (0, 1e4] kOhm, radius in
  // (0, 1] m, falloff in [0, 1] m, finite centres, names non-empty and unique. A field that is not `present` is
  // the default passive background and valid. Throws std::invalid_argument naming every field and value:
  //   "scene: ndt_field.spots[1].radius_m = -0.1 is invalid: must be in (0, 1] m"
  void validate() const;

 private:
  int winner(const Vector3& p_W) const;  // index of the winning spot at p_W, -1: the background
};

// YAML (a scene file's optional top-level block; absent = present false):
//   ndt_field:
//     background_potential_mv: -100    # [mV vs CSE]
//     background_resistance_kohm: 30   # [kOhm]
//     spots:                           # required, may be [] (background only)
//       - {name: corrosion_a, centre_m: [1.0, -0.125, 1.2], radius_m: 0.045, falloff_m: 0.02, potential_mv: -450,
//          resistance_kohm: 8}
// Every key is required, unknown keys (in the block or a spot) are refused; every problem is reported in one
// std::invalid_argument, then the field is validated. `block` is the value of `ndt_field` (paths are reported as
// "ndt_field.spots[0].radius_m"), `source` names the file.
NdtField ndtFieldFromYaml(const YAML::Node& block, const std::string& source = "");
// The same for a loader of the enclosing document: reads the block `block` is at (YamlReader::at("ndt_field")),
// present = true, problems recorded in `block`'s list; no validation (the caller's checked() does it).
NdtField ndtFieldFromYaml(YamlReader& block);

}  // namespace omav_inspection
