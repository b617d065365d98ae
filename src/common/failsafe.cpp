// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/common/failsafe.h"

#include <cmath>
#include <stdexcept>

#include "omav_inspection/common/refusals.h"
#include "omav_inspection/common/yaml_reader.h"

namespace omav_inspection {

void FailsafeParams::validate() const {
  Refusals r("failsafe");
  r.positive("odometry_timeout_s", odometry_timeout_s);
  if (!(thrust_fraction > 0.0 && thrust_fraction < 1.0))
    r.refuse("thrust_fraction", thrust_fraction, "must be in (0, 1)");
  r.throwIfAny();
}

FailsafeParams failsafeParamsFromYaml(const YAML::Node& root, const std::string& source) {
  YamlReader y(root, "controller config", source);
  FailsafeParams p;
  p.odometry_timeout_s = y.number("failsafe.odometry_timeout_s");
  p.thrust_fraction = y.number("failsafe.thrust_fraction");
  return y.checked(p);
}

}  // namespace omav_inspection
