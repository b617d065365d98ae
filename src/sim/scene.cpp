// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/sim/scene.h"

#include <cmath>
#include <set>
#include <stdexcept>

#include "omav_inspection/common/refusals.h"
#include "omav_inspection/common/yaml_reader.h"

namespace omav_inspection {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// A list of `size` numbers (size <= 3), zero-padded to 3.
Vector3 padded(const std::vector<double>& v) {
  Vector3 out = Vector3::Zero();
  for (std::size_t i = 0; i < v.size() && i < 3; ++i) out[static_cast<int>(i)] = v[i];
  return out;
}

SceneSurface readSurface(YamlReader y) {
  SceneSurface s;
  s.name = y.text("name");
  const std::string type = y.text("type");
  if (type == "box") {
    s.type = SceneSurface::Type::kBox;
  } else if (type == "cylinder") {
    s.type = SceneSurface::Type::kCylinder;
  } else if (!type.empty()) {
    y.fail("type", "must be box or cylinder, got '" + type + "'");
  }
  s.position_W_m = y.vector3("position_m");
  s.rpy_rad = y.vector3("rpy_deg") * kDeg;
  s.size_m = padded(y.numbers("size_m", s.type == SceneSurface::Type::kBox ? 3 : 2));
  s.friction = y.number("friction");
  return s;
}

}  // namespace

Matrix3 SceneSurface::R_WS() const {
  return (Eigen::AngleAxisd(rpy_rad.z(), Vector3::UnitZ()) * Eigen::AngleAxisd(rpy_rad.y(), Vector3::UnitY()) *
          Eigen::AngleAxisd(rpy_rad.x(), Vector3::UnitX()))
      .toRotationMatrix();
}

void Scene::validate() const {
  Refusals r("scene");
  if (!std::isfinite(ground_friction) || ground_friction < 0.0)
    r.refuse("ground.friction", ground_friction, "must be finite and >= 0");
  for (int i = 0; i < 3; ++i) r.finite("vehicle_start.position_m[" + std::to_string(i) + "]", start_position_W_m[i]);
  if (ground && start_position_W_m.z() < 0.3)
    r.refuse("vehicle_start.position_m[2]", start_position_W_m.z(), "must be >= 0.3 m above the ground");
  if (!std::isfinite(start_yaw_rad)) r.refuse("vehicle_start.yaw_deg", start_yaw_rad / kDeg, "must be finite");
  std::set<std::string> names;
  for (std::size_t i = 0; i < surfaces.size(); ++i) {
    const SceneSurface& s = surfaces[i];
    const std::string where = "surfaces[" + std::to_string(i) + "] (" + s.name + ").";
    if (s.name.empty() || !names.insert(s.name).second) r.refuse(where + "name", "must be non-empty and unique");
    if (s.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_") !=
            std::string::npos ||
        s.name == "ground")
      r.refuse(where + "name", "must be letters, digits and _ only, and not 'ground' (it names a MuJoCo geom)");
    if (!s.position_W_m.allFinite() || !s.rpy_rad.allFinite())
      r.refuse(where + "position_m/rpy_deg", s.position_W_m.norm() + s.rpy_rad.norm(), "must be finite");
    const int n = s.type == SceneSurface::Type::kBox ? 3 : 2;
    for (int k = 0; k < n; ++k) {
      if (!std::isfinite(s.size_m[k]) || s.size_m[k] <= 0.0)
        r.refuse(where + "size_m[" + std::to_string(k) + "]", s.size_m[k], "must be finite and > 0");
    }
    if (!std::isfinite(s.friction) || s.friction < 0.0) r.refuse(where + "friction", s.friction, "must be >= 0");
  }
  if (ndt_field.present) r.include([&] { ndt_field.validate(); });
  if (!force_sensor.surface.empty()) {
    r.include([&] { force_sensor.validate(); });
    bool found = false;
    for (const SceneSurface& s : surfaces) found = found || s.name == force_sensor.surface;
    if (!found) r.refuse("force_sensor.surface", "= '" + force_sensor.surface + "' is none of the surfaces");
  }
  r.throwIfAny();
}

Scene sceneFromYaml(const YAML::Node& root, const std::string& source) {
  YamlReader y(root, "scene", source);
  Scene scene;
  scene.name = y.text("name");
  scene.ground = y.flag("ground.enabled");
  scene.ground_friction = y.number("ground.friction");
  scene.start_position_W_m = y.vector3("vehicle_start.position_m");
  scene.start_yaw_rad = y.number("vehicle_start.yaw_deg") * kDeg;
  const std::size_t surfaces = y.listSize("surfaces");
  for (std::size_t i = 0; i < surfaces; ++i) scene.surfaces.push_back(readSurface(y.element("surfaces", i)));
  if (y.has("ndt_field")) {
    YamlReader block = y.at("ndt_field");
    scene.ndt_field = ndtFieldFromYaml(block);
  }
  if (y.has("force_sensor")) {
    YamlReader block = y.at("force_sensor");
    scene.force_sensor = forceSensorParamsFromYaml(block);
  }
  return y.checked(scene);
}

Scene loadScene(const std::string& path) { return sceneFromYaml(loadYamlFile(path, "scene"), path); }

}  // namespace omav_inspection
