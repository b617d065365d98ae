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

FailsafePolicy::Answer FailsafePolicy::sample(double t_s, double previous_s) {
  if (engaged_) {
    if (!(t_s > newest_sample_s_)) {  // not fresh: the count starts over
      fresh_in_a_row_ = 0;
      return Answer::kNone;
    }
    // In a row: this sample's odometry predecessor was the last matched one (an intermittent estimator
    // leaves gaps and never releases it).
    fresh_in_a_row_ = (fresh_in_a_row_ > 0 && previous_s == newest_sample_s_) ? fresh_in_a_row_ + 1 : 1;
    newest_sample_s_ = t_s;
    if (!(t_s > last_command_s_)) return Answer::kNone;  // counted; a command with this stamp went out
    last_command_s_ = t_s;
    if (fresh_in_a_row_ < params_.recovery_samples) return Answer::kFailsafe;
    engaged_ = false;
    fresh_in_a_row_ = 0;
    return Answer::kNormal;
  }
  if (started_ && !(t_s > last_command_s_)) return Answer::kNone;  // not newer than what went out
  started_ = true;
  newest_sample_s_ = std::max(newest_sample_s_, t_s);
  last_command_s_ = t_s;
  return Answer::kNormal;
}

bool FailsafePolicy::failsafeFor(double t_s, double previous_s) {
  if (!engaged_ || !(t_s > last_command_s_)) return false;
  const bool may_release = fresh_in_a_row_ >= params_.recovery_samples - 1 && previous_s == newest_sample_s_;
  if (may_release) return false;  // its estimate answers it: normally, releasing the failsafe
  last_command_s_ = t_s;
  return true;
}

bool FailsafePolicy::tick(double now_s, bool inputs_stale, bool odometry_stale, double* stamp_s) {
  if (!started_) return false;  // nothing flew yet: no failsafe before the first command
  if (!engaged_) {
    if (!inputs_stale) return false;
    engaged_ = true;
    fresh_in_a_row_ = 0;
    ++engagements_;
  }
  if (!odometry_stale) return false;  // samples arrive: each is answered (failsafeFor, sample)
  // Strictly after the last command (the allocator drops a repeated or older stamp).
  last_command_s_ = std::max(now_s, last_command_s_ + 1e-6);
  *stamp_s = last_command_s_;
  return true;
}

}  // namespace omav_inspection
