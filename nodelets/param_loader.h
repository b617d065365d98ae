// SPDX-License-Identifier: BSD-3-Clause
// The one way a nodelet reads its private parameters: every missing or mistyped parameter is collected and
// reported at once, with its resolved name (as the core's YamlReader does for files). Values that fly live
// in config files (read by the core loaders, which name their file); ROS parameters carry file paths and
// launch-level choices. optional() is only for settings whose default is documented in the launch file.
#pragma once

#include <ros/ros.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "omav_inspection/common/vehicle_model.h"

namespace omav_inspection {

// Sets ~wired = true: this nodelet has advertised and subscribed everything (its odometry subscription
// last). The lockstep plant waits for the stages it is told to (plant_sim's ~lockstep_waits_for), because
// roscpp counts all subscribers of one process as a single connection.
inline void markWired(ros::NodeHandle& pnh) { pnh.setParam("wired", true); }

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

  // A list of exactly `size` numbers (int or double; roscpp would read true/false as 1/0).
  std::vector<double> numbers(const std::string& name, std::size_t size, const std::string& meaning) {
    XmlRpc::XmlRpcValue v;
    std::vector<double> out;
    if (!pnh_.getParam(name, v)) {
      problems_.push_back(pnh_.resolveName(name) + " (" + meaning + ") is missing");
      return out;
    }
    bool ok = v.getType() == XmlRpc::XmlRpcValue::TypeArray && static_cast<std::size_t>(v.size()) == size;
    for (int i = 0; ok && i < v.size(); ++i) {
      const auto type = v[i].getType();
      ok = type == XmlRpc::XmlRpcValue::TypeInt || type == XmlRpc::XmlRpcValue::TypeDouble;
      if (ok) out.push_back(type == XmlRpc::XmlRpcValue::TypeInt ? static_cast<int>(v[i]) : static_cast<double>(v[i]));
    }
    if (!ok) {
      problems_.push_back(pnh_.resolveName(name) + " (" + meaning + ") needs a list of " + std::to_string(size) +
                          " numbers");
      out.clear();
    }
    return out;
  }

  // A parameter this nodelet no longer reads: refused with where its value lives now, so an old launch file
  // cannot believe it still sets it.
  void moved(const std::string& name, const std::string& now) {
    if (pnh_.hasParam(name)) problems_.push_back(pnh_.resolveName(name) + " is no longer read: " + now);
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
// The onboard stack reads no experiment file: unless `reads_experiment` (the plant and the recorder), an
// `experiment` parameter left by an old launch file is refused rather than ignored.
inline VehicleModel loadVehicle(ParamLoader& params, bool reads_experiment = false) {
  if (!reads_experiment) {
    params.moved("experiment", "the onboard stack reads no experiment file (experiment.launch resolves it)");
    params.moved("experiments_dir", "the onboard stack reads no experiment file (experiment.launch resolves it)");
  }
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
