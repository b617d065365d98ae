// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/scene.h"
#include "omav_inspection/yaml_file.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

namespace omav_inspection {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

[[noreturn]] void refuse(const std::string& field, double value, const std::string& why) {
  std::ostringstream s;
  s << "scene: " << field << " = " << value << " is invalid: " << why;
  throw std::invalid_argument(s.str());
}

// Collects every missing or malformed key of one YAML map so a broken file is reported in one go.
class YamlReader {
 public:
  explicit YamlReader(std::vector<std::string>& problems) : problems_(problems) {}

  double scalar(const YAML::Node& map, const std::string& where, const std::string& key) {
    const YAML::Node n = map.IsMap() ? map[key] : YAML::Node();
    if (!n || !n.IsScalar()) return fail(where + key + " (missing or not a number)");
    try {
      return n.as<double>();
    } catch (const YAML::Exception&) {
      return fail(where + key + " (not a number: '" + n.Scalar() + "')");
    }
  }

  std::string text(const YAML::Node& map, const std::string& where, const std::string& key) {
    const YAML::Node n = map.IsMap() ? map[key] : YAML::Node();
    if (!n || !n.IsScalar()) {
      fail(where + key + " (missing or not a string)");
      return "";
    }
    return n.Scalar();
  }

  bool flag(const YAML::Node& map, const std::string& where, const std::string& key) {
    const YAML::Node n = map.IsMap() ? map[key] : YAML::Node();
    try {
      if (n && n.IsScalar()) return n.as<bool>();
    } catch (const YAML::Exception&) {
    }
    fail(where + key + " (missing or not true/false)");
    return false;
  }

  // A list of `size` numbers (size <= 3), zero-padded to 3.
  Vector3 vector(const YAML::Node& map, const std::string& where, const std::string& key, std::size_t size) {
    const YAML::Node n = map.IsMap() ? map[key] : YAML::Node();
    Vector3 out = Vector3::Zero();
    if (!n || !n.IsSequence() || n.size() != size) {
      fail(where + key + " (needs a list of " + std::to_string(size) + " numbers)");
      return out;
    }
    try {
      for (std::size_t i = 0; i < size; ++i) out[static_cast<int>(i)] = n[i].as<double>();
    } catch (const YAML::Exception&) {
      fail(where + key + " (list holds a non-number)");
    }
    return out;
  }

  double fail(const std::string& problem) {
    problems_.push_back(problem);
    return 0.0;
  }

 private:
  std::vector<std::string>& problems_;
};

SceneSurface readSurface(YamlReader& y, const YAML::Node& n, std::size_t index) {
  SceneSurface s;
  const std::string where = "surfaces[" + std::to_string(index) + "].";
  s.name = y.text(n, where, "name");
  const std::string type = y.text(n, where, "type");
  if (type == "box") {
    s.type = SceneSurface::Type::kBox;
  } else if (type == "cylinder") {
    s.type = SceneSurface::Type::kCylinder;
  } else if (!type.empty()) {
    y.fail(where + "type (must be box or cylinder, got '" + type + "')");
  }
  s.position_W_m = y.vector(n, where, "position_m", 3);
  s.rpy_rad = y.vector(n, where, "rpy_deg", 3) * kDeg;
  s.size_m = y.vector(n, where, "size_m", s.type == SceneSurface::Type::kBox ? 3 : 2);
  s.friction = y.scalar(n, where, "friction");
  return s;
}

}  // namespace

Matrix3 SceneSurface::R_WS() const {
  return (Eigen::AngleAxisd(rpy_rad.z(), Vector3::UnitZ()) * Eigen::AngleAxisd(rpy_rad.y(), Vector3::UnitY()) *
          Eigen::AngleAxisd(rpy_rad.x(), Vector3::UnitX()))
      .toRotationMatrix();
}

void Scene::validate() const {
  if (!std::isfinite(ground_friction) || ground_friction < 0.0)
    refuse("ground.friction", ground_friction, "must be finite and >= 0");
  if (!start_position_W_m.allFinite() || (ground && start_position_W_m.z() < 0.3))
    refuse("vehicle_start.position_m[2]", start_position_W_m.z(), "must be finite and >= 0.3 m above the ground");
  if (!std::isfinite(start_yaw_rad)) refuse("vehicle_start.yaw_deg", start_yaw_rad / kDeg, "must be finite");
  std::set<std::string> names;
  for (std::size_t i = 0; i < surfaces.size(); ++i) {
    const SceneSurface& s = surfaces[i];
    const std::string where = "surfaces[" + std::to_string(i) + "] (" + s.name + ").";
    if (s.name.empty() || !names.insert(s.name).second)
      throw std::invalid_argument("scene: " + where + "name must be non-empty and unique");
    if (!s.position_W_m.allFinite() || !s.rpy_rad.allFinite())
      refuse(where + "position_m/rpy_deg", s.position_W_m.norm() + s.rpy_rad.norm(), "must be finite");
    const int n = s.type == SceneSurface::Type::kBox ? 3 : 2;
    for (int k = 0; k < n; ++k) {
      if (!std::isfinite(s.size_m[k]) || s.size_m[k] <= 0.0)
        refuse(where + "size_m[" + std::to_string(k) + "]", s.size_m[k], "must be finite and > 0");
    }
    if (!std::isfinite(s.friction) || s.friction < 0.0) refuse(where + "friction", s.friction, "must be >= 0");
  }
}

Scene sceneFromYaml(const YAML::Node& node) {
  std::vector<std::string> problems;
  YamlReader y(problems);
  Scene scene;
  scene.name = y.text(node, "", "name");
  const YAML::Node ground = node.IsMap() ? node["ground"] : YAML::Node();
  scene.ground = y.flag(ground, "ground.", "enabled");
  scene.ground_friction = y.scalar(ground, "ground.", "friction");
  const YAML::Node start = node.IsMap() ? node["vehicle_start"] : YAML::Node();
  scene.start_position_W_m = y.vector(start, "vehicle_start.", "position_m", 3);
  scene.start_yaw_rad = y.scalar(start, "vehicle_start.", "yaw_deg") * kDeg;
  const YAML::Node surfaces = node.IsMap() ? node["surfaces"] : YAML::Node();
  if (surfaces && !surfaces.IsNull()) {
    if (!surfaces.IsSequence()) {
      y.fail("surfaces (must be a list)");
    } else {
      for (std::size_t i = 0; i < surfaces.size(); ++i) scene.surfaces.push_back(readSurface(y, surfaces[i], i));
    }
  }
  if (!problems.empty()) {
    std::string msg = "scene: missing or malformed keys:";
    for (const auto& p : problems) msg += " " + p + ";";
    throw std::invalid_argument(msg);
  }
  scene.validate();
  return scene;
}

Scene loadScene(const std::string& path) {
  return sceneFromYaml(loadYamlFile(path, "scene"));
}

}  // namespace omav_inspection
