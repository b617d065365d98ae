// SPDX-License-Identifier: BSD-3-Clause
// The NDT faults of the fault suite (rostest_ndt.test): a reading is recorded only at a measure step, with the
// tool in contact for the gate's 2 s by the detector and on the surface by the ToF (planning/ndt_gate.h). This
// node owns /clock and plays a level hover at (0, 0, 1) m at 250 Hz, the wall at the tip sphere in every 5th
// sample's surface estimate (or 5 cm beyond it: the tip lifted off), the wrench estimate (3 N against z_t = x_b:
// contact; none: contact lost) and the NDT sensor. The mission (approach, contact, measure with 2 attempts,
// retreat) runs on the planner's reference; the vehicle does not move (the planner never looks).
//  - the tip lifted off while the detector still says contact (its estimate lags): dropped (off_surface);
//  - contact lost during the dwell: the reading then is dropped (out_of_contact), the point is contacted again
//    (point_repeated, attempt 2: out to the stand-off and in); readings while the push settles (< 2 s), absurd,
//    mis-framed or stamped 10 s ahead are dropped and counted, the last one without blocking the others; none
//    reaches ndt/points;
//  - the reading after 2 s of the second contact is the point's: one ndt/points message (number 1, attempt 2,
//    the values as read, ASTM class "high" for -450 mV, the law's 1.8 N expected), then the retreat;
//  - the NDT mapper draws it: ndt/map (bgr8, the point's colour in it), ndt/markers, the PNG on disk.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/WrenchStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <visualization_msgs/MarkerArray.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "omav_inspection/ContactState.h"
#include "omav_inspection/NdtMeasurement.h"
#include "omav_inspection/NdtPoint.h"
#include "omav_inspection/PlannerStatus.h"
#include "omav_inspection/SurfaceEstimate.h"
#include "ros_test_helpers.h"

namespace omav_inspection {
namespace {

constexpr std::int64_t kStart_ns = 100'004'000'000;  // [ns] sample 0
constexpr std::int64_t kSample_ns = 4'000'000;       // [ns] 250 Hz
constexpr double kWait_s = 5.0;                      // [s] wall, never asserted on
// [s] wall: the manager loading the nodelets (a clean CI run under load once took more than 5 s), never asserted on
constexpr double kStartWait_s = 30.0;
const char* kMapPath = "/tmp/omav_rostest_ndt_map.png";

ros::Time stampOf(int k) {
  ros::Time t;
  t.fromNSec(static_cast<std::uint64_t>(kStart_ns + k * kSample_ns));
  return t;
}

class NdtFaults : public ::testing::Test {
 protected:
  void SetUp() override {
    std::remove(kMapPath);
    clock_ = std::make_unique<test::SimClock>(nh_, kStart_ns - kSample_ns);
    odometry_pub_ = nh_.advertise<nav_msgs::Odometry>("odometry", 100);
    wrench_pub_ = nh_.advertise<geometry_msgs::WrenchStamped>("wrench_estimate", 100);
    estimate_pub_ = nh_.advertise<SurfaceEstimate>("surface/estimate", 100);
    ndt_pub_ = nh_.advertise<NdtMeasurement>("ndt/measurement", 100);
    status_sub_ = nh_.subscribe("planner/status", 1000, &NdtFaults::onStatus, this);
    contact_sub_ = nh_.subscribe("contact_state", 1000, &NdtFaults::onContact, this);
    points_sub_ = nh_.subscribe("ndt/points", 100, &NdtFaults::onPoint, this);
    map_sub_ = nh_.subscribe("ndt/map", 10, &NdtFaults::onMap, this);
    markers_sub_ = nh_.subscribe("ndt/markers", 10, &NdtFaults::onMarkers, this);
    diag_sub_ = nh_.subscribe("/diagnostics", 1000, &NdtFaults::onDiagnostics, this);
    ASSERT_TRUE(test::waitFor(
        [&] {
          return odometry_pub_.getNumSubscribers() > 0 && wrench_pub_.getNumSubscribers() > 0 &&
                 estimate_pub_.getNumSubscribers() > 0 && ndt_pub_.getNumSubscribers() > 0 &&
                 points_sub_.getNumPublishers() > 0 && map_sub_.getNumPublishers() > 0;
        },
        kStartWait_s))
        << "the planner and the mapper did not come up";
    ros::WallDuration(0.3).sleep();
  }

  // Sample k: the wrench estimate (push_n against z_t, 0: none), every 5th sample the wall `gap_m_` beyond the tip
  // sphere (0.02 m), then the odometry.
  void sample(int k, double push_n) {
    const std::size_t before = status_.size();
    clock_->set(kStart_ns + k * kSample_ns);
    geometry_msgs::WrenchStamped w;
    w.header.stamp = stampOf(k);
    w.header.frame_id = "base_link";
    w.wrench.force.x = -push_n;
    wrench_pub_.publish(w);
    if (k % 5 == 0) {
      SurfaceEstimate e;
      e.header.stamp = stampOf(k);
      e.header.frame_id = "tool";
      e.valid = true;
      e.reason = "ok";
      e.contact_point.z = 0.02 + gap_m_;  // [m] along z_t from the tip sphere's centre
      e.mean_point.z = 0.02 + gap_m_;
      e.normal.z = -1.0;
      e.distance = 0.02 + gap_m_;
      e.points = 2000;
      e.radius = 0.1;
      estimate_pub_.publish(e);
    }
    nav_msgs::Odometry m;
    m.header.stamp = stampOf(k);
    m.header.frame_id = "world";
    m.child_frame_id = "base_link";
    m.pose.pose.position.z = 1.0;
    m.pose.pose.orientation.w = 1.0;
    odometry_pub_.publish(m);
    test::waitFor([&] { return status_.size() > before; }, 0.002);  // an update: its status (never asserted)
    ros::WallDuration(0.001).sleep();
  }
  void reading(int k, double mv, double kohm, const std::string& frame = "tool") {
    NdtMeasurement r;
    r.header.stamp = stampOf(k);
    r.header.frame_id = frame;
    r.potential_mv = mv;
    r.resistance_kohm = kohm;
    ndt_pub_.publish(r);
    ros::WallDuration(0.002).sleep();
  }

  void onStatus(const PlannerStatus::ConstPtr& m) { status_.push_back(*m); }
  void onContact(const ContactState::ConstPtr& m) { in_contact_ = m->in_contact; }
  void onPoint(const NdtPoint::ConstPtr& m) { points_.push_back(*m); }
  void onMap(const sensor_msgs::Image::ConstPtr& m) { map_ = m; }
  void onMarkers(const visualization_msgs::MarkerArray::ConstPtr& m) { markers_ = m; }
  void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
    for (const auto& s : m->status) {
      if (s.name.find("surface_planner") == std::string::npos) continue;
      diag_.clear();
      for (const auto& kv : s.values) diag_[kv.key] = kv.value;
    }
  }
  long counter(const std::string& key) const {
    const auto it = diag_.find(key);
    return it == diag_.end() ? -1 : std::stol(it->second);
  }
  std::string step() const { return status_.empty() ? "" : status_.back().step; }
  std::string event() const { return status_.empty() ? "" : status_.back().last_event; }

  ros::NodeHandle nh_;
  std::unique_ptr<test::SimClock> clock_;
  ros::Publisher odometry_pub_, wrench_pub_, estimate_pub_, ndt_pub_;
  ros::Subscriber status_sub_, contact_sub_, points_sub_, map_sub_, markers_sub_, diag_sub_;
  std::vector<PlannerStatus> status_;
  std::vector<NdtPoint> points_;
  sensor_msgs::Image::ConstPtr map_;
  visualization_msgs::MarkerArray::ConstPtr markers_;
  bool in_contact_ = false;
  double gap_m_ = 0.0;  // [m] the wall beyond the tip sphere in the surface estimates
  std::map<std::string, std::string> diag_;
};

TEST_F(NdtFaults, OnlyAReadingInSettledContactIsRecorded) {
  int k = 0;
  // to the measure step, pushing 3 N all the way (the contact step sees contact)
  for (; k < 250 * 30 && step() != "measure"; ++k) sample(k, 3.0);
  ASSERT_EQ(step(), "measure") << "never reached the measure step: " << step() << " (" << event() << ")";
  EXPECT_NEAR(status_.back().expected_force_n, 1.8, 1e-9) << "the law's push: 0.25 x 72 N/m x 0.1 m";
  // the tip lifts 5 cm off the wall while the detector (pushed all along) still says contact
  gap_m_ = 0.05;
  for (int i = 0; i < 25; ++i, ++k) sample(k, 3.0);
  reading(k, -120.0, 30.0);
  for (int i = 0; i < 50; ++i, ++k) sample(k, 3.0);
  gap_m_ = 0.0;
  for (int i = 0; i < 25; ++i, ++k) sample(k, 3.0);
  // contact lost: no push; once the detector says so, a reading taken then
  for (int i = 0; i < 250 && in_contact_; ++i, ++k) sample(k, 0.0);
  ASSERT_FALSE(in_contact_) << "the detector never left contact";
  reading(k, -120.0, 30.0);
  for (int i = 0; i < 250 * 2 && event().find("contact again") == std::string::npos; ++i, ++k) sample(k, 0.0);
  ASSERT_NE(event().find("point 1: no contact for two updates: contact again (attempt 2 of 2)"), std::string::npos)
      << event();
  // out to the stand-off, then in again; the push comes back once the tool is in (the measure step again)
  bool backed_off = false;
  for (int i = 0; i < 250 * 20 && step() != "measure"; ++i, ++k) {
    sample(k, 0.0);
    backed_off |= event().find("backed off to the stand-off: going in again") != std::string::npos;
  }
  ASSERT_TRUE(backed_off) << "the repeat did not back off to the stand-off: " << event();
  ASSERT_EQ(step(), "measure") << "the repeat never came back to the measure step: " << event();
  const int second_contact = k;
  // readings while it settles (0.5 s < 2 s), absurd, mis-framed and one from 10 s ahead (sent first)
  for (; (k - second_contact) * 0.004 < 0.5; ++k) sample(k, 3.0);
  reading(k + 2500, -450.0, 8.0);  // a sensor clock 10 s ahead: refused on arrival, blocks nothing
  reading(k, -450.0, 8.0);         // settling
  reading(k, std::numeric_limits<double>::quiet_NaN(), 8.0);
  reading(k, -450.0, -5.0);
  reading(k, -450.0, 8.0, "base_link");
  for (; (k - second_contact) * 0.004 < 2.5; ++k) sample(k, 3.0);
  EXPECT_TRUE(points_.empty()) << "a reading off the surface, out of contact, settling, absurd, mis-framed or from the "
                                  "future was recorded";
  EXPECT_EQ(step(), "measure") << "the point waits for its reading (" << event() << ")";
  reading(k, -450.0, 8.0);
  for (int i = 0; i < 250 && step() == "measure"; ++i, ++k) sample(k, 3.0);
  EXPECT_EQ(step(), "retreat") << event();
  ASSERT_TRUE(test::waitFor([&] { return points_.size() == 1; }, kWait_s)) << points_.size() << " points";
  const NdtPoint& p = points_.front();
  EXPECT_EQ(p.number, 1u);
  EXPECT_EQ(p.attempt, 2u);
  EXPECT_EQ(p.header.frame_id, "world");
  EXPECT_DOUBLE_EQ(p.potential_mv, -450.0);
  EXPECT_DOUBLE_EQ(p.resistance_kohm, 8.0);
  EXPECT_EQ(p.corrosion_class, "high");
  EXPECT_NEAR(p.expected_force_n, 1.8, 1e-9);
  EXPECT_NEAR(p.contact_force_n, 3.0, 1e-6) << "the detector's push (no tare)";
  EXPECT_NEAR(p.surface_gap_m, 0.0, 1e-9) << "the ToF's gap at the reading";
  EXPECT_GE(p.contact_s, 2.0);
  EXPECT_LE(p.contact_s, (k - second_contact) * 0.004 + 1e-6);
  // where the tip touches: the hover's tip (0.55 m along x_b from (0, 0, 1)) + the sphere's radius; normal -x
  EXPECT_NEAR(p.position.x, 0.57, 1e-6);
  EXPECT_NEAR(p.position.z, 1.0, 1e-6);
  EXPECT_NEAR(p.normal.x, -1.0, 1e-6);
  // the counters, once the diagnostics catch up
  ASSERT_TRUE(clock_->advanceUntil([&] { return counter("ndt_accepted") == 1; }, kWait_s)) << counter("ndt_accepted");
  EXPECT_EQ(counter("ndt_off_surface"), 1);
  EXPECT_EQ(counter("ndt_out_of_contact"), 1);
  EXPECT_EQ(counter("ndt_settling"), 1);
  EXPECT_EQ(counter("ndt_invalid"), 2);
  EXPECT_EQ(counter("ndt_invalid_frame"), 1);
  EXPECT_EQ(counter("ndt_future"), 1);
  EXPECT_EQ(counter("ndt_overflow"), 0);
  EXPECT_EQ(counter("point_repeated"), 1);
  EXPECT_EQ(counter("point_skipped"), 0);
  // the mapper's image and markers, and its PNG
  ASSERT_TRUE(test::waitFor([&] { return map_ != nullptr && markers_ != nullptr; }, kWait_s)) << "no map";
  EXPECT_EQ(map_->encoding, "bgr8");
  EXPECT_GT(map_->width, 400u);
  EXPECT_GT(map_->height, 100u);
  int reddish = 0;  // -450 mV on the reversed JET map: red dominates around the point
  for (std::size_t i = 0; i + 2 < map_->data.size(); i += 3)
    reddish += map_->data[i + 2] > 150 && map_->data[i] < 80 && map_->data[i + 1] < 120;
  EXPECT_GT(reddish, 1000) << "the corroded point's colour is not in the map";
  ASSERT_EQ(markers_->markers.size(), 2u);  // the sphere and its number
  EXPECT_GT(markers_->markers[0].color.r, 0.9f) << "high: red";
  EXPECT_LT(markers_->markers[0].color.g, 0.2f);
  EXPECT_TRUE(std::ifstream(kMapPath).good()) << kMapPath << " not written";
}

}  // namespace
}  // namespace omav_inspection

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "rostest_ndt");
  ros::NodeHandle nh;  // callbacks run in test::waitFor's spinOnce
  return RUN_ALL_TESTS();
}
