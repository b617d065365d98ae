// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/common/failsafe.h"

#include <algorithm>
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
  if (!(recovery_samples >= 1 && recovery_samples <= 1000))
    r.refuse("recovery_samples", recovery_samples, "must be in [1, 1000]");
  r.throwIfAny();
}

FailsafeParams failsafeParamsFromYaml(const YAML::Node& root, const std::string& source) {
  YamlReader y(root, "controller config", source);
  FailsafeParams p;
  p.odometry_timeout_s = y.number("failsafe.odometry_timeout_s");
  p.thrust_fraction = y.number("failsafe.thrust_fraction");
  p.recovery_samples =
      static_cast<int>(y.integer("failsafe.recovery_samples", -999999, 999999, "must be a whole number"));
  return y.checked(p);
}

FailsafePolicy::FailsafePolicy(const FailsafeParams& params) : params_(params) { params_.validate(); }

void FailsafePolicy::reset() {
  started_ = engaged_ = false;
  newest_sample_s_ = last_command_s_ = 0.0;
  fresh_in_a_row_ = 0;
}

bool FailsafePolicy::sample(double t_s) {
  if (started_ && t_s < last_command_s_) {  // older than what went out: never answered
    fresh_in_a_row_ = 0;
    return false;
  }
  if (engaged_) {
    if (!(t_s > last_command_s_) || !(t_s > newest_sample_s_)) {  // not fresh (old or a repeat): start over
      fresh_in_a_row_ = 0;
      return false;
    }
    newest_sample_s_ = t_s;
    if (++fresh_in_a_row_ < params_.recovery_samples) return false;
    engaged_ = false;
  }
  started_ = true;
  newest_sample_s_ = std::max(newest_sample_s_, t_s);
  last_command_s_ = std::max(last_command_s_, t_s);
  fresh_in_a_row_ = 0;
  return true;
}

bool FailsafePolicy::tick(double now_s, double* stamp_s) {
  if (!started_) return false;  // nothing flew yet: no failsafe before the first command
  if (!engaged_) {
    if (!(now_s - newest_sample_s_ > params_.odometry_timeout_s)) return false;
    engaged_ = true;
    fresh_in_a_row_ = 0;
    ++engagements_;
  }
  // Strictly after the last command (a repeated stamp would make the allocator repeat its last answer).
  last_command_s_ = std::max(now_s, last_command_s_ + 1e-6);
  *stamp_s = last_command_s_;
  return true;
}

}  // namespace omav_inspection
