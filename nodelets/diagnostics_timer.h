// SPDX-License-Identifier: BSD-3-Clause
// How the flight nodelets drive their diagnostic_updater::Updater: on ROS time (sim time in simulation).
#pragma once

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>

#include <cmath>
#include <memory>

namespace omav_inspection {

// [s] ~diagnostic_period, the period diagnostic_updater::Updater reads (default 1 s); a value that is not a
// number >= 1 ms is reported and replaced by the default (diagnostics are not worth refusing to fly).
inline double diagnosticPeriod(const ros::NodeHandle& pnh) {
  double period_s = 1.0;
  pnh.param("diagnostic_period", period_s, period_s);
  if (std::isfinite(period_s) && period_s >= 0.001) return period_s;
  ROS_WARN("%s = %g is not a period >= 0.001 s: diagnostics every 1 s", pnh.resolveName("diagnostic_period").c_str(),
           period_s);
  return 1.0;
}

// A ROS-time timer of ~diagnostic_period calling update(). After the clock went back (a bag loop) it calls
// force_update(): Updater alone would stay silent until the clock reached the old timeline's next report.
// Create it last in onInit() (and on the refusal path): the manager's worker threads run it at once, while
// onInit() would still be building what diagnose() reads (test/rostest_load_race.test).
inline ros::Timer createDiagnosticsTimer(ros::NodeHandle& nh, const ros::NodeHandle& pnh,
                                         diagnostic_updater::Updater* updater) {
  auto last = std::make_shared<ros::Time>();
  return nh.createTimer(ros::Duration(diagnosticPeriod(pnh)), [updater, last](const ros::TimerEvent&) {
    const ros::Time now = ros::Time::now();
    if (now < *last)
      updater->force_update();
    else
      updater->update();
    *last = now;
  });
}

}  // namespace omav_inspection
