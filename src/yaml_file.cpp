// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/yaml_file.h"

#include <yaml-cpp/yaml.h>

#include <stdexcept>

namespace omav_inspection {

YAML::Node loadYamlFile(const std::string& path, const std::string& what) {
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(what + ": cannot read '" + path + "': " + e.what());
  }
}

}  // namespace omav_inspection
