// SPDX-License-Identifier: BSD-3-Clause
// The one way a nodelet admits a stamped input: the message check (frame, content) and the core's
// InputWatchdog (stamp against the clock), each refusal counted under the input's name.
#pragma once

#include <ros/ros.h>

#include "omav_inspection/common/input_watchdog.h"
#include "ros_conversions.h"

namespace omav_inspection {

// True if the sample may be acted on. *timeline_reset: the clock went back (a bag loop): restart.
inline bool admit(InputWatchdog& watchdog, MsgCheck check, const ros::Time& stamp, bool* timeline_reset) {
  *timeline_reset = false;
  if (check == MsgCheck::kFrame) {
    watchdog.countFrame();
    return false;
  }
  if (check == MsgCheck::kInvalid) {
    watchdog.countInvalid();
    return false;
  }
  return watchdog.offer(stamp.toSec(), ros::Time::now().toSec(), timeline_reset) == InputWatchdog::Verdict::kFresh;
}

// Adds every counter of `watchdog` to a diagnostics status.
template <typename Status>
void reportInput(const InputWatchdog& watchdog, Status& stat) {
  watchdog.report([&](const std::string& key, unsigned long value) { stat.add(key, value); });
}

}  // namespace omav_inspection
