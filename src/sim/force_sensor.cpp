// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/sim/force_sensor.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <stdexcept>

#include "omav_inspection/common/refusals.h"
#include "omav_inspection/common/yaml_reader.h"

namespace omav_inspection {
namespace {
constexpr std::uint64_t kForceSensorNoisePurpose = 0xF0C3;  // SeededStream purpose: this sensor's noise
}  // namespace

void ForceSensorParams::validate() const {
  Refusals r("force sensor");
  if (!(std::isfinite(rate_hz) && rate_hz >= 10.0 && rate_hz <= 10000.0))
    r.refuse("force_sensor.rate_hz", rate_hz, "must be in [10, 10000] Hz");
  if (!(std::isfinite(resolution_n) && resolution_n >= 0.0 && resolution_n <= 10.0))
    r.refuse("force_sensor.resolution_n", resolution_n, "must be in [0, 10] N (0: not rounded)");
  if (!(std::isfinite(noise_n) && noise_n >= 0.0 && noise_n <= 10.0))
    r.refuse("force_sensor.noise_n", noise_n, "must be in [0, 10] N");
  if (surface.empty()) r.refuse("force_sensor.surface", "must name a surface");
  r.throwIfAny();
}

ForceSensorParams forceSensorParamsFromYaml(YamlReader& y) {
  ForceSensorParams p;
  p.surface = y.text("surface");
  p.rate_hz = y.number("rate_hz");
  p.resolution_n = y.number("resolution_n");
  p.noise_n = y.number("noise_n");
  y.refuseUnknownKeys("", {"surface", "rate_hz", "resolution_n", "noise_n"});
  return p;
}

ForceSensorParams forceSensorParamsFromYaml(const YAML::Node& block, const std::string& source) {
  YamlReader y(block, "force sensor", source);
  const ForceSensorParams p = forceSensorParamsFromYaml(y);
  return y.checked(p);
}

ForceSensor::ForceSensor(const ForceSensorParams& params, double physics_dt_s, std::uint64_t seed)
    : params_(params), dt_s_(physics_dt_s), noise_(seed, kForceSensorNoisePurpose) {
  params_.validate();
  if (!(std::isfinite(dt_s_) && dt_s_ > 0.0 && dt_s_ <= 0.5 / params_.rate_hz))
    throw std::invalid_argument("force sensor: physics dt " + std::to_string(dt_s_) +
                                " s must be > 0 and at most half the sensor period");
}

long ForceSensor::dueStep(long k) const {
  return std::lround(static_cast<double>(k) / (params_.rate_hz * dt_s_));  // nearest; halves away from zero
}

std::optional<ForceSensor::Sample> ForceSensor::afterStep(long step, const Vector3& true_force_W) {
  while (dueStep(next_) < step) ++next_;  // a step skipped (a restart later in time): its samples are gone
  if (dueStep(next_) != step) return std::nullopt;
  ++next_;
  Sample s;
  s.t_s = static_cast<double>(step) * dt_s_;
  for (int i = 0; i < 3; ++i) {
    const double f = (true_force_W.allFinite() ? true_force_W[i] : 0.0) + params_.noise_n * noise_.normal();
    s.force_W[i] = params_.resolution_n > 0.0 ? params_.resolution_n * std::round(f / params_.resolution_n) : f;
  }
  return s;
}

}  // namespace omav_inspection
