// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>

namespace YAML {
class Node;
}

namespace omav_inspection {

// Parses a YAML file; a missing or malformed file becomes std::invalid_argument("<what>: cannot read ...").
YAML::Node loadYamlFile(const std::string& path, const std::string& what);

}  // namespace omav_inspection
