// SPDX-License-Identifier: BSD-3-Clause
// command/trajectory with two or more points -> the knots of a Trajectory, and the Trajectories the controller
// follows (ROS-free, but the nodelet's own bookkeeping).
#pragma once

#include <trajectory_msgs/MultiDOFJointTrajectory.h>

#include <cstdint>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "omav_inspection/common/envelope.h"
#include "omav_inspection/planning/trajectory.h"
#include "reference_conversions.h"

namespace omav_inspection {

// What a reference may be: position, twist and acceleration inside the controller's envelope.
inline bool withinEnvelope(const Envelope& envelope, const ControlReference& r) {
  return envelope.position(r.p_W) && envelope.twist(r.v_W, r.omega_W) && envelope.acceleration(r.a_W, r.alpha_W);
}

// Knot k at header.stamp + time_from_start of point k, its state as fromMsg(point) reads it (transforms[0],
// velocities[0], accelerations[0]; a missing twist or acceleration is zero). False with the first problem in
// *problem if a point's time is off ROS time's range, it has no transform or a non-finite value, is outside
// `envelope`, or the knots fail Trajectory::validate (times not strictly increasing). The frame is the caller's.
inline bool knotsFromMsg(const trajectory_msgs::MultiDOFJointTrajectory& msg, const Envelope& envelope,
                         std::vector<TrajectoryKnot>* knots, std::string* problem) {
  knots->clear();
  knots->reserve(msg.points.size());
  for (std::size_t k = 0; k < msg.points.size(); ++k) {
    TrajectoryKnot knot;
    // summed in ns: a knot at an odometry stamp gets that stamp's toSec() exactly (not one rounding off it)
    const std::int64_t t_ns =
        static_cast<std::int64_t>(msg.header.stamp.toNSec()) + msg.points[k].time_from_start.toNSec();
    const bool in_range = t_ns >= 0 && t_ns < (std::int64_t{1} << 32) * 1'000'000'000;  // what ros::Time holds
    ros::Time t;
    if (in_range) t.fromNSec(static_cast<std::uint64_t>(t_ns));
    knot.t_s = t.toSec();
    const char* bad = !in_range                               ? "time off the ROS time range"
                      : !fromMsg(msg.points[k], &knot.state)  ? "no transform or a non-finite value"
                      : !withinEnvelope(envelope, knot.state) ? "outside the envelope (position, twist or acceleration)"
                                                              : nullptr;
    if (bad != nullptr) {
      std::ostringstream s;
      s << "point " << k << ": " << bad;
      *problem = s.str();
      return false;
    }
    knots->push_back(knot);
  }
  *problem = Trajectory::validate(*knots);
  return problem->empty();
}

// The Trajectories the controller follows, on the odometry clock: the one followed, a pending replacement
// that takes over from its first knot's time on (so the planner starts it at the state it sampled from the
// old one: continuous), and the one it replaced, which still answers stamps before the takeover. Swaps only:
// update() and sample() do not allocate.
class TrajectoryFollower {
 public:
  bool active() const { return active_; }
  bool pending() const { return pending_; }
  const Trajectory& followed() const { return followed_; }

  // Pending from now on; supersedes a pending one that has not started.
  void offer(Trajectory trajectory) {
    next_ = std::move(trajectory);
    pending_ = true;
  }
  // Neither followed nor pending: another source (a set point, a one-point trajectory) took over.
  void stop() { active_ = pending_ = replaced_valid_ = false; }

  // At each odometry stamp t_s: the pending one takes over once t_s reaches its start. True once per followed
  // Trajectory, at the first stamp after its last knot (it is then held there).
  bool update(double t_s) {
    if (pending_ && t_s >= next_.start_s()) {
      replaced_valid_ = active_;
      if (active_) std::swap(replaced_, followed_);
      std::swap(followed_, next_);
      active_ = true;
      pending_ = ended_ = false;
    }
    if (!active_ || ended_ || !(t_s > followed_.end_s())) return false;
    ended_ = true;
    return true;
  }

  // The reference at t_s if a Trajectory gives it; false if the source it replaced does (a stamp before the
  // first takeover), or none is followed.
  bool sample(double t_s, ControlReference* r) const {
    if (pending_ && t_s >= next_.start_s()) {
      *r = next_.sample(t_s);
    } else if (active_ && t_s >= followed_.start_s()) {
      *r = followed_.sample(t_s);
    } else if (active_ && replaced_valid_) {
      *r = replaced_.sample(t_s);
    } else {
      return false;
    }
    return true;
  }

 private:
  Trajectory followed_, next_, replaced_;
  bool active_ = false, pending_ = false, replaced_valid_ = false, ended_ = false;
};

}  // namespace omav_inspection
