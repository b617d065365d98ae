// SPDX-License-Identifier: BSD-3-Clause
// The surface estimator on the plant's own ToF camera (sim.launch, scene whiteboard, the vehicle holding at
// (0, 0, 1.2) m with the tool along +x_W toward the board's face x = 1.0 m): every estimate after the first
// second is valid, with the normal within 1 deg and d_t within max(1 cm, 1 % of range) of the true plane. The
// true plane comes from config/scenes/whiteboard.yaml (face x = 1.0, normal -x_W) and the ground-truth pose
// at the cloud's stamp (nearest ground-truth sample), composed here by hand with vehicle.yaml's tool geometry
// at phi_t = 90 deg (z_t = x_b, tip at 0.55 m): it does not use the estimator's own transforms.
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <map>
#include <mutex>
#include <vector>

#include "omav_inspection/SurfaceEstimate.h"
#include "omav_inspection/common/types.h"
#include "ros_test_helpers.h"

namespace omav_inspection {
namespace {

constexpr double kFaceX_m = 1.0;  // [m] whiteboard.yaml: box centre x 1.01, half-thickness 0.01
constexpr double kToolLength_m = 0.55;
constexpr int kEstimates = 20;   // valid estimates to check
constexpr double kFrom_s = 1.0;  // [s] sim time: after the first second

struct Pose {
  Vector3 p;
  Quaternion q;
};

std::mutex g_mutex;
std::map<double, Pose> g_truth;  // by stamp
std::vector<SurfaceEstimate> g_estimates;

void onTruth(const nav_msgs::Odometry::ConstPtr& m) {
  std::lock_guard<std::mutex> lock(g_mutex);
  const auto& p = m->pose.pose;
  g_truth[m->header.stamp.toSec()] = {Vector3(p.position.x, p.position.y, p.position.z),
                                      Quaternion(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z)};
}
// From kFrom_s on, and only once ground truth flows (its connection may come up after this one's): every
// estimate kept has truth on both sides.
void onEstimate(const SurfaceEstimate::ConstPtr& m) {
  std::lock_guard<std::mutex> lock(g_mutex);
  const double t = m->header.stamp.toSec();
  if (t >= kFrom_s && !g_truth.empty() && t > g_truth.begin()->first + 0.05) g_estimates.push_back(*m);
}

TEST(SurfaceOnTheWhiteboard, EstimateMatchesTheBoard) {
  ros::NodeHandle nh;
  ros::Subscriber truth = nh.subscribe("ground_truth/odometry", 10000, onTruth);
  ros::Subscriber estimate = nh.subscribe("surface/estimate", 1000, onEstimate);
  ASSERT_TRUE(test::waitFor(
      [] {
        std::lock_guard<std::mutex> lock(g_mutex);
        return static_cast<int>(g_estimates.size()) >= kEstimates;
      },
      90.0))
      << "fewer than " << kEstimates << " estimates after " << kFrom_s << " s";
  // ground truth past the last estimate checked (it comes on its own connection, possibly later)
  ASSERT_TRUE(test::waitFor(
      [] {
        std::lock_guard<std::mutex> lock(g_mutex);
        return !g_truth.empty() && g_truth.rbegin()->first > g_estimates[kEstimates - 1].header.stamp.toSec() + 0.05;
      },
      30.0))
      << "no ground truth after the last estimate";
  std::lock_guard<std::mutex> lock(g_mutex);
  double worst_normal_deg = 0.0, worst_distance_m = 0.0;
  for (int i = 0; i < kEstimates; ++i) {
    const SurfaceEstimate& e = g_estimates[static_cast<std::size_t>(i)];
    SCOPED_TRACE("estimate at t = " + std::to_string(e.header.stamp.toSec()));
    EXPECT_EQ(e.header.frame_id, "tool");
    ASSERT_TRUE(e.valid) << e.reason;
    // ground truth interpolated between the samples on either side of the cloud's stamp (the plant outruns
    // this node's subscriber at times, dropping samples from its publisher queue; holding, the vehicle's
    // acceleration is small, so linear interpolation over 0.25 s is exact to well under a millimetre)
    const double t = e.header.stamp.toSec();
    auto after = g_truth.lower_bound(t);
    ASSERT_TRUE(after != g_truth.end() && after != g_truth.begin()) << "no ground truth around " << t;
    auto before = std::prev(after);
    if (after->first == t) before = after;
    ASSERT_LT(after->first - before->first, 0.25) << "ground truth gap around " << t;
    const double w = after->first > before->first ? (t - before->first) / (after->first - before->first) : 0.0;
    const Pose truth{(1.0 - w) * before->second.p + w * after->second.p, before->second.q.slerp(w, after->second.q)};
    // tool frame at phi_t = 90 deg: x_t = -z_b, y_t = y_b, z_t = x_b; tip at 0.55 x_b
    const Matrix3 R_WB = truth.q.toRotationMatrix();
    Matrix3 R_BT;
    R_BT.col(0) = -Vector3::UnitZ();
    R_BT.col(1) = Vector3::UnitY();
    R_BT.col(2) = Vector3::UnitX();
    const Matrix3 R_WT = R_WB * R_BT;
    const Vector3 tip_W = truth.p + R_WB * Vector3(kToolLength_m, 0, 0);
    const Vector3 z_t_W = R_WT.col(2);
    const double d_true = (kFaceX_m - tip_W.x()) / z_t_W.x();
    const Vector3 n_true_T = R_WT.transpose() * Vector3(-1, 0, 0);
    const Vector3 n_T(e.normal.x, e.normal.y, e.normal.z);
    const double normal_deg = std::acos(std::clamp(n_T.dot(n_true_T), -1.0, 1.0)) * 180.0 / M_PI;
    const double distance_m = std::abs(e.distance - d_true);
    worst_normal_deg = std::max(worst_normal_deg, normal_deg);
    worst_distance_m = std::max(worst_distance_m, distance_m);
    EXPECT_LE(normal_deg, 1.0);
    EXPECT_LE(distance_m, std::max(0.01, 0.01 * d_true)) << "d_t " << e.distance << " true " << d_true;
  }
  std::printf("whiteboard: %d estimates, worst normal %.3f deg, worst distance %.4f m\n", kEstimates, worst_normal_deg,
              worst_distance_m);
}

}  // namespace
}  // namespace omav_inspection

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "rostest_surface_whiteboard");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
