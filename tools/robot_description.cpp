// SPDX-License-Identifier: BSD-3-Clause
// Prints the vehicle's URDF (common/robot_description.h) for the robot_description parameter, made at launch from
// vehicle.yaml (Debian has no xacro):
//   robot_description <vehicle.yaml> [<arm_pitch_deg>]
//   robot_description <vehicle.yaml> --experiment <name or path> <experiments_dir>
// <arm_pitch_deg> [deg] overrides tool.pitch_deg (an empty argument keeps it: launch files pass their arg as is);
// --experiment reads the experiment file's arm_pitch_deg, as experiment.launch gives it to every nodelet. Exits 1
// with the reason on stderr (and nothing on stdout) if anything is refused.
#include "omav_inspection/common/robot_description.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>

#include "omav_inspection/common/vehicle_model.h"

namespace {

double parseDegrees(const std::string& text, const std::string& where) {
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(value))
    throw std::invalid_argument(where + " = '" + text + "' is not a finite number of degrees");
  return value;
}

double experimentArmPitchDeg(const std::string& name, const std::string& dir) {
  const std::string path = std::ifstream(name).good() ? name : dir + "/" + name + ".yaml";
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const std::exception& e) {
    throw std::invalid_argument("cannot read experiment '" + path + "': " + e.what());
  }
  if (!root.IsMap() || !root["arm_pitch_deg"] || !root["arm_pitch_deg"].IsScalar())
    throw std::invalid_argument(path + ": no scalar arm_pitch_deg");
  return parseDegrees(root["arm_pitch_deg"].Scalar(), path + ": arm_pitch_deg");
}

}  // namespace

int main(int argc, char** argv) {
  const std::string usage =
      "usage: robot_description <vehicle.yaml> [<arm_pitch_deg>]\n"
      "       robot_description <vehicle.yaml> --experiment <name or path> <experiments_dir>";
  try {
    if (argc < 2 || argc > 5 || argc == 4) throw std::invalid_argument(usage);
    omav_inspection::VehicleModel vehicle = omav_inspection::loadVehicleModel(argv[1]);
    if (argc == 3 && std::string(argv[2]) == "--experiment") throw std::invalid_argument(usage);
    if (argc == 3 && argv[2][0] != '\0') vehicle.tool_pitch_rad = parseDegrees(argv[2], "arm_pitch_deg") * M_PI / 180.0;
    if (argc == 5) {
      if (std::string(argv[2]) != "--experiment") throw std::invalid_argument(usage);
      vehicle.tool_pitch_rad = experimentArmPitchDeg(argv[3], argv[4]) * M_PI / 180.0;
    }
    std::cout << omav_inspection::robotDescriptionUrdf(vehicle);  // validates the model with the arm
  } catch (const std::exception& e) {
    std::cerr << "robot_description: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
