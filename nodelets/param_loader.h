// SPDX-License-Identifier: BSD-3-Clause
// The one way a nodelet reads its private parameters: every missing or mistyped parameter is collected and
// reported at once, with its resolved name (as the core's YamlReader does for files). Values that fly live
// in config files (read by the core loaders, which name their file); ROS parameters carry file paths and
// launch-level choices. optional() is only for settings whose default is documented in the launch file.
#pragma once

#include <ros/ros.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "omav_inspection/common/vehicle_model.h"

namespace omav_inspection {

class ParamLoader {
 public:
  explicit ParamLoader(const ros::NodeHandle& pnh) : pnh_(pnh) {}

  // A parameter that must be set; a problem (and T{}) if it is absent or of another type.
  template <typename T>
  T required(const std::string& name, const std::string& meaning) {
    T value{};
    if (!pnh_.hasParam(name))
      problems_.push_back(pnh_.resolveName(name) + " (" + meaning + ") is missing");
    else if (!pnh_.getParam(name, value))
      problems_.push_back(pnh_.resolveName(name) + " (" + meaning + ") has the wrong type");
    return value;
  }

  // A parameter with a documented default; a problem if it is set with the wrong type.
  template <typename T>
  T optional(const std::string& name, const T& fallback) {
    T value = fallback;
    if (pnh_.hasParam(name) && !pnh_.getParam(name, value))
      problems_.push_back(pnh_.resolveName(name) + " has the wrong type");
    return value;
  }

  // Whether the parameter is set at all.
  bool has(const std::string& name) const { return pnh_.hasParam(name); }

  // Records an invalid value.
  void refuse(const std::string& name, const std::string& why) {
    problems_.push_back(pnh_.resolveName(name) + " " + why);
  }

  // Throws std::invalid_argument listing every problem, if there is one.
  void throwIfProblems() const {
    if (problems_.empty()) return;
    std::string msg = "parameters:";
    for (const auto& p : problems_) msg += " " + p + ";";
    throw std::invalid_argument(msg);
  }

 private:
  ros::NodeHandle pnh_;
  std::vector<std::string> problems_;
};

// The vehicle the stack flies: `vehicle_config` (path to vehicle.yaml) and, when set, `arm_pitch_deg` [deg],
// the arm's declination phi_t (hardware, chosen at launch), which replaces the file's tool.pitch_deg.
// Collects its parameter problems in `params`; throws std::invalid_argument (naming the file) if the model is
// refused. Call params.throwIfProblems() before using the result.
inline VehicleModel loadVehicle(ParamLoader& params) {
  const std::string path = params.required<std::string>("vehicle_config", "path to vehicle.yaml");
  const bool arm_given = params.has("arm_pitch_deg");
  const double arm_pitch_deg = params.optional("arm_pitch_deg", 0.0);
  params.throwIfProblems();
  VehicleModel v = loadVehicleModel(path);
  if (!arm_given) return v;
  v.tool_pitch_rad = arm_pitch_deg * M_PI / 180.0;
  try {
    v.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("~arm_pitch_deg = ") + std::to_string(arm_pitch_deg) + ": " + e.what());
  }
  return v;
}

}  // namespace omav_inspection
