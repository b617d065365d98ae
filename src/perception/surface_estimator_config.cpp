// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/perception/surface_estimator_config.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "omav_inspection/common/yaml_reader.h"

namespace omav_inspection {

SurfaceEstimatorConfig surfaceEstimatorConfigFromYaml(const YAML::Node& root, const VehicleModel& vehicle,
                                                      const std::string& source) {
  YamlReader y(root, "perception config", source);
  SurfaceEstimatorConfig c;
  c.camera.width_px = static_cast<int>(y.integer("camera.width_px", 8, 4096, "[px]"));
  c.camera.height_px = static_cast<int>(y.integer("camera.height_px", 8, 4096, "[px]"));
  c.camera.fov_x_deg = y.number("camera.fov_x_deg");
  c.camera.fov_y_deg = y.number("camera.fov_y_deg");
  c.camera.range_min_m = y.number("camera.range_min_m");
  c.camera.range_max_m = y.number("camera.range_max_m");
  c.camera.tool_tip_C_m = vehicle.R_BT().transpose() * (vehicle.toolTip_B() - vehicle.tofPosition_B());
  c.camera.tool_tip_radius_m = vehicle.tool_tip_radius_m;
  c.camera.tool_arm_radius_m = y.number("camera.tool_arm_radius_m");
  SurfaceEstimatorParams& p = c.estimator;
  p.min_radius_m = y.number("surface_estimator.min_radius_m");
  p.radius_per_range = y.number("surface_estimator.radius_per_range");
  p.max_radius_m = y.number("surface_estimator.max_radius_m");
  p.tip_clearance_m = y.number("surface_estimator.tip_clearance_m");
  p.max_range_m = y.number("surface_estimator.max_range_m");
  p.min_points = static_cast<int>(y.integer("surface_estimator.min_points", 3, 100000, "points"));
  p.max_residual_rms_m = y.number("surface_estimator.max_residual_rms_m");
  p.range_noise_rel = y.number("surface_estimator.range_noise_rel");
  p.max_obliquity_deg = y.number("surface_estimator.max_obliquity_deg");
  p.trim_residual_sigma = y.number("surface_estimator.trim_residual_sigma");
  p.trim_iterations = static_cast<int>(y.integer("surface_estimator.trim_iterations", 1, 20, "in [1, 20]"));
  p.max_curvature = y.number("surface_estimator.max_curvature");
  p.curvature_sigma = y.number("surface_estimator.curvature_sigma");
  p.edge_sector_ratio = y.number("surface_estimator.edge_sector_ratio");
  p.edge_rim_ratio = y.number("surface_estimator.edge_rim_ratio");
  p.edge_step_chi2 = y.number("surface_estimator.edge_step_chi2");
  p.min_inlier_fraction = y.number("surface_estimator.min_inlier_fraction");
  c.max_age_s = y.number("input.max_age_s");
  c.max_future_s = y.number("input.max_future_s");
  for (const auto& [key, value] : {std::pair<const char*, double>{"camera.fov_x_deg", c.camera.fov_x_deg},
                                   {"camera.fov_y_deg", c.camera.fov_y_deg}})
    if (y.has(key) && !(value > 0.0 && value < 180.0))
      y.fail(key, "= " + std::to_string(value) + " must be in (0, 180) deg");
  if (y.has("input.max_age_s") && !(c.max_age_s > 0.0 && c.max_age_s <= 1.0))
    y.fail("input.max_age_s", "= " + std::to_string(c.max_age_s) + " must be in (0, 1] s");
  if (y.has("input.max_future_s") && !(c.max_future_s >= 0.0 && c.max_future_s <= 1.0))
    y.fail("input.max_future_s", "= " + std::to_string(c.max_future_s) + " must be in [0, 1] s");
  // A key the loader does not read would be a setting silently ignored: refused, named.
  static const std::vector<std::pair<std::string, std::vector<std::string>>> kKnown = {
      {"camera",
       {"width_px", "height_px", "fov_x_deg", "fov_y_deg", "range_min_m", "range_max_m", "tool_arm_radius_m"}},
      {"surface_estimator",
       {"min_radius_m", "radius_per_range", "max_radius_m", "tip_clearance_m", "max_range_m", "min_points",
        "max_residual_rms_m", "range_noise_rel", "max_obliquity_deg", "trim_residual_sigma", "trim_iterations",
        "max_curvature", "curvature_sigma", "edge_sector_ratio", "edge_rim_ratio", "edge_step_chi2",
        "min_inlier_fraction"}},
      {"input", {"max_age_s", "max_future_s"}}};
  if (root.IsMap()) {
    for (const auto& entry : root) {
      const std::string section = entry.first.as<std::string>("");
      const auto known = std::find_if(kKnown.begin(), kKnown.end(), [&](const auto& k) { return k.first == section; });
      if (known == kKnown.end()) {
        y.fail(section, "unknown section (known: camera, surface_estimator, input)");
        continue;
      }
      if (!entry.second.IsMap()) continue;  // reported by the getters
      for (const auto& key : entry.second) {
        const std::string name = key.first.as<std::string>("");
        if (std::find(known->second.begin(), known->second.end(), name) == known->second.end())
          y.fail(section + "." + name, "unknown key (not read by the loader)");
      }
    }
  }
  y.throwIfProblems();
  try {
    c.camera.validate();
    p.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(y.context() + ": " + e.what());
  }
  return c;
}

}  // namespace omav_inspection
