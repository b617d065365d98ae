// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/sim/ndt_field.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>
#include <stdexcept>

#include "omav_inspection/common/refusals.h"
#include "omav_inspection/common/yaml_reader.h"

namespace omav_inspection {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A key the loader does not read would be a setting silently ignored: refused, named.
CorrosionSpot readSpot(YamlReader y) {
  y.refuseUnknownKeys("", {"name", "centre_m", "radius_m", "falloff_m", "potential_mv", "resistance_kohm"});
  CorrosionSpot s;
  s.name = y.text("name");
  s.centre_W_m = y.vector3("centre_m");
  s.radius_m = y.number("radius_m");
  s.falloff_m = y.number("falloff_m");
  s.potential_mv = y.number("potential_mv");
  s.resistance_kohm = y.number("resistance_kohm");
  return s;
}

bool potentialOk(double mv) { return mv >= -1000.0 && mv <= 200.0; }
bool resistanceOk(double kohm) { return kohm > 0.0 && kohm <= 1e4; }

}  // namespace

double CorrosionSpot::weight(double distance_m) const {
  if (distance_m <= radius_m) return 1.0;
  if (!(distance_m < radius_m + falloff_m)) return 0.0;  // also falloff_m = 0 and NaN
  return 0.5 * (1.0 + std::cos(kPi * (distance_m - radius_m) / falloff_m));
}

int NdtField::winner(const Vector3& p_W) const {
  int best = -1;
  double best_mv = background_potential_mv;
  for (std::size_t i = 0; i < spots.size(); ++i) {
    const CorrosionSpot& s = spots[i];
    const double mv = background_potential_mv + s.weightAt(p_W) * (s.potential_mv - background_potential_mv);
    if (mv < best_mv) {  // strictly below: a spot of weight 0 never wins, the first of equal spots does
      best = static_cast<int>(i);
      best_mv = mv;
    }
  }
  return best;
}

double NdtField::potentialAt_mv(const Vector3& p_W) const {
  const int i = winner(p_W);
  if (i < 0) return background_potential_mv;
  const CorrosionSpot& s = spots[static_cast<std::size_t>(i)];
  return background_potential_mv + s.weightAt(p_W) * (s.potential_mv - background_potential_mv);
}

double NdtField::resistanceAt_kohm(const Vector3& p_W) const {
  const int i = winner(p_W);
  if (i < 0) return background_resistance_kohm;
  const CorrosionSpot& s = spots[static_cast<std::size_t>(i)];
  return background_resistance_kohm + s.weightAt(p_W) * (s.resistance_kohm - background_resistance_kohm);
}

void NdtField::validate() const {
  Refusals r("scene");
  if (!potentialOk(background_potential_mv))
    r.refuse("ndt_field.background_potential_mv", background_potential_mv, "must be in [-1000, 200] mV");
  if (!resistanceOk(background_resistance_kohm))
    r.refuse("ndt_field.background_resistance_kohm", background_resistance_kohm, "must be in (0, 1e4] kOhm");
  std::set<std::string> names;
  for (std::size_t i = 0; i < spots.size(); ++i) {
    const CorrosionSpot& s = spots[i];
    const std::string where = "ndt_field.spots[" + std::to_string(i) + "].";
    if (s.name.empty() || !names.insert(s.name).second)
      r.refuse(where + "name", "'" + s.name + "' must be non-empty and unique");
    for (int k = 0; k < 3; ++k) r.finite(where + "centre_m[" + std::to_string(k) + "]", s.centre_W_m[k]);
    if (!(s.radius_m > 0.0 && s.radius_m <= 1.0)) r.refuse(where + "radius_m", s.radius_m, "must be in (0, 1] m");
    if (!(s.falloff_m >= 0.0 && s.falloff_m <= 1.0)) r.refuse(where + "falloff_m", s.falloff_m, "must be in [0, 1] m");
    if (!potentialOk(s.potential_mv)) {
      r.refuse(where + "potential_mv", s.potential_mv, "must be in [-1000, 200] mV");
    } else if (potentialOk(background_potential_mv) && !(s.potential_mv < background_potential_mv)) {
      r.refuse(where + "potential_mv", s.potential_mv,
               "must be below ndt_field.background_potential_mv (corroding steel is more negative than passive)");
    }
    if (!resistanceOk(s.resistance_kohm))
      r.refuse(where + "resistance_kohm", s.resistance_kohm, "must be in (0, 1e4] kOhm");
  }
  r.throwIfAny();
}

NdtField ndtFieldFromYaml(YamlReader& block) {
  block.refuseUnknownKeys("", {"background_potential_mv", "background_resistance_kohm", "spots"});
  NdtField f;
  f.present = true;
  f.background_potential_mv = block.number("background_potential_mv");
  f.background_resistance_kohm = block.number("background_resistance_kohm");
  if (!block.has("spots")) block.fail("spots", "missing (a list, [] for a field without corrosion)");
  const std::size_t n = block.listSize("spots");
  for (std::size_t i = 0; i < n; ++i) f.spots.push_back(readSpot(block.element("spots", i)));
  return f;
}

NdtField ndtFieldFromYaml(const YAML::Node& block, const std::string& source) {
  YAML::Node root(YAML::NodeType::Map);
  root["ndt_field"] = block;  // paths as in the scene file: ndt_field.spots[0].radius_m
  YamlReader y(root, "scene", source);
  YamlReader at = y.at("ndt_field");
  return y.checked(ndtFieldFromYaml(at));
}

}  // namespace omav_inspection
