// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/sim/ndt_sensor.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "omav_inspection/common/refusals.h"
#include "omav_inspection/common/yaml_reader.h"

namespace omav_inspection {
namespace {

constexpr std::uint64_t kNdtSensorStream = 0x6e64745f656c6563ull;  // SeededStream purpose: "ndt_elec"
constexpr double kTimeTolerance_s = 1e-9;  // [s] a sample at k * 4 ms is "at" a due time despite rounding

const std::vector<std::string>& keys() {
  static const std::vector<std::string> kKeys = {
      "min_force_n", "dwell_s", "period_s", "noise_potential_mv", "noise_resistance_kohm", "reference_force_n"};
  return kKeys;
}

}  // namespace

void NdtSensorParams::validate() const {
  Refusals r("ndt sensor");
  r.positive("ndt_sensor.min_force_n", min_force_n);
  if (!(dwell_s > 0.0 && dwell_s <= 10.0)) r.refuse("ndt_sensor.dwell_s", dwell_s, "must be in (0, 10] s");
  if (!(period_s >= 0.05 && period_s <= 10.0)) r.refuse("ndt_sensor.period_s", period_s, "must be in [0.05, 10] s");
  r.nonNegative("ndt_sensor.noise_potential_mv", noise_potential_mv);
  r.nonNegative("ndt_sensor.noise_resistance_kohm", noise_resistance_kohm);
  // (against an invalid min_force_n only the latter is refused)
  const bool below_min = std::isfinite(min_force_n) && min_force_n > 0.0 && reference_force_n < min_force_n;
  if (!std::isfinite(reference_force_n) || reference_force_n <= 0.0 || below_min)
    r.refuse("ndt_sensor.reference_force_n", reference_force_n, "must be finite and >= ndt_sensor.min_force_n");
  r.throwIfAny();
}

NdtSensorParams ndtSensorParamsFromYaml(YamlReader& block) {
  block.refuseUnknownKeys("", keys());
  NdtSensorParams p;
  p.min_force_n = block.number("min_force_n");
  p.dwell_s = block.number("dwell_s");
  p.period_s = block.number("period_s");
  p.noise_potential_mv = block.number("noise_potential_mv");
  p.noise_resistance_kohm = block.number("noise_resistance_kohm");
  p.reference_force_n = block.number("reference_force_n");
  return p;
}

NdtSensorParams ndtSensorParamsFromYaml(const YAML::Node& block, const std::string& source) {
  YAML::Node root(YAML::NodeType::Map);
  if (block.IsDefined()) root["ndt_sensor"] = block;  // paths as in plant.yaml: ndt_sensor.dwell_s
  YamlReader y(root, "ndt sensor", source);
  YamlReader at = y.at("ndt_sensor");
  return y.checked(ndtSensorParamsFromYaml(at));
}

NdtSensor::NdtSensor(const NdtSensorParams& params, const NdtField& field, std::uint64_t seed)
    : params_(params), field_(field), seed_(seed), noise_(seed, kNdtSensorStream) {
  params_.validate();
  field_.validate();
}

void NdtSensor::reset() {
  noise_ = SeededStream(seed_, kNdtSensorStream);
  in_contact_ = false;
  next_reading_s_ = 0.0;
  last_t_s_ = 0.0;
  has_last_ = false;
  readings_ = 0;
}

std::optional<NdtReading> NdtSensor::update(double t_s, const Vector3& point_W, double normal_force_n) {
  const bool time_ok = std::isfinite(t_s) && (!has_last_ || t_s > last_t_s_);
  if (std::isfinite(t_s)) {
    last_t_s_ = has_last_ ? std::max(last_t_s_, t_s) : t_s;
    has_last_ = true;
  }
  // NaN force fails the comparison: no contact.
  const bool pressed =
      time_ok && normal_force_n >= params_.min_force_n && std::isfinite(normal_force_n) && point_W.allFinite();
  if (!pressed) {
    in_contact_ = false;  // the dwell restarts with the next contact
    return std::nullopt;
  }
  if (!in_contact_) {
    in_contact_ = true;
    next_reading_s_ = t_s + params_.dwell_s;
  }
  if (t_s < next_reading_s_ - kTimeTolerance_s) return std::nullopt;
  next_reading_s_ += params_.period_s;
  if (next_reading_s_ < t_s + kTimeTolerance_s) next_reading_s_ = t_s + params_.period_s;  // a gap: skip, no burst

  const double gain = std::max(1.0, params_.reference_force_n / normal_force_n);  // a lighter contact is noisier
  NdtReading r;
  r.t_s = t_s;
  r.potential_mv = field_.potentialAt_mv(point_W) + params_.noise_potential_mv * gain * noise_.normal();
  r.resistance_kohm = std::max(kMinNdtResistance_kohm, field_.resistanceAt_kohm(point_W) +
                                                           params_.noise_resistance_kohm * gain * noise_.normal());
  r.force_n = normal_force_n;
  r.point_W = point_W;
  ++readings_;
  return r;
}

}  // namespace omav_inspection
