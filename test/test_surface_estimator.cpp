// SPDX-License-Identifier: BSD-3-Clause
// SurfaceEstimator (Section IV-D) on clouds of the plant's own ray-caster: MuJoCo scenes built here, the vehicle of
// config/vehicle.yaml placed with PlantSim::reset, the camera of config/plant.yaml (1 % range noise, mixed pixels,
// grazing drop-outs, the tool arm and tip in view), mostly with 30 % outliers. Every expected value comes from the
// scene's geometry.
#include <gtest/gtest.h>
#include <pcl/common/centroid.h>
#include <pcl/common/eigen.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "omav_inspection/common/yaml_reader.h"
#include "omav_inspection/perception/surface_estimator.h"
#include "omav_inspection/perception/surface_estimator_config.h"
#include "omav_inspection/sim/plant_sim.h"
#include "omav_inspection/sim/tof_raycaster.h"
#include "test_helpers.h"

namespace omav_inspection {
namespace {

using test::refusal;
using test::sourcePath;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using Reason = SurfaceFit::Reason;

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kNoEdge = 3.0;         // [m] half-extent of a face without an edge in view
constexpr double kArmRadius_m = 0.012;  // [m] the simulated arm (sim/mjcf_builder.cpp)

VehicleModel configVehicle() { return loadVehicleModel(sourcePath("config/vehicle.yaml")); }

// The plant's camera (config/plant.yaml: noise, mixed pixels, grazing, own body in view) with these outliers.
TofRaycasterParams plantCamera(double outlier_fraction) {
  TofRaycasterParams tof = loadPlantParams(sourcePath("config/plant.yaml")).tof;
  tof.outlier_fraction = outlier_fraction;
  return tof;
}

// The estimator's camera model from the vehicle: the tip in camera coordinates, p_C = R_BT^T (tip_B - tof_B).
TofCameraModel cameraOf(const VehicleModel& v, const TofRaycasterParams& tof) {
  TofCameraModel c;
  c.width_px = tof.width_px;
  c.height_px = tof.height_px;
  c.fov_x_deg = tof.fov_x_deg;
  c.fov_y_deg = tof.fov_y_deg;
  c.range_min_m = tof.range_min_m;
  c.range_max_m = tof.range_max_m;
  c.tool_tip_C_m = v.R_BT().transpose() * (v.toolTip_B() - v.tofPosition_B());
  c.tool_tip_radius_m = v.tool_tip_radius_m;
  c.tool_arm_radius_m = kArmRadius_m;
  return c;
}

double angleDeg(const Vector3& a, const Vector3& b) { return std::atan2(a.cross(b).norm(), a.dot(b)) / kDeg; }

bool allFinite(const SurfaceFit& e) {
  return e.contact_point_T.allFinite() && e.mean_point_T.allFinite() && e.normal_T.allFinite() &&
         e.plane_normal_T.allFinite() && std::isfinite(e.distance_m) && std::isfinite(e.residual_rms_m) &&
         std::isfinite(e.radius_m) && std::isfinite(e.curvature_per_m) && std::isfinite(e.coverage);
}

// The selection radius the parameters prescribe distance_m ahead of the tip.
double radiusAt(double distance_m, const SurfaceEstimatorParams& p = SurfaceEstimatorParams()) {
  return std::clamp(p.min_radius_m + p.radius_per_range * distance_m, p.min_radius_m, p.max_radius_m);
}

// A 10 cm thick box whose face passes through X_W with outward normal n_W (toward the camera); along the in-face unit
// direction u_W the face ends edge_m from X_W, in every other direction kNoEdge.
SceneSurface faceAt(const std::string& name, const Vector3& X_W, const Vector3& n_W, const Vector3& u_W,
                    double edge_m = kNoEdge) {
  Matrix3 R_WS;
  R_WS.col(0) = -n_W;
  R_WS.col(1) = u_W;
  R_WS.col(2) = (-n_W).cross(u_W);
  SceneSurface s;
  s.name = name;
  s.size_m = Vector3(0.05, 0.5 * (edge_m + kNoEdge), kNoEdge);
  s.position_W_m = X_W - 0.05 * n_W + 0.5 * (edge_m - kNoEdge) * u_W;
  const Vector3 ypr = R_WS.eulerAngles(2, 1, 0);  // R_WS = Rz(yaw) Ry(pitch) Rx(roll)
  s.rpy_rad = Vector3(ypr.z(), ypr.y(), ypr.x());
  return s;
}

Scene sceneOf(const std::vector<SceneSurface>& surfaces) {
  Scene scene;
  scene.name = "surface_test";
  scene.ground = false;
  scene.surfaces = surfaces;
  return scene;
}

// The vehicle (level) in a scene, and a camera on it.
class Rig {
 public:
  Rig(const Scene& scene, const TofRaycasterParams& tof, std::uint64_t seed,
      const VehicleModel& vehicle = configVehicle())
      : vehicle_(vehicle), sim_(std::make_unique<PlantSim>(vehicle_, PlantParams(), scene)), camera_(tof, seed) {
    cloud_.resize(static_cast<std::size_t>(tof.width_px * tof.height_px));
    cloud_.width = static_cast<std::uint32_t>(tof.width_px);  // organised
    cloud_.height = static_cast<std::uint32_t>(tof.height_px);
    cloud_.is_dense = false;
  }

  // O_b at position_W, yaw 0: the camera's frame.
  const Cloud& castFrom(const Vector3& position_W) {
    sim_->reset(position_W, 0.0, nominalHoverCommand(vehicle_));
    sim_->tofPose_W(p_WC_, R_WC_);
    camera_.cast(sim_->model(), sim_->data(), sim_->vehicleBodyId(), p_WC_, R_WC_);
    for (std::size_t i = 0; i < cloud_.size(); ++i) {
      const Eigen::Vector3f& p = camera_.points()[i];
      cloud_[i] = pcl::PointXYZ(p.x(), p.y(), p.z());
    }
    return cloud_;
  }

  TofCameraModel camera() const { return cameraOf(vehicle_, camera_.params()); }
  Vector3 tip_W() const { return p_WC_ + R_WC_ * camera().tool_tip_C_m; }  // at the last cast
  const Matrix3& R_WT() const { return R_WC_; }                            // tool = camera axes
  const VehicleModel& vehicle() const { return vehicle_; }

 private:
  VehicleModel vehicle_;
  std::unique_ptr<PlantSim> sim_;
  TofRaycaster camera_;
  Cloud cloud_;
  Vector3 p_WC_ = Vector3::Zero();
  Matrix3 R_WC_ = Matrix3::Identity();
};

// The configured vehicle level at yaw 0: z_t = x_W, y_t = y_W, x_t = -z_W.
Matrix3 levelTool() { return configVehicle().R_BT(); }
const Vector3 kWallPoint_W(2.0, 0.0, 2.0);  // where the tool axis meets the test walls

// O_b such that the tool axis meets X_W distance_m ahead of the tip (level, yaw 0).
Vector3 vehicleFacing(const Vector3& X_W, double distance_m) {
  const VehicleModel v = configVehicle();
  return X_W - distance_m * v.R_BT().col(2) - v.toolTip_B();
}

// Normal (toward the camera) of a plane tilted by theta from -z_t toward the direction psi (from x_t), tool frame.
Vector3 tiltedNormal_T(double theta_deg, double psi_deg) {
  const double t = theta_deg * kDeg, p = psi_deg * kDeg;
  return Vector3(-std::sin(t) * std::cos(p), -std::sin(t) * std::sin(p), -std::cos(t));
}

// A wall through kWallPoint_W with tool-frame normal n_T; its in-face direction u_T (horizontal in the tool frame).
Scene wall(const Vector3& n_T, const Vector3& u_T = Vector3::Zero(), double edge_m = kNoEdge,
           double background_m = 0.0) {
  const Matrix3 R_WT = levelTool();
  const Vector3 u = u_T.isZero()
                        ? Vector3(n_T.cross(Vector3::UnitZ()).norm() > 1e-9 ? n_T.cross(Vector3::UnitZ()).normalized()
                                                                            : Vector3::UnitY())
                        : u_T;
  std::vector<SceneSurface> surfaces = {faceAt("wall", kWallPoint_W, R_WT * n_T, R_WT * u, edge_m)};
  if (background_m > 0.0)  // a second wall behind, parallel
    surfaces.push_back(faceAt("background", kWallPoint_W - background_m * (R_WT * n_T), R_WT * n_T, R_WT * u));
  return sceneOf(surfaces);
}

// ---- planes: contact to 3 m, 0-60 deg -------------------------------------------------------------------------------

struct Worst {
  double normal_deg = 0.0, distance_m = 0.0;
  int cases = 0;
};

// Every case: valid, normal within 1 deg, distance within max(1 cm, 1 % of d).
Worst planeGrid(double outlier_fraction, std::uint64_t seed) {
  const std::vector<double> distances = {-1.0, 0.0, 0.1, 0.2, 0.35, 0.5, 0.75, 1.0, 1.5, 2.0, 2.5, 3.0};
  Worst worst;
  for (const double theta : {0.0, 15.0, 30.0, 45.0, 60.0}) {
    for (const double psi : {0.0, 90.0, 180.0, 270.0}) {
      if (theta == 0.0 && psi > 0.0) continue;
      const Vector3 n_T = tiltedNormal_T(theta, psi);
      Rig rig(wall(n_T), plantCamera(outlier_fraction), seed++);
      SurfaceEstimator estimator(SurfaceEstimatorParams(), rig.camera());
      for (double d : distances) {
        if (d < 0.0) d = rig.vehicle().tool_tip_radius_m / std::cos(theta * kDeg);  // the tip sphere touches
        const SurfaceFit e = estimator.estimate(rig.castFrom(vehicleFacing(kWallPoint_W, d)));
        const double normal_err = angleDeg(e.normal_T, n_T), distance_err = std::abs(e.distance_m - d);
        EXPECT_TRUE(e.valid && normal_err <= 1.0 && distance_err <= std::max(0.01, 0.01 * d))
            << "theta " << theta << " psi " << psi << " d " << d << ": " << reasonName(e.reason) << ", normal error "
            << normal_err << " deg, distance " << e.distance_m << " m (" << e.points << " points, radius " << e.radius_m
            << " m, rms " << e.residual_rms_m << " m, coverage " << e.coverage << ")";
        EXPECT_NEAR(e.contact_point_T.z(), e.distance_m, 1e-12);
        EXPECT_TRUE(e.contact_point_T.head<2>().isZero());
        worst.normal_deg = std::max(worst.normal_deg, normal_err);
        worst.distance_m = std::max(worst.distance_m, distance_err);
        ++worst.cases;
      }
    }
  }
  return worst;
}

TEST(SurfaceEstimatorOnPlanes, WithinOneDegreeAndOnePercentFromContactToThreeMetres) {
  for (const double outliers : {0.0, 0.3}) {
    const Worst w = planeGrid(outliers, 100);
    std::cout << "[ grid     ] outliers " << outliers << ": " << w.cases << " cases, worst normal error "
              << w.normal_deg << " deg, worst distance error " << w.distance_m << " m\n";
  }
}

// Range noise lies along the rays: least squares perpendicular to a plane tilts the normal of an oblique wall toward
// the ray (~4 sigma^2 cos^3 sin / r^2). The plain fit of A0_t (PCL's eigen33 on selected()) shows it; the estimate
// does not.
TEST(SurfaceEstimatorOnPlanes, NoObliqueBiasFromRangeNoise) {
  const Vector3 n_T = tiltedNormal_T(30.0, 0.0);
  Rig rig(wall(n_T), plantCamera(0.0), 7);
  SurfaceEstimator estimator(SurfaceEstimatorParams(), rig.camera());
  Vector3 estimate_error = Vector3::Zero(), plain_error = Vector3::Zero();
  const int frames = 30;
  for (int k = 0; k < frames; ++k) {
    const SurfaceFit e = estimator.estimate(rig.castFrom(vehicleFacing(kWallPoint_W, 3.0)));
    ASSERT_TRUE(e.valid) << reasonName(e.reason);
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
    Eigen::Vector4d mean = Eigen::Vector4d::Zero();
    pcl::computeMeanAndCovarianceMatrix(estimator.selected(), covariance, mean);
    double lambda = 0.0;
    Vector3 plain;
    pcl::eigen33(covariance, lambda, plain);
    estimate_error += (e.normal_T - n_T) / frames;
    plain_error += ((plain.z() > 0.0 ? -plain : plain) - n_T) / frames;
  }
  EXPECT_LT(estimate_error.norm() / kDeg, 0.15);
  EXPECT_GT(plain_error.norm() / kDeg, 0.3);
}

// C0_t of the paper (the mean of A0_t) leaves the axis where the selection is lopsided: on a 60 deg wall 3 m ahead,
// the far part lies beyond the camera's 4 m. The contact point stays on the axis; both lie on the wall.
TEST(SurfaceEstimatorOnPlanes, MeanPointDriftsOffTheAxisTheContactPointDoesNot) {
  const Vector3 n_T = tiltedNormal_T(60.0, 0.0);
  Rig rig(wall(n_T), plantCamera(0.3), 8);
  SurfaceEstimator estimator(SurfaceEstimatorParams(), rig.camera());
  const SurfaceFit e = estimator.estimate(rig.castFrom(vehicleFacing(kWallPoint_W, 3.0)));
  ASSERT_TRUE(e.valid) << reasonName(e.reason);
  const Vector3 contact_T(0.0, 0.0, 3.0);
  EXPECT_GT(e.mean_point_T.head<2>().norm(), 0.05);
  EXPECT_GT(e.mean_point_T.x(), 0.0);  // the near side: the wall recedes toward -x_t
  EXPECT_NEAR(n_T.dot(e.mean_point_T - contact_T), 0.0, 0.01);
  EXPECT_NEAR(e.contact_point_T.z(), 3.0, 0.03);
  ASSERT_EQ(static_cast<int>(estimator.selected().size()), e.points);
  Vector3 mean_C = Vector3::Zero();  // selected() is A0_t in the camera frame
  for (const auto& p : estimator.selected()) mean_C += Vector3(p.x, p.y, p.z) / e.points;
  EXPECT_TRUE(test::near(mean_C - rig.camera().tool_tip_C_m, e.mean_point_T, 1e-4));
}

// In contact the arm and the tip sphere fill the middle of the view: no point of A0_t was seen through them.
TEST(SurfaceEstimatorOnPlanes, TheToolIsNeverFitted) {
  for (const double theta : {0.0, 45.0}) {
    Rig rig(wall(tiltedNormal_T(theta, 180.0)), plantCamera(0.3), 9);
    const TofCameraModel cam = rig.camera();
    SurfaceEstimator estimator(SurfaceEstimatorParams(), cam);
    const Cloud& cloud = rig.castFrom(vehicleFacing(kWallPoint_W, 0.02 / std::cos(theta * kDeg)));
    int tool_points = 0;  // the camera does see the tool: points on the tip sphere
    for (const auto& p : cloud)
      if (std::abs((Vector3(p.x, p.y, p.z) - cam.tool_tip_C_m).norm() - cam.tool_tip_radius_m) < 0.005) ++tool_points;
    EXPECT_GT(tool_points, 20);
    const SurfaceFit e = estimator.estimate(cloud);
    ASSERT_TRUE(e.valid) << reasonName(e.reason);
    for (const auto& p : estimator.selected()) {
      const Vector3 ray = Vector3(p.x, p.y, p.z).normalized(), tip = cam.tool_tip_C_m;
      EXPECT_GT((tip - tip.dot(ray) * ray).norm(), cam.tool_tip_radius_m);  // past the tip sphere
      const double s = tip.z() / ray.z();                                   // the ray at the tip's depth
      const double arm = std::hypot(s * ray.x() - tip.x(), s * ray.y() - tip.y());
      EXPECT_TRUE(arm > kArmRadius_m || s * ray.z() > tip.z()) << "through the arm";
    }
  }
}

// ---- edges ----------------------------------------------------------------------------------------------------------

// A wall ending at an edge just outside the selection (3 cm) is a wall; ending inside it (half the radius from the
// axis), an edge, with nothing or a second wall 0.3 m behind. Toward +x_t the tool hides the rim of the selection
// beyond 1 m.
TEST(SurfaceEstimatorEdges, OutsideTheSelectionValidInsideAnEdge) {
  std::uint64_t seed = 20;
  for (const double d : {0.3, 1.0, 2.0}) {
    const double r = radiusAt(d);
    for (const Vector3& u_T :
         {Vector3(0.0, 1.0, 0.0), Vector3(0.0, -1.0, 0.0), Vector3(-1.0, 0.0, 0.0), Vector3(1.0, 0.0, 0.0)}) {
      if (u_T.x() > 0.0 && d > 1.0) continue;
      for (const double background : {0.0, 0.3}) {
        const Vector3 n_T(0.0, 0.0, -1.0);
        for (const bool inside : {false, true}) {
          Rig rig(wall(n_T, u_T, inside ? 0.5 * r : r + 0.03, background), plantCamera(0.3), seed++);
          SurfaceEstimator estimator(SurfaceEstimatorParams(), rig.camera());
          const SurfaceFit e = estimator.estimate(rig.castFrom(vehicleFacing(kWallPoint_W, d)));
          const std::string what = "d " + std::to_string(d) + " edge toward " + std::to_string(u_T.x()) + "," +
                                   std::to_string(u_T.y()) + " background " + std::to_string(background) + ": ";
          if (inside) {
            EXPECT_EQ(e.reason, Reason::kEdge) << what << reasonName(e.reason) << " coverage " << e.coverage;
            EXPECT_FALSE(e.valid);
          } else {
            EXPECT_TRUE(e.valid) << what << reasonName(e.reason) << " coverage " << e.coverage;
            EXPECT_LE(angleDeg(e.normal_T, n_T), 1.0) << what;
            EXPECT_NEAR(e.distance_m, d, std::max(0.01, 0.01 * d)) << what;
          }
        }
      }
    }
  }
}

// The documented reach of the edge test: an edge exactly kEdgeDetectedFraction x the radius from the axis, nothing
// behind it, is an edge in every direction the tool leaves in view (the reviewer's 0.6-0.9 r sweep gave "ok"); the
// edge just outside (r + 3 cm) is the valid case of OutsideTheSelectionValidInsideAnEdge.
TEST(SurfaceEstimatorEdges, DetectedOutToTheDocumentedFractionOfTheRadius) {
  const double f = SurfaceEstimatorParams::kEdgeDetectedFraction;
  EXPECT_DOUBLE_EQ(f, 0.8);
  std::uint64_t seed = 120;
  for (const double d : {0.3, 1.0, 2.0, 3.0}) {
    const double r = radiusAt(d);
    for (const Vector3& u_T : {Vector3(0.0, 1.0, 0.0), Vector3(0.0, -1.0, 0.0), Vector3(-1.0, 0.0, 0.0),
                               Vector3(std::sqrt(0.5), -std::sqrt(0.5), 0.0)}) {
      Rig rig(wall(Vector3(0.0, 0.0, -1.0), u_T, f * r), plantCamera(0.3), seed++);
      SurfaceEstimator estimator(SurfaceEstimatorParams(), rig.camera());
      const SurfaceFit e = estimator.estimate(rig.castFrom(vehicleFacing(kWallPoint_W, d)));
      EXPECT_EQ(e.reason, Reason::kEdge) << "d " << d << " edge at " << f << " r toward " << u_T.transpose() << ": "
                                         << reasonName(e.reason) << " coverage " << e.coverage;
      EXPECT_FALSE(e.valid);
    }
  }
}

// A step inside the selection: the wall ends at the axis and a second, parallel wall h behind it fills the other
// half (a board on a wall). Both halves lie within the residual gate; a fit across them tilts the normal by
// ~atan(h / radius) (up to 19 deg before the step test). The expected verdict follows from the geometry: edge.
// The plain wall at the same places is valid (the step test does not fire on one surface).
TEST(SurfaceEstimatorEdges, StepInsideTheSelectionIsAnEdge) {
  std::uint64_t seed = 140;
  const Vector3 n_T(0.0, 0.0, -1.0);
  struct Case {
    double d, h;
  };
  for (const Case c : {Case{0.3, 0.02}, Case{0.3, 0.05}, Case{1.0, 0.02}, Case{1.0, 0.05}, Case{2.0, 0.05}}) {
    for (const Vector3& u_T : {Vector3(0.0, 1.0, 0.0), Vector3(-1.0, 0.0, 0.0)}) {
      Rig rig(wall(n_T, u_T, 0.0, c.h), plantCamera(0.3), seed++);
      SurfaceEstimator estimator(SurfaceEstimatorParams(), rig.camera());
      const SurfaceFit e = estimator.estimate(rig.castFrom(vehicleFacing(kWallPoint_W, c.d)));
      EXPECT_EQ(e.reason, Reason::kEdge) << "d " << c.d << " step " << c.h << " toward " << u_T.transpose() << ": "
                                         << reasonName(e.reason) << ", normal error " << angleDeg(e.normal_T, n_T)
                                         << " deg";
      EXPECT_FALSE(e.valid);
    }
    Rig plain(wall(n_T), plantCamera(0.3), seed++);
    SurfaceEstimator estimator(SurfaceEstimatorParams(), plain.camera());
    const SurfaceFit e = estimator.estimate(plain.castFrom(vehicleFacing(kWallPoint_W, c.d)));
    EXPECT_TRUE(e.valid) << "plain wall d " << c.d << ": " << reasonName(e.reason);
  }
}

// ---- curved surfaces ------------------------------------------------------------------------------------------------

// The vault (config/scenes/ceiling_vault.yaml: axis along y_W, lowest at 4 m) of radius 3 m and 1.5 m, the tool
// pointing up (phi_t = 180 deg) or 20 deg toward +x_W (160 deg), its axis meeting the vault at angle alpha about the
// vault's axis from the lowest line: there the normal is (sin alpha, 0, -cos alpha); obliquity up to 45 deg. The plane
// through a patch of a convex surface lies behind its middle: the distance may be off by half the patch's sagitta along
// the axis.
TEST(SurfaceEstimatorCurved, VaultNormalAtTheAxisWithinTwoDegrees) {
  std::uint64_t seed = 40;
  double worst = 0.0;
  for (const double radius : {3.0, 1.5}) {
    Scene scene = loadScene(sourcePath("config/scenes/ceiling_vault.yaml"));
    ASSERT_EQ(scene.surfaces.size(), 1u);
    const double lowest = scene.surfaces[0].position_W_m.z() - scene.surfaces[0].size_m.x();
    scene.surfaces[0].size_m.x() = radius;
    scene.surfaces[0].position_W_m.z() = lowest + radius;
    const Vector3 axis_W = scene.surfaces[0].position_W_m;
    for (const double pitch_deg : {180.0, 160.0}) {
      VehicleModel vehicle = configVehicle();
      vehicle.tool_pitch_rad = pitch_deg * kDeg;
      const Vector3 z_t = vehicle.R_BT().col(2);  // level, yaw 0: body = world axes
      Rig rig(scene, plantCamera(0.3), seed++, vehicle);
      SurfaceEstimator estimator(SurfaceEstimatorParams(), rig.camera());
      for (const double alpha_deg : {-25.0, 0.0, 25.0}) {
        const Vector3 n_W(std::sin(alpha_deg * kDeg), 0.0, -std::cos(alpha_deg * kDeg));
        const Vector3 hit_W = axis_W + radius * n_W;
        const double obliquity = std::acos(-n_W.dot(z_t));
        for (const double d : {0.8, 2.0}) {
          const SurfaceFit e = estimator.estimate(rig.castFrom(hit_W - d * z_t - vehicle.toolTip_B()));
          const Vector3 n_T = rig.R_WT().transpose() * n_W;
          const double extent = radiusAt(d) / std::cos(obliquity);
          const double tolerance = std::max(0.01, 0.01 * d) + extent * extent / (4.0 * radius * std::cos(obliquity));
          const std::string what = "R " + std::to_string(radius) + " pitch " + std::to_string(pitch_deg) + " alpha " +
                                   std::to_string(alpha_deg) + " d " + std::to_string(d) + ": ";
          EXPECT_TRUE(e.valid) << what << reasonName(e.reason) << " curvature " << e.curvature_per_m;
          EXPECT_LE(angleDeg(e.normal_T, n_T), 2.0) << what;
          EXPECT_NEAR(e.distance_m, d, tolerance) << what;
          EXPECT_NEAR(e.curvature_per_m, 1.0 / radius, 0.25) << what;  // principal curvatures 1/R and 0
          worst = std::max(worst, angleDeg(e.normal_T, n_T));
        }
      }
    }
  }
  std::cout << "[ vault    ] worst normal error " << worst << " deg\n";
}

// A pole of 0.3 m radius (curvature 3.3 / m): not a plane at the scale of the selection.
TEST(SurfaceEstimatorCurved, ThinPoleIsTooCurved) {
  SceneSurface pole;
  pole.name = "pole";
  pole.type = SceneSurface::Type::kCylinder;
  pole.size_m = Vector3(0.3, 3.0, 0.0);  // axis along z_W
  for (const double d : {0.3, 0.6}) {
    pole.position_W_m = kWallPoint_W + Vector3(0.3, 0.0, 0.0);  // the crest at kWallPoint_W, facing the vehicle
    Rig rig(sceneOf({pole}), plantCamera(0.3), 60);
    SurfaceEstimator estimator(SurfaceEstimatorParams(), rig.camera());
    const SurfaceFit e = estimator.estimate(rig.castFrom(vehicleFacing(kWallPoint_W, d)));
    EXPECT_EQ(e.reason, Reason::kCurvature) << "d " << d << ": " << reasonName(e.reason);
    EXPECT_GT(e.curvature_per_m, 2.0);
    EXPECT_NEAR(e.distance_m, d, 0.03);  // still reported
  }
}

// ---- other verdicts -------------------------------------------------------------------------------------------------

TEST(SurfaceEstimatorVerdicts, RangeObliquityAndResidual) {
  {
    Rig rig(wall(tiltedNormal_T(0.0, 0.0)), plantCamera(0.3), 70);
    SurfaceEstimator estimator(SurfaceEstimatorParams(), rig.camera());
    EXPECT_EQ(estimator.estimate(rig.castFrom(vehicleFacing(kWallPoint_W, 3.4))).reason, Reason::kOutOfRange);
  }
  {
    Rig rig(wall(tiltedNormal_T(76.0, 90.0)), plantCamera(0.3), 71);
    SurfaceEstimator estimator(SurfaceEstimatorParams(), rig.camera());
    EXPECT_EQ(estimator.estimate(rig.castFrom(vehicleFacing(kWallPoint_W, 1.0))).reason, Reason::kOblique);
  }
  {
    TofRaycasterParams rough = plantCamera(0.0);
    rough.depth_noise_rel = 0.05;  // five times what the estimator expects
    Rig rig(wall(tiltedNormal_T(0.0, 0.0)), rough, 72);
    SurfaceEstimator estimator(SurfaceEstimatorParams(), rig.camera());
    const SurfaceFit e = estimator.estimate(rig.castFrom(vehicleFacing(kWallPoint_W, 1.0)));
    EXPECT_EQ(e.reason, Reason::kResidual);
    EXPECT_GT(e.residual_rms_m, 0.03);
  }
  {
    Rig rig(sceneOf({}), plantCamera(0.0), 73);  // nothing in range: every pixel NaN
    SurfaceEstimator estimator(SurfaceEstimatorParams(), rig.camera());
    const SurfaceFit e = estimator.estimate(rig.castFrom(Vector3(0.0, 0.0, 2.0)));
    EXPECT_EQ(e.reason, Reason::kTooFewPoints);
    EXPECT_TRUE(allFinite(e));
  }
}

// ---- invalid input --------------------------------------------------------------------------------------------------

Cloud organised(int width, int height, const pcl::PointXYZ& fill) {
  Cloud c;
  c.resize(static_cast<std::size_t>(width * height), fill);
  c.width = static_cast<std::uint32_t>(width);
  c.height = static_cast<std::uint32_t>(height);
  c.is_dense = false;
  return c;
}

void expectInvalid(SurfaceEstimator& estimator, const Cloud& cloud, Reason reason, const std::string& what) {
  SurfaceFit e;
  EXPECT_NO_THROW(e = estimator.estimate(cloud)) << what;
  EXPECT_FALSE(e.valid) << what;
  EXPECT_EQ(e.reason, reason) << what << ": " << reasonName(e.reason);
  EXPECT_TRUE(allFinite(e)) << what;
}

TEST(SurfaceEstimatorInput, InvalidCloudsGiveAnInvalidEstimateWithItsReason) {
  const TofCameraModel cam = cameraOf(configVehicle(), plantCamera(0.0));
  SurfaceEstimator estimator(SurfaceEstimatorParams(), cam);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  expectInvalid(estimator, Cloud(), Reason::kInvalidInput, "empty");
  expectInvalid(estimator, organised(100, 100, pcl::PointXYZ(0.f, 0.f, 1.f)), Reason::kInvalidInput, "wrong size");
  expectInvalid(estimator, organised(224 * 171, 1, pcl::PointXYZ(0.f, 0.f, 1.f)), Reason::kInvalidInput, "unorganised");
  expectInvalid(estimator, organised(224, 171, pcl::PointXYZ(nan, nan, nan)), Reason::kTooFewPoints, "all NaN");
  // One surface point repeated everywhere; points on one line (the image row of the axis, y = 0, 1 m ahead).
  const Vector3 ahead = cam.tool_tip_C_m + Vector3(0.0, 0.0, 1.0);
  const pcl::PointXYZ point(static_cast<float>(ahead.x()), static_cast<float>(ahead.y()),
                            static_cast<float>(ahead.z()));
  expectInvalid(estimator, organised(224, 171, point), Reason::kInvalidInput, "one point");
  Cloud line = organised(224, 171, pcl::PointXYZ(nan, nan, nan));
  const int row = 85;  // y / z = 0
  for (int u = 0; u < 224; ++u) {
    const double tan_x = (u - 111.5) / (112.0 / std::tan(31.0 * kDeg));
    line[static_cast<std::size_t>(row * 224 + u)] =
        pcl::PointXYZ(static_cast<float>(tan_x * ahead.z()), 0.f, static_cast<float>(ahead.z()));
  }
  expectInvalid(estimator, line, Reason::kInvalidInput, "collinear");
}

// A real frame with only its axis row left (collinear after ray-casting), and clouds of garbage: never a throw,
// never a NaN.
TEST(SurfaceEstimatorInput, GarbageNeverThrowsNorGivesNaN) {
  Rig rig(wall(tiltedNormal_T(20.0, 90.0)), plantCamera(0.3), 80);
  SurfaceEstimator estimator(SurfaceEstimatorParams(), rig.camera());
  Cloud frame = rig.castFrom(vehicleFacing(kWallPoint_W, 1.0));
  Cloud row = frame;
  for (std::size_t i = 0; i < row.size(); ++i)
    if (static_cast<int>(i) / 224 != 85) row[i] = pcl::PointXYZ(NAN, NAN, NAN);
  expectInvalid(estimator, row, Reason::kInvalidInput, "one row of a frame");
  std::mt19937 rng(5);
  const float specials[] = {NAN, INFINITY, -INFINITY, 1e30f, -1e30f, 0.f, 1e-40f, 3.4e38f};
  for (int trial = 0; trial < 40; ++trial) {
    Cloud garbage = frame;
    std::uniform_real_distribution<float> unit(0.f, 1.f);
    std::normal_distribution<float> normal(0.f, 2.f);
    const float share = trial < 20 ? 0.1f : 1.0f;
    for (auto& p : garbage) {
      if (unit(rng) >= share) continue;
      for (float* c : {&p.x, &p.y, &p.z}) *c = unit(rng) < 0.5f ? specials[rng() % 8] : normal(rng);
    }
    SurfaceFit e;
    EXPECT_NO_THROW(e = estimator.estimate(garbage)) << trial;
    EXPECT_TRUE(allFinite(e)) << trial;
    if (e.valid) {
      EXPECT_NEAR(e.normal_T.norm(), 1.0, 1e-9);
    }
  }
}

TEST(SurfaceEstimatorInput, ImpossibleParametersAndCamerasAreRefusedNamingTheField) {
  const TofCameraModel cam = cameraOf(configVehicle(), plantCamera(0.0));
  TofCameraModel bad_cam = cam;
  bad_cam.fov_x_deg = NAN;
  EXPECT_NE(refusal([&] { SurfaceEstimator(SurfaceEstimatorParams(), bad_cam); }).find("camera.fov_x_deg"),
            std::string::npos);
  bad_cam = cam;
  bad_cam.tool_tip_C_m.x() = INFINITY;
  EXPECT_NE(refusal([&] { SurfaceEstimator(SurfaceEstimatorParams(), bad_cam); }).find("camera.tool_tip_C_m[0]"),
            std::string::npos);
  SurfaceEstimatorParams bad;
  bad.min_radius_m = -0.1;
  bad.max_obliquity_deg = 95.0;
  const std::string both = refusal([&] { SurfaceEstimator(bad, cam); });
  EXPECT_NE(both.find("surface.min_radius_m"), std::string::npos) << both;
  EXPECT_NE(both.find("surface.max_obliquity_deg"), std::string::npos) << both;
  SurfaceEstimatorParams variation;
  variation.max_curvature = 0.02;  // a surface variation (eigenvalue ratio), not a curvature in 1/m
  EXPECT_NE(refusal([&] { SurfaceEstimator(variation, cam); }).find("surface.max_curvature"), std::string::npos);
  EXPECT_EQ(refusal([&] { SurfaceEstimator(SurfaceEstimatorParams(), cam); }), "");
  EXPECT_STREQ(reasonName(Reason::kEdge), "edge");
  EXPECT_STREQ(reasonName(Reason::kOutOfRange), "out_of_range");
}

// config/perception.yaml: every parameter of the estimator is read (none silently left at its default), a key the
// loader does not know is refused by name, and the tool's bounds are refused naming field and value.
TEST(SurfaceEstimatorConfig, EveryKeyReadUnknownKeysAndBadToolBoundsRefused) {
  const VehicleModel vehicle = configVehicle();
  const std::string path = sourcePath("config/perception.yaml");
  const YAML::Node file = loadYamlFile(path, "perception config");
  const SurfaceEstimatorConfig c = surfaceEstimatorConfigFromYaml(file, vehicle, path);
  EXPECT_DOUBLE_EQ(c.estimator.range_noise_rel, file["surface_estimator"]["range_noise_rel"].as<double>());
  EXPECT_EQ(c.estimator.trim_iterations, file["surface_estimator"]["trim_iterations"].as<int>());
  EXPECT_DOUBLE_EQ(c.estimator.curvature_sigma, file["surface_estimator"]["curvature_sigma"].as<double>());
  EXPECT_DOUBLE_EQ(c.estimator.edge_sector_ratio, file["surface_estimator"]["edge_sector_ratio"].as<double>());
  EXPECT_DOUBLE_EQ(c.estimator.edge_rim_ratio, file["surface_estimator"]["edge_rim_ratio"].as<double>());
  EXPECT_DOUBLE_EQ(c.estimator.edge_step_chi2, file["surface_estimator"]["edge_step_chi2"].as<double>());
  EXPECT_DOUBLE_EQ(c.estimator.min_inlier_fraction, file["surface_estimator"]["min_inlier_fraction"].as<double>());
  const auto changed = [&](const std::string& section, const std::string& key, double value) {
    YAML::Node copy = YAML::Clone(file);
    copy[section][key] = value;
    return refusal([&] { surfaceEstimatorConfigFromYaml(copy, vehicle, path); });
  };
  // Read, not ignored: a value out of its range is refused.
  EXPECT_NE(changed("surface_estimator", "range_noise_rel", 0.7).find("surface.range_noise_rel"), std::string::npos);
  EXPECT_NE(changed("surface_estimator", "edge_sector_ratio", 2.0).find("surface.edge_sector_ratio"),
            std::string::npos);
  EXPECT_NE(changed("surface_estimator", "trim_iterations", 0).find("surface_estimator.trim_iterations"),
            std::string::npos);
  const std::string unknown = changed("surface_estimator", "edge_ratio", 0.5);  // a typo
  EXPECT_NE(unknown.find("surface_estimator.edge_ratio"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("unknown key"), std::string::npos) << unknown;
  EXPECT_NE(changed("camera", "tool_tip_radius_m", 0.02).find("camera.tool_tip_radius_m"), std::string::npos)
      << "comes from the vehicle";
  const std::string clearance = changed("surface_estimator", "tip_clearance_m", 0.2);
  EXPECT_NE(clearance.find("surface.tip_clearance_m"), std::string::npos) << clearance;
  EXPECT_NE(clearance.find("0.2"), std::string::npos) << clearance;
  const std::string arm = changed("camera", "tool_arm_radius_m", 0.15);
  EXPECT_NE(arm.find("camera.tool_arm_radius_m"), std::string::npos) << arm;
  EXPECT_NE(arm.find("0.15"), std::string::npos) << arm;
  // The tip at 0.43 m from the camera: a camera reaching 0.4 m cannot see past it.
  const std::string range = changed("camera", "range_max_m", 0.4);
  EXPECT_NE(range.find("camera.tool_tip_C_m"), std::string::npos) << range;
  EXPECT_EQ(refusal([&] { surfaceEstimatorConfigFromYaml(file, vehicle, path); }), "");
  TofCameraModel cam = cameraOf(vehicle, plantCamera(0.0));
  cam.tool_tip_radius_m = 0.5;
  EXPECT_NE(refusal([&] { cam.validate(); }).find("camera.tool_tip_radius_m"), std::string::npos);
}

}  // namespace
}  // namespace omav_inspection
