// SPDX-License-Identifier: BSD-3-Clause
// Shared by the rostest nodes: wait on a condition while spinning, never asserting on time.
#pragma once

#include <ros/ros.h>

namespace omav_inspection::test {

// Spins until pred() holds or timeout_s of wall time pass; returns pred().
template <typename Pred>
bool waitFor(Pred pred, double timeout_s, double poll_s = 0.001) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout_s);
  while (ros::ok() && ros::WallTime::now() < end) {
    ros::spinOnce();
    if (pred()) return true;
    ros::WallDuration(poll_s).sleep();
  }
  return pred();
}

}  // namespace omav_inspection::test
