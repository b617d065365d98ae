// SPDX-License-Identifier: BSD-3-Clause
#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "omav_inspection/sim/plant_sim.h"
#include "omav_inspection/sim/tof_raycaster.h"
#include "test_helpers.h"

namespace omav_inspection {
namespace {

using test::sourcePath;

// Vehicle level in the whiteboard scene, tool (phi_t = 90 deg: z_t = x_b) facing the board at distance_m
// from the camera to the board's face (plane x = 1.0 m).
class TofOnWhiteboard : public ::testing::Test {
 protected:
  TofOnWhiteboard()
      : vehicle_(loadVehicleModel(sourcePath("config/vehicle.yaml"))),
        sim_(vehicle_, PlantParams(), loadScene(sourcePath("config/scenes/whiteboard.yaml"))),
        camera_(TofRaycasterParams(), 17) {}

  int castAt(double distance_m, double yaw_rad = 0.0) {
    const Vector3 tof_B = vehicle_.tofPosition_B();
    sim_.reset(Vector3(1.0 - distance_m - tof_B.x(), 0.0, 1.2), yaw_rad, nominalHoverCommand(vehicle_));
    Vector3 p_WC;
    Matrix3 R_WC;
    sim_.tofPose_W(p_WC, R_WC);
    return camera_.cast(sim_.model(), sim_.data(), sim_.vehicleBodyId(), p_WC, R_WC);
  }

  const Eigen::Vector3f& point(int u, int v) const {
    return camera_.points()[static_cast<std::size_t>(v * camera_.params().width_px + u)];
  }

  VehicleModel vehicle_;
  PlantSim sim_;
  TofRaycaster camera_;
};

TEST_F(TofOnWhiteboard, CentralPixelsSeeTheBoardAtItsDistance) {
  const double distance = 1.0;
  const int returns = castAt(distance);
  EXPECT_EQ(returns, 224 * 171);  // the board fills the view at 1 m
  double sum_z = 0.0;
  int n = 0;
  for (int v = 171 / 2 - 10; v < 171 / 2 + 10; ++v) {
    for (int u = 112 - 10; u < 112 + 10; ++u) {
      sum_z += point(u, v).z();
      ++n;
    }
  }
  EXPECT_NEAR(sum_z / n, distance, 0.01 * distance);
}

TEST_F(TofOnWhiteboard, PlaneFitGivesTheBoardNormal) {
  const double yaw = 0.2;  // [rad] the board is seen obliquely
  castAt(1.2, yaw);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  int n = 0;
  for (const auto& p : camera_.points()) {
    if (!p.allFinite()) continue;
    mean += p.cast<double>();
    ++n;
  }
  ASSERT_GT(n, 1000);
  mean /= n;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : camera_.points()) {
    if (!p.allFinite()) continue;
    const Eigen::Vector3d d = p.cast<double>() - mean;
    cov += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Eigen::Vector3d normal_C = eig.eigenvectors().col(0);  // smallest eigenvalue
  // The board's normal toward the camera is -x_W; in the tof frame: R_WC^T (-x_W).
  Vector3 p_WC;
  Matrix3 R_WC;
  sim_.tofPose_W(p_WC, R_WC);
  const Vector3 expected_C = R_WC.transpose() * -Vector3::UnitX();
  if (normal_C.dot(expected_C) < 0.0) normal_C = -normal_C;
  EXPECT_LT(std::acos(std::min(1.0, normal_C.dot(expected_C))), 1.0 * 3.14159265358979 / 180.0);
  EXPECT_GT(expected_C.z(), -0.999);  // oblique indeed
  EXPECT_LT(expected_C.z(), -0.9);
}

TEST_F(TofOnWhiteboard, OutOfRangePixelsAreNaN) {
  castAt(3.8);  // centre at 3.8 m; the upper corners (column 0 = -x_t = up) are beyond 4 m and past the board
  EXPECT_TRUE(point(112, 85).allFinite());
  EXPECT_NEAR(point(112, 85).z(), 3.8, 0.15);
  for (const auto& corner : {point(0, 0), point(0, 170)})
    EXPECT_TRUE(corner.array().isNaN().all()) << corner.transpose();
  // the lower corners see the floor, 1.26 m below the camera: world z of the point = 0
  Vector3 p_WC;
  Matrix3 R_WC;
  sim_.tofPose_W(p_WC, R_WC);
  for (const auto& corner : {point(223, 0), point(223, 170)}) {
    ASSERT_TRUE(corner.allFinite());
    EXPECT_NEAR((p_WC + R_WC * corner.cast<double>()).z(), 0.0, 0.05);
  }
  for (const auto& p : camera_.points()) {
    if (p.allFinite()) {
      EXPECT_LE(p.norm(), 4.0 * 1.06);  // range noise may push a 4 m return a little beyond
      EXPECT_GE(p.norm(), 0.1 * 0.94);
    }
  }
  EXPECT_EQ(castAt(0.05), 0);  // the board closer than the minimum range: no return at all
}

TEST_F(TofOnWhiteboard, TheVehicleDoesNotSeeItself) {
  // Facing away from the board (yaw pi): above the board height nothing is hit but the ground; with the
  // vehicle excluded, the rays toward the arm and rotors pass through.
  castAt(1.0, 3.14159265358979);
  for (const auto& p : camera_.points()) {
    if (p.allFinite()) {
      EXPECT_GT(p.norm(), 0.5);
    }
  }
}

TEST(TofRaycaster, InvalidParamsAreRefusedNamingTheField) {
  TofRaycasterParams p;
  p.range_max_m = 0.05;
  try {
    TofRaycaster camera(p, 1);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("tof.range_max_m"), std::string::npos);
  }
}

TEST(TofRaycaster, RaysSpanTheFieldOfView) {
  TofRaycaster camera(TofRaycasterParams(), 1);
  const Vector3 left = camera.ray_C(0, 85), right = camera.ray_C(223, 85);
  const double fov_x = std::atan2(right.x(), right.z()) - std::atan2(left.x(), left.z());
  EXPECT_NEAR(fov_x * 180.0 / 3.14159265358979, 62.0 * (223.0 / 224.0), 0.3);  // pixel centres
  EXPECT_GT(camera.ray_C(112, 170).y(), 0.0);                                  // rows along +y_tof
  EXPECT_GT(camera.ray_C(223, 85).x(), 0.0);                                   // columns along +x_tof
}

}  // namespace
}  // namespace omav_inspection
