// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/allocation/actuator_predictor.h"

#include <algorithm>
#include <cmath>

namespace omav_inspection {

ActuatorPredictor::ActuatorPredictor(const VehicleModel& vehicle) : vehicle_(vehicle) { vehicle_.validate(); }

void ActuatorPredictor::reset(const ActuatorState& state) {
  state_ = state;
  predicted_ = state;
  queue_len_ = 0;
  queue_head_ = 0;
}

const ActuatorState& ActuatorPredictor::step(const ActuatorState& command, double dt_s) {
  // Ring buffer of the last commands; the one sent `delay` samples ago is what the actuators now follow.
  queue_head_ = (queue_head_ + 1) % kMaxDelaySamples;
  queue_[queue_head_] = command;
  queue_len_ = std::min(queue_len_ + 1, kMaxDelaySamples);
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) return predicted_;
  const int delay_samples =
      std::min(kMaxDelaySamples - 1, static_cast<int>(std::lround(vehicle_.command_delay_s / dt_s)));
  if (delay_samples >= queue_len_) return predicted_;  // nothing has reached the actuators yet
  const ActuatorState& target = queue_[(queue_head_ - delay_samples + kMaxDelaySamples) % kMaxDelaySamples];

  // Exact first-order response over the interval; report its midpoint (the interval's mean thrust to
  // first order), keep the end as the start of the next interval.
  const double tau = vehicle_.rotor_time_constant_s;
  const double k_mid = 1.0 - std::exp(-0.5 * dt_s / tau);
  const double k_end = 1.0 - std::exp(-dt_s / tau);
  const double max_tilt_step = vehicle_.tilt_rate_max_rad_s * dt_s;
  for (int i = 0; i < kNumRotors; ++i) {
    const double error = target.rotor_speed_rad_s[i] - state_.rotor_speed_rad_s[i];
    predicted_.rotor_speed_rad_s[i] = state_.rotor_speed_rad_s[i] + k_mid * error;
    state_.rotor_speed_rad_s[i] += k_end * error;
  }
  for (int g = 0; g < kNumGroups; ++g) {
    const double step = std::clamp(target.tilt_rad[g] - state_.tilt_rad[g], -max_tilt_step, max_tilt_step);
    predicted_.tilt_rad[g] = state_.tilt_rad[g] + 0.5 * step;
    state_.tilt_rad[g] += step;
  }
  return predicted_;
}

}  // namespace omav_inspection
