// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/common/envelope.h"

#include "omav_inspection/common/refusals.h"
#include "omav_inspection/common/yaml_reader.h"

namespace omav_inspection {

void Envelope::validate() const {
  Refusals r("envelope");
  r.positive("position_m", position_m);
  r.positive("speed_m_s", speed_m_s);
  r.positive("rate_rad_s", rate_rad_s);
  r.positive("acceleration_m_s2", acceleration_m_s2);
  r.positive("angular_acceleration_rad_s2", angular_acceleration_rad_s2);
  r.positive("force_n", force_n);
  r.positive("torque_nm", torque_nm);
  r.throwIfAny();
}

Envelope envelopeFromYaml(const YAML::Node& root, const std::string& source) {
  YamlReader y(root, "controller config", source);
  Envelope e;
  e.position_m = y.number("envelope.position_m");
  e.speed_m_s = y.number("envelope.speed_m_s");
  e.rate_rad_s = y.number("envelope.rate_rad_s");
  e.acceleration_m_s2 = y.number("envelope.acceleration_m_s2");
  e.angular_acceleration_rad_s2 = y.number("envelope.angular_acceleration_rad_s2");
  e.force_n = y.number("envelope.force_n");
  e.torque_nm = y.number("envelope.torque_nm");
  return y.checked(e);
}

}  // namespace omav_inspection
