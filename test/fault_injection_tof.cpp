// SPDX-License-Identifier: BSD-3-Clause
// The ToF camera's faults (the fault-injection suite, test/fault_injection.cpp): while the vehicle hovers, this
// node feeds tof/points a bad cloud every 5th sample (50 Hz, about the camera's 45 Hz) in place of the camera.
// Each case checks what the surface estimator makes of it (dropped and counted, or answered with an invalid
// estimate that names its reason, every field finite: the harness checks every surface/estimate), that the
// flight chain never notices (every sample answered normally: the camera is not between odometry and the
// actuators), and that a good cloud afterwards is estimated again (nothing in the estimator was poisoned).
// The good cloud is a plane 1.0 m ahead of the camera, square to its axis: 0.57 m ahead of the tool tip.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/point_cloud2_iterator.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "fault_injection_harness.h"

namespace omav_inspection {
namespace fault_test {
namespace {

constexpr int kWidth = 224, kHeight = 171;  // [px] perception.yaml camera
constexpr double kPlaneDepth_m = 1.0;       // [m] the good cloud's plane, along the camera axis
constexpr double kTipDepth_m = 0.43;        // [m] the tool tip along the camera axis (vehicle.yaml: 0.55 - 0.12)
const double kNoReturn = std::numeric_limits<double>::quiet_NaN();

using CloudFn = std::function<sensor_msgs::PointCloud2(std::int64_t t_ns, int k)>;

sensor_msgs::PointCloud2 plane(std::int64_t t_ns) {
  return tofCloud(t_ns, kWidth, kHeight, [](int, int) { return kPlaneDepth_m; });
}

// Every pixel the same point, 1 m ahead of the camera on its axis.
sensor_msgs::PointCloud2 onePoint(std::int64_t t_ns) {
  sensor_msgs::PointCloud2 c = plane(t_ns);
  sensor_msgs::PointCloud2Iterator<float> x(c, "x"), y(c, "y"), z(c, "z");
  for (; x != x.end(); ++x, ++y, ++z) *x = 0.f, *y = 0.f, *z = static_cast<float>(kPlaneDepth_m);
  return c;
}

class TofFaults : public FaultInjection {
 protected:
  // `sim_s` of hover, the k-th cloud from make(t, k) after every 5th sample; each sample answered normally.
  // Returns the number of clouds sent.
  int flyWithClouds(double sim_s, const CloudFn& make) {
    std::vector<std::int64_t> stamps;
    const std::int64_t end = h_->now() + static_cast<std::int64_t>(sim_s * 1e9);
    int clouds = 0;
    for (int k = 0; h_->now() < end && ros::ok(); ++k) {
      stamps.push_back(h_->step());
      if (k % 5 == 4) h_->publishCloud(make(h_->now(), clouds++));
    }
    spinFor(0.05);
    std::size_t missed = 0;
    for (const auto t : stamps) missed += h_->answeredNormally(t) ? 0 : 1;
    EXPECT_EQ(missed, 0u) << missed << " of " << stamps.size()
                          << " samples not answered normally while the camera sent bad clouds; the controller: "
                          << h_->diagnostics.latest(Nodelet::kController).describe();
    return clouds;
  }

  // A good cloud after the faults: a valid estimate of the plane (d_t = 1.0 - 0.43 m, n_t = -z_t).
  void expectRecovers() {
    const std::size_t before = h_->surfaces.count();
    h_->step();
    h_->publishCloud(plane(h_->now()));
    for (int k = 0; k < 50 && h_->surfaces.count() == before && ros::ok(); ++k) h_->step();
    ASSERT_GT(h_->surfaces.count(), before) << "no surface/estimate for a good cloud after the faults";
    const SurfaceEstimate& e = h_->surfaces.all().back();
    EXPECT_TRUE(e.valid) << "after the faults: " << e.reason;
    EXPECT_NEAR(e.distance, kPlaneDepth_m - kTipDepth_m, 0.005);
    EXPECT_NEAR(e.normal.z, -1.0, 1e-3);
  }

  // Surface estimates received from index `from` on: all invalid, each with one of `reasons`.
  void expectAllInvalid(std::size_t from, const std::vector<std::string>& reasons, const std::string& what) {
    const auto& all = h_->surfaces.all();
    for (std::size_t i = from; i < all.size(); ++i) {
      EXPECT_FALSE(all[i].valid) << what << ": estimate " << i << " is valid";
      bool known = false;
      for (const auto& r : reasons) known = known || all[i].reason == r;
      EXPECT_TRUE(known) << what << ": estimate " << i << " says '" << all[i].reason << "'";
    }
  }
};

// TEST_F(TofFaults, <name>), and <name> known to FaultSelection.IsKnown.
#define TOF_FAULT_TEST(name)                                                  \
  [[maybe_unused]] const bool fault_registered_##name = registerFault(#name); \
  TEST_F(TofFaults, name)

// 22. Empty clouds (0 x 0) and clouds that claim 224 x 171 but carry no data: dropped as wrongly sized, no
//     estimate for any of them.
TOF_FAULT_TEST(tof_empty) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  const int clouds = flyWithClouds(0.5, [](std::int64_t t, int k) {
    if (k % 2 == 0) return tofCloud(t, 0, 0, [](int, int) { return kNoReturn; });
    sensor_msgs::PointCloud2 c = plane(t);
    c.data.clear();  // the header says 224 x 171, the payload is empty
    return c;
  });
  EXPECT_EQ(h_->surfaces.count(), 0u) << "an empty cloud was answered";
  expectCountAtLeast(Nodelet::kSurface, "dropped_size", clouds / 2);
  expectRecovers();
}

// 23. All-NaN clouds of the right size (the camera sees nothing: no return anywhere): answered, invalid,
//     "too_few_points".
TOF_FAULT_TEST(tof_all_nan) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  const int clouds = flyWithClouds(
      0.5, [](std::int64_t t, int) { return tofCloud(t, kWidth, kHeight, [](int, int) { return kNoReturn; }); });
  EXPECT_GE(h_->surfaces.count(), 1u) << "no estimate for " << clouds << " all-NaN clouds";
  expectAllInvalid(0, {"too_few_points"}, "all NaN");
  expectCountAtLeast(Nodelet::kSurface, "estimates_too_few_points", 1);
  expectRecovers();
}

// 24. Degenerate clouds, in turn: one point repeated in every pixel, points only along the image row of the
//     axis (collinear), a plane whose z is float64 (a layout PCL would read as garbage: dropped), a plane in
//     the frame `base_link` (mis-framed: dropped). The first two are answered invalid ("invalid_input"), the
//     last two dropped and counted.
TOF_FAULT_TEST(tof_degenerate) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  const std::size_t from = h_->surfaces.count();
  const int clouds = flyWithClouds(0.8, [](std::int64_t t, int k) {
    switch (k % 4) {
      case 0:
        return onePoint(t);
      case 1:
        return tofCloud(t, kWidth, kHeight, [](int, int v) { return v == kHeight / 2 ? kPlaneDepth_m : kNoReturn; });
      case 2: {
        sensor_msgs::PointCloud2 c = plane(t);
        c.fields[2].datatype = sensor_msgs::PointField::FLOAT64;  // z now claims 8 bytes
        return c;
      }
      default: {
        sensor_msgs::PointCloud2 c = plane(t);
        c.header.frame_id = "base_link";
        return c;
      }
    }
  });
  ASSERT_GE(clouds, 8);
  EXPECT_GE(h_->surfaces.count(), from + 1) << "no estimate for the one-point and collinear clouds";
  expectAllInvalid(from, {"invalid_input"}, "degenerate");
  expectCountAtLeast(Nodelet::kSurface, "estimates_invalid_input", 1);
  expectCountAtLeast(Nodelet::kSurface, "dropped_layout", 1);
  expectCountAtLeast(Nodelet::kSurface, "dropped_frame", 1);
  expectRecovers();
}

}  // namespace
}  // namespace fault_test
}  // namespace omav_inspection
