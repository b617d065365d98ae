// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "omav_inspection/common/types.h"
#include "omav_inspection/common/vehicle_model.h"

namespace omav_inspection {

// Predicts what the actuators are doing, given what they were told: the command delay (whole samples),
// the first-order rotor speed response (exact discretisation) and the tilt rate limit. wrench_applied is
// forwardWrench(predicted state), so actuator lag is not mistaken for an external wrench.
class ActuatorPredictor {
 public:
  explicit ActuatorPredictor(const VehicleModel& vehicle);

  void reset(const ActuatorState& state);
  // Called once per control sample with the command just sent and dt_s = time since the previous sample.
  // Returns the predicted actuator state at the middle of the coming interval (until the next sample).
  const ActuatorState& step(const ActuatorState& command, double dt_s);
  const ActuatorState& predicted() const { return predicted_; }
  const ActuatorState& state() const { return state_; }  // at the end of the coming interval

 private:
  static constexpr int kMaxDelaySamples = 16;
  VehicleModel vehicle_;
  ActuatorState state_;
  ActuatorState predicted_;
  ActuatorState queue_[kMaxDelaySamples];
  int queue_len_ = 0;
  int queue_head_ = 0;
};

}  // namespace omav_inspection
