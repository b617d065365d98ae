// SPDX-License-Identifier: BSD-3-Clause
// Shared by the rostest nodes: wait on a condition while spinning, never asserting on time.
#pragma once

#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>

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

// This node's /clock, for nodelets under test on sim time (use_sim_time): they check stamps against it. It
// never goes back unless told to (that is a new timeline, a bag loop); after a jump of more than 10 ms it
// gives the new time 0.2 s of wall time to arrive before samples stamped in it do.
class SimClock {
 public:
  SimClock(ros::NodeHandle& nh, std::int64_t start_ns) : pub_(nh.advertise<rosgraph_msgs::Clock>("/clock", 10, true)) {
    set(start_ns);
  }

  void set(std::int64_t t_ns, bool back = false) {
    if (!back) t_ns = std::max(t_ns, ns_);
    rosgraph_msgs::Clock c;
    c.clock.fromNSec(static_cast<std::uint64_t>(t_ns));
    pub_.publish(c);
    if (std::abs(t_ns - ns_) > 10'000'000) ros::WallDuration(0.2).sleep();
    ns_ = t_ns;
  }
  std::int64_t ns() const { return ns_; }

  // Waits for pred() while moving the clock on by step_ns every 5 ms of wall time: the nodelets report their
  // diagnostics on ROS time, which stands still otherwise.
  template <typename Pred>
  bool advanceUntil(Pred pred, double timeout_s, std::int64_t step_ns = 500'000) {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout_s);
    while (ros::ok() && ros::WallTime::now() < end) {
      if (waitFor(pred, 0.005)) return true;
      set(ns_ + step_ns);
    }
    return pred();
  }

 private:
  ros::Publisher pub_;
  std::int64_t ns_ = 0;
};

}  // namespace omav_inspection::test
