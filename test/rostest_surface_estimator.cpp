// SPDX-License-Identifier: BSD-3-Clause
// Wiring of the surface estimator nodelet, fed by this node on sim time:
//  - a plane 1.0 m in front of the camera, square to the optical axis, built here by hand on the camera's rays:
//    the tool tip is 0.43 m in front of the camera (vehicle.yaml: tip 0.55 m along z_t, camera 0.12 m along it,
//    6 cm to the side), so surface/estimate says valid, d_t = 0.57 m, n_t = -z_t, in frame `tool` with the
//    cloud's stamp, and surface/markers come in frame `tool`;
//  - a cloud in another frame, of another size, with z as float64, a width * point_step that wraps in 32 bits,
//    an older stamp, or empty is dropped and counted in /diagnostics (no estimate); an all-NaN cloud of the
//    right size is answered with an invalid estimate; a plane with Inf pixels (REP 117: out of range) is
//    answered valid, the Inf counted as no return; after the clock went back a cloud is answered again.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <visualization_msgs/MarkerArray.h>

#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "omav_inspection/SurfaceEstimate.h"
#include "ros_test_helpers.h"
#include "tof_test_cloud.h"

namespace omav_inspection {
namespace {

using test::SimClock;
using test::waitFor;

constexpr double kWait = 5.0;  // [s] wall time, the most any wait may take (never asserted on)
constexpr int kWidth = 224, kHeight = 171;
constexpr double kFovX = 62.0 * M_PI / 180.0, kFovY = 45.0 * M_PI / 180.0;
constexpr double kPlaneZ = 1.0;  // [m] in the camera frame
constexpr double kTipZ = 0.43;   // [m] the tool tip in the camera frame (0.55 - 0.12)

// An organised cloud: z(u, v) along each pixel's ray (the camera's pinhole; NaN where `z` says so).
sensor_msgs::PointCloud2::Ptr cloud(int width, int height, const std::string& frame, double stamp_s,
                                    double (*z)(int, int)) {
  return boost::make_shared<sensor_msgs::PointCloud2>(
      test::pinholeCloud(ros::Time(stamp_s), frame, width, height, z, kFovX, kFovY));
}
double plane(int, int) { return kPlaneZ; }
double none(int, int) { return std::numeric_limits<double>::quiet_NaN(); }
double withInf(int u, int v) { return (u == 100 && v == 80) ? std::numeric_limits<double>::infinity() : kPlaneZ; }

class SurfaceEstimatorWiring : public ::testing::Test {
 protected:
  void SetUp() override {
    clock_ = std::make_unique<SimClock>(nh_, 100'000'000'000);  // t = 100 s
    cloud_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("tof/points", 10);
    estimate_sub_ = nh_.subscribe("surface/estimate", 100, &SurfaceEstimatorWiring::onEstimate, this);
    markers_sub_ = nh_.subscribe("surface/markers", 10, &SurfaceEstimatorWiring::onMarkers, this);
    diag_sub_ = nh_.subscribe("/diagnostics", 100, &SurfaceEstimatorWiring::onDiagnostics, this);
    ASSERT_TRUE(
        waitFor([&] { return cloud_pub_.getNumSubscribers() > 0 && estimate_sub_.getNumPublishers() > 0; }, kWait))
        << "surface estimator nodelet did not come up";
    ros::WallDuration(0.2).sleep();
  }

  void onEstimate(const SurfaceEstimate::ConstPtr& m) { estimates_.push_back(*m); }
  void onMarkers(const visualization_msgs::MarkerArray::ConstPtr& m) { markers_.push_back(*m); }
  void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
    for (const auto& s : m->status)
      if (s.name.find("surface_estimator") != std::string::npos)
        for (const auto& kv : s.values) diag_[kv.key] = kv.value;
  }
  long counter(const std::string& key) const {
    const auto it = diag_.find(key);
    return it == diag_.end() ? -1 : std::stol(it->second);
  }
  // Publishes with the clock at the cloud's stamp (or later: time never runs backwards).
  void send(const sensor_msgs::PointCloud2::Ptr& c) {
    clock_->set(static_cast<std::int64_t>(std::max(c->header.stamp.toSec(), clock_->ns() * 1e-9) * 1e9));
    cloud_pub_.publish(c);
  }

  // Publishes a cloud the nodelet must refuse and waits (advancing sim time for the diagnostics) until the named
  // drop counter has gone up by one.
  void expectDropped(const sensor_msgs::PointCloud2::Ptr& c, const std::string& key) {
    ASSERT_TRUE(clock_->advanceUntil([&] { return counter("frames") >= 1; }, kWait)) << "no diagnostics";
    const long before = std::max(counter(key), 0L);
    send(c);
    ASSERT_TRUE(clock_->advanceUntil([&] { return counter(key) == before + 1; }, kWait))
        << key << " stayed at " << counter(key) << " (frame " << c->header.frame_id << ", " << c->width << "x"
        << c->height << ", stamp " << c->header.stamp.toSec() << ")";
  }

  ros::NodeHandle nh_;
  std::unique_ptr<SimClock> clock_;
  ros::Publisher cloud_pub_;
  ros::Subscriber estimate_sub_, markers_sub_, diag_sub_;
  std::vector<SurfaceEstimate> estimates_;
  std::vector<visualization_msgs::MarkerArray> markers_;
  std::map<std::string, std::string> diag_;
};

TEST_F(SurfaceEstimatorWiring, APlaneBuiltByHandAndTheCloudsItMustRefuse) {
  // 1. the plane: valid, d_t = 1.0 - 0.43, n_t = -z_t, contact point on the axis (tool frame origin at the tip)
  send(cloud(kWidth, kHeight, "tof", 100.01, plane));
  ASSERT_TRUE(waitFor([&] { return estimates_.size() == 1u && !markers_.empty(); }, kWait));
  const SurfaceEstimate& e = estimates_.back();
  EXPECT_EQ(e.header.frame_id, "tool");
  EXPECT_NEAR(e.header.stamp.toSec(), 100.01, 1e-6);
  EXPECT_TRUE(e.valid) << e.reason;
  EXPECT_EQ(e.reason, "ok");
  EXPECT_NEAR(e.distance, kPlaneZ - kTipZ, 0.005);
  EXPECT_NEAR(e.normal.z, -1.0, 1.0 - std::cos(1.0 * M_PI / 180.0));
  EXPECT_NEAR(e.contact_point.x, 0.0, 1e-3);
  EXPECT_NEAR(e.contact_point.y, 0.0, 1e-3);
  EXPECT_NEAR(e.contact_point.z, kPlaneZ - kTipZ, 0.005);
  EXPECT_GE(e.points, 30u);
  ASSERT_FALSE(markers_.back().markers.empty());
  for (const auto& m : markers_.back().markers) EXPECT_EQ(m.header.frame_id, "tool") << m.ns << " " << m.id;

  // 2. refused before the estimator: each one counted, none answered. One at a time: the nodelet's queue is
  // short on purpose (a late cloud is worth nothing), so a burst would be thinned by ROS, not by the checks.
  expectDropped(cloud(kWidth, kHeight, "base_link", 100.02, plane), "dropped_frame");  // another frame
  expectDropped(cloud(100, 100, "tof", 100.03, plane), "dropped_size");                // another size
  {
    auto c = cloud(kWidth, kHeight, "tof", 100.04, plane);
    c->fields[2].datatype = sensor_msgs::PointField::FLOAT64;  // z claims 8 bytes: PCL would read garbage
    expectDropped(c, "dropped_layout");
  }
  {
    auto c = cloud(kWidth, kHeight, "tof", 100.045, plane);
    c->point_step = 1u << 27;  // 224 * 2^27 wraps to 0 in 32 bits
    expectDropped(c, "dropped_size");
  }
  expectDropped(cloud(kWidth, kHeight, "tof", 100.005, plane), "dropped_old");  // older than the plane's stamp
  expectDropped(cloud(0, 0, "tof", 100.05, plane), "dropped_size");             // empty
  EXPECT_EQ(counter("dropped_frame"), 1);
  EXPECT_EQ(counter("dropped_size"), 3);
  EXPECT_EQ(counter("dropped_layout"), 1);
  EXPECT_EQ(counter("dropped_old"), 1);
  EXPECT_EQ(estimates_.size(), 1u) << "a refused cloud was answered";

  // 3. all NaN but well formed: answered, invalid, with its reason; numbers finite
  send(cloud(kWidth, kHeight, "tof", clock_->ns() * 1e-9 + 0.01, none));
  ASSERT_TRUE(waitFor([&] { return estimates_.size() == 2u; }, kWait));
  const SurfaceEstimate& bad = estimates_.back();
  EXPECT_FALSE(bad.valid);
  EXPECT_NE(bad.reason, "ok");
  EXPECT_TRUE(std::isfinite(bad.distance) && std::isfinite(bad.normal.x) && std::isfinite(bad.contact_point.z));
  EXPECT_TRUE(clock_->advanceUntil([&] { return counter("frames") == 2; }, kWait)) << counter("frames");

  // 4. Inf pixels: no return (REP 117), the plane still valid
  send(cloud(kWidth, kHeight, "tof", clock_->ns() * 1e-9 + 0.01, withInf));
  ASSERT_TRUE(waitFor([&] { return estimates_.size() == 3u; }, kWait));
  EXPECT_TRUE(estimates_.back().valid) << estimates_.back().reason;
  EXPECT_NEAR(estimates_.back().distance, kPlaneZ - kTipZ, 0.005);
  EXPECT_TRUE(clock_->advanceUntil([&] { return counter("inf_points") == 1; }, kWait)) << counter("inf_points");

  // 5. the clock goes back 50 s (a bag loop): the next cloud starts a new timeline and is answered
  clock_->set(50'000'000'000, /*back=*/true);
  send(cloud(kWidth, kHeight, "tof", 50.01, plane));
  ASSERT_TRUE(waitFor([&] { return estimates_.size() == 4u; }, kWait))
      << "a cloud after the clock went back was not answered";
  EXPECT_TRUE(estimates_.back().valid) << estimates_.back().reason;
  EXPECT_TRUE(clock_->advanceUntil([&] { return counter("time_resets") == 1; }, kWait)) << counter("time_resets");
}

}  // namespace
}  // namespace omav_inspection

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "rostest_surface_estimator");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
