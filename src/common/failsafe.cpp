// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/common/failsafe.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "omav_inspection/common/yaml_reader.h"

namespace omav_inspection {

void FailsafeParams::validate() const {
  std::ostringstream s;
  if (!std::isfinite(odometry_timeout_s) || odometry_timeout_s <= 0.0)
    s << "failsafe: odometry_timeout_s = " << odometry_timeout_s << " is invalid: must be finite and > 0";
  else if (!(thrust_fraction > 0.0 && thrust_fraction < 1.0))
    s << "failsafe: thrust_fraction = " << thrust_fraction << " is invalid: must be in (0, 1)";
  if (!s.str().empty()) throw std::invalid_argument(s.str());
}

FailsafeParams failsafeParamsFromYaml(const YAML::Node& root, const std::string& source) {
  YamlReader y(root, "controller config", source);
  FailsafeParams p;
  p.odometry_timeout_s = y.number("failsafe.odometry_timeout_s");
  p.thrust_fraction = y.number("failsafe.thrust_fraction");
  y.throwIfProblems();
  y.validated([&] { p.validate(); });
  return p;
}

}  // namespace omav_inspection
