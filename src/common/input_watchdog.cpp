// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/common/input_watchdog.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "omav_inspection/common/refusals.h"
#include "omav_inspection/common/yaml_reader.h"

namespace omav_inspection {

void InputWatchdogParams::validate() const {
  Refusals r("input watchdog");
  r.positive("max_future_s", max_future_s);
  r.positive("max_age_s", max_age_s);
  r.positive("timeout_s", timeout_s);
  r.positive("period_s", period_s);
  r.positive("clock_reset_s", clock_reset_s);
  r.throwIfAny();
}

InputWatchdogParams inputWatchdogParamsFromYaml(const YAML::Node& root, InputKind kind, const std::string& source) {
  YamlReader y(root, "controller config", source);
  // Each value is checked under its key in the file (validate() would name the struct's fields).
  auto seconds = [&y](const std::string& key) {
    const double value = y.number(key);
    if (y.has(key) && !(std::isfinite(value) && value > 0.0)) y.fail(key, "must be finite and > 0 [s]");
    return value;
  };
  InputWatchdogParams p;
  p.max_future_s = seconds("inputs.max_future_s");
  p.clock_reset_s = seconds("inputs.clock_reset_s");
  if (kind == InputKind::kSample || kind == InputKind::kCommand) {
    const double sample_max_age_s = seconds("inputs.sample_max_age_s");
    const double command_max_age_s = seconds("inputs.command_max_age_s");
    if (command_max_age_s < sample_max_age_s)
      y.fail("inputs.command_max_age_s",
             "must be >= inputs.sample_max_age_s (the allocator must not drop "
             "what the controller accepted)");
    p.max_age_s = kind == InputKind::kSample ? sample_max_age_s : command_max_age_s;
    p.period_s = seconds("inputs.sample_period_s");
    p.timeout_s = seconds("failsafe.odometry_timeout_s");
  } else {
    p.timeout_s = seconds("inputs.reference_timeout_s");
    p.max_age_s = p.timeout_s;
    p.period_s = seconds("inputs.reference_period_s");
  }
  return y.checked(p);
}

InputWatchdog::InputWatchdog(std::string name, const InputWatchdogParams& params)
    : name_(std::move(name)), params_(params) {
  params_.validate();
}

void InputWatchdog::reset() {
  received_ = false;
  last_stamp_s_ = last_fresh_now_s_ = 0.0;
  have_clock_ = false;
  last_now_s_ = 0.0;
}

InputWatchdog::Verdict InputWatchdog::offer(double stamp_s, double now_s, bool* timeline_reset) {
  if (timeline_reset != nullptr) *timeline_reset = false;
  if (have_clock_ && now_s < last_now_s_ - params_.clock_reset_s) {  // the clock went back: a new timeline
    reset();
    ++timeline_resets_;
    if (timeline_reset != nullptr) *timeline_reset = true;
  }
  have_clock_ = true;
  last_now_s_ = std::max(last_now_s_, now_s);
  if (!(stamp_s > 0.0)) {  // ROS time 0 is "unset": no sample is that old
    ++late_;
    return Verdict::kLate;
  }
  if (!(stamp_s - now_s <= params_.max_future_s)) {
    ++future_;
    return Verdict::kFuture;
  }
  if (received_ && stamp_s == last_stamp_s_) {
    ++repeated_;
    return Verdict::kRepeated;
  }
  if (received_ && stamp_s < last_stamp_s_) {
    ++old_;
    return Verdict::kOld;
  }
  if (!(now_s - stamp_s <= params_.max_age_s)) {
    ++late_;
    return Verdict::kLate;
  }
  if (received_) {
    const double gap_periods = (stamp_s - last_stamp_s_) / params_.period_s;
    if (gap_periods > 1.5) missed_ += static_cast<unsigned long>(std::min(std::nearbyint(gap_periods) - 1.0, 1e9));
  }
  received_ = true;
  last_stamp_s_ = stamp_s;
  last_fresh_now_s_ = now_s;
  ++fresh_;
  return Verdict::kFresh;
}

bool InputWatchdog::stale(double now_s) const {
  // The clock went back since the last fresh sample: a new timeline without a sample yet is stale too.
  return !received_ || !(now_s - last_fresh_now_s_ <= params_.timeout_s) ||
         now_s < last_fresh_now_s_ - params_.clock_reset_s;
}

}  // namespace omav_inspection
