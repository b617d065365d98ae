// SPDX-License-Identifier: BSD-3-Clause
// The surface planner nodelet's NDT side (Section VI-E): readings from ndt/measurement kept until the first update
// after their stamp, the core NdtGate's verdict on each, the accepted one out on ndt/points as an NdtPoint, the
// counters. Not thread-safe: the nodelet calls it under its mutex.
#pragma once

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>

#include <algorithm>
#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <string>

#include "omav_inspection/NdtMeasurement.h"
#include "omav_inspection/NdtPoint.h"
#include "omav_inspection/inspection/half_cell.h"
#include "omav_inspection/planning/ndt_gate.h"
#include "omav_inspection/planning/surface_planner.h"
#include "ros_conversions.h"

namespace omav_inspection {

class NdtReadings {
 public:
  // Where the tip touched at a stamp (the tip sphere's centre + its radius along z_t, from the odometry pose of
  // that stamp), or nothing if no pose is known there.
  using TipAt = std::function<std::optional<Vector3>(const ros::Time&)>;

  NdtReadings(ros::NodeHandle& nh, const NdtGate::Params& params)
      : gate_(params), points_pub_(nh.advertise<omav_inspection::NdtPoint>("ndt/points", 20)) {}

  // A reading from the sensor, kept until an update decides: frame `tool`, stamped at most kMaxFuture_s after the
  // clock (a sensor clock ahead would otherwise wait forever), at most kMaxKept waiting (a flood).
  void take(const NdtMeasurement& m, const ros::Time& now) {
    if (m.header.frame_id != kToolFrame) {
      ++invalid_frame_;
    } else if (m.header.stamp.toSec() > now.toSec() + kMaxFuture_s) {
      ++future_;
    } else if (kept_.size() >= kMaxKept) {
      ++overflow_;
    } else {
      kept_.push_back(m);
    }
  }
  void contact(double t_s, bool in_contact, double push_n) { gate_.addContact(t_s, in_contact, push_n); }
  void surface(double t_s, bool valid, double gap_m) { gate_.addSurface(t_s, valid, gap_m); }

  // At an update, before the planner's: the readings stamped before `upto` (the update's t_k less the planner's
  // estimate lag, so the surface estimates of their stamps are in) through the gate, in stamp order; the first one
  // accepted at the running measure step goes out on ndt/points and is reported to the planner.
  void decide(const ros::Time& upto, SurfacePlanner& planner, const TipAt& tip_at, const Vector3& normal_W) {
    std::sort(kept_.begin(), kept_.end(),
              [](const NdtMeasurement& a, const NdtMeasurement& b) { return a.header.stamp < b.header.stamp; });
    while (!kept_.empty() && kept_.front().header.stamp < upto) {
      const NdtMeasurement m = kept_.front();
      kept_.pop_front();
      const NdtGate::Decision d = gate_.check(m.header.stamp.toSec(), m.potential_mv, m.resistance_kohm, since_s_);
      if (d.verdict == NdtGate::Verdict::kAccepted && point_sent_) {
        ++extra_;  // the point has its reading already
        continue;
      }
      const std::optional<Vector3> tip =
          d.verdict == NdtGate::Verdict::kAccepted ? tip_at(m.header.stamp) : std::optional<Vector3>();
      if (d.verdict == NdtGate::Verdict::kAccepted && (!tip || std::abs(normal_W.norm() - 1.0) > 1e-3)) {
        ++unposed_;  // where it was taken is not known: not a point
        ROS_WARN_THROTTLE(1.0, "surface_planner: NDT reading at t = %.3f s dropped: no pose or normal at its stamp",
                          m.header.stamp.toSec());
        continue;
      }
      ++verdicts_[static_cast<int>(d.verdict)];
      // the sensor reads whenever it touches: before the measure step and while the push settles, as expected
      if (d.verdict == NdtGate::Verdict::kNotMeasuring || d.verdict == NdtGate::Verdict::kSettling) continue;
      if (d.verdict != NdtGate::Verdict::kAccepted) {
        ROS_WARN_THROTTLE(
            1.0,
            "surface_planner: NDT reading at t = %.3f s dropped at point %d: %s (in contact %.2f s, push %.2f N, "
            "gap %.3f m)",
            m.header.stamp.toSec(), planner.measurePoint(), NdtGate::verdictName(d.verdict), d.contact_s, d.push_n,
            d.gap_m);
        continue;
      }
      publish(m, d, planner, *tip, normal_W);
      planner.reportMeasurement();
      point_sent_ = true;
    }
  }

  // After the planner's update at t_k: a measure step running since then, or none.
  void afterUpdate(double t_k, bool measuring) {
    if (measuring && since_s_ < 0.0) since_s_ = t_k;
    if (!measuring) since_s_ = -1.0, point_sent_ = false;
  }

  void reset() {  // a new timeline
    kept_.clear();
    gate_.reset();
    since_s_ = -1.0;
    point_sent_ = false;
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) const {
    for (int v = 0; v < static_cast<int>(NdtGate::Verdict::kCount); ++v)
      stat.add(std::string("ndt_") + NdtGate::verdictName(static_cast<NdtGate::Verdict>(v)), verdicts_[v]);
    stat.add("ndt_extra", extra_);
    stat.add("ndt_unposed", unposed_);
    stat.add("ndt_invalid_frame", invalid_frame_);
    stat.add("ndt_future", future_);
    stat.add("ndt_overflow", overflow_);
  }

 private:
  void publish(const NdtMeasurement& m, const NdtGate::Decision& d, const SurfacePlanner& planner, const Vector3& tip_W,
               const Vector3& normal_W) {
    omav_inspection::NdtPoint p;
    p.header.stamp = m.header.stamp;
    p.header.frame_id = kWorldFrame;
    p.number = static_cast<std::uint32_t>(planner.measurePoint());
    p.attempt = static_cast<std::uint32_t>(planner.measureAttempt());
    p.position = toPoint(tip_W);
    p.normal.x = normal_W.x(), p.normal.y = normal_W.y(), p.normal.z = normal_W.z();
    p.contact_force_n = d.push_n;
    p.expected_force_n = planner.expectedForce_n(planner.stepIndex());
    p.contact_s = d.contact_s;
    p.surface_gap_m = d.gap_m;
    p.potential_mv = m.potential_mv;
    p.resistance_kohm = m.resistance_kohm;
    p.corrosion_class = corrosionClassName(classifyHalfCell(m.potential_mv));
    points_pub_.publish(p);
    ROS_INFO(
        "surface_planner: NDT point %u (attempt %u): %.1f mV (%s), %.2f kOhm, push %.2f N (law %.2f N), in contact "
        "%.2f s, ToF gap %.4f m",
        p.number, p.attempt, p.potential_mv, p.corrosion_class.c_str(), p.resistance_kohm, p.contact_force_n,
        p.expected_force_n, p.contact_s, p.surface_gap_m);
  }

  static constexpr std::size_t kMaxKept = 64;  // a sensor flooding faster than the planner decides: dropped
  static constexpr double kMaxFuture_s =
      0.25;  // [s] the InputWatchdog's tolerance ahead of the clock (controller.yaml inputs)
  NdtGate gate_;
  ros::Publisher points_pub_;
  std::deque<NdtMeasurement> kept_;
  double since_s_ = -1.0;    // [s] odometry stamp of the running measure step's first update; < 0: none
  bool point_sent_ = false;  // the running measure step has its reading
  unsigned long verdicts_[static_cast<int>(NdtGate::Verdict::kCount)] = {};
  unsigned long extra_ = 0, unposed_ = 0, invalid_frame_ = 0, future_ = 0, overflow_ = 0;
};

}  // namespace omav_inspection
