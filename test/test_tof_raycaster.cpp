// SPDX-License-Identifier: BSD-3-Clause
#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iomanip>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "omav_inspection/sim/pixel_noise.h"
#include "omav_inspection/sim/plant_sim.h"
#include "omav_inspection/sim/tof_camera_thread.h"
#include "omav_inspection/sim/tof_raycaster.h"
#include "test_helpers.h"

namespace omav_inspection {
namespace {

using test::sourcePath;

constexpr double kPi = 3.14159265358979323846;
constexpr int kW = 224, kH = 171;

// The pinhole of the brief, written out independently of the code: x/z and y/z of pixel (u, v)'s ray.
double tanX(int u) { return std::tan(31.0 * kPi / 180.0) * (2.0 * (u + 0.5) / kW - 1.0); }
double tanY(int v) { return std::tan(22.5 * kPi / 180.0) * (2.0 * (v + 0.5) / kH - 1.0); }
Vector3 ray(int u, int v) { return Vector3(tanX(u), tanY(v), 1.0).normalized(); }

// Range of a point, NaN if there is no return.
double rangeOf(const Eigen::Vector3f& p) { return p.allFinite() ? p.cast<double>().norm() : std::nan(""); }

// An ideal camera: no noise, no artefacts, own body not seen (the struct defaults but for the noise).
TofRaycasterParams idealCamera() {
  TofRaycasterParams p;
  p.depth_noise_rel = 0.0;
  return p;
}

// A MuJoCo model of static world geoms, compiled from memory, with its kinematics computed. The camera of these
// tests sits at the world origin with the tof axes along the world axes (optical axis +z_W).
class MjWorld {
 public:
  explicit MjWorld(const std::string& geoms, const std::string& assets = "") {
    const std::string xml = "<mujoco>" + (assets.empty() ? "" : "<asset>" + assets + "</asset>") + "<worldbody>" +
                            geoms + "</worldbody></mujoco>";
    const char* name = "test_tof_raycaster.xml";
    auto vfs = std::make_unique<mjVFS>();
    mj_defaultVFS(vfs.get());
    EXPECT_EQ(mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())), 0);
    std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), name)], xml.data(), xml.size());
    char error[1000] = "";
    m_ = mj_loadXML(name, vfs.get(), error, sizeof(error));
    mj_deleteVFS(vfs.get());
    if (!m_) throw std::runtime_error(std::string("MJCF refused: ") + error + "\n" + xml);
    d_ = mj_makeData(m_);
    mj_forward(m_, d_);
  }
  ~MjWorld() {
    mj_deleteData(d_);
    mj_deleteModel(m_);
  }
  MjWorld(const MjWorld&) = delete;
  MjWorld& operator=(const MjWorld&) = delete;

  int cast(TofRaycaster& camera) const { return camera.cast(m_, d_, -1, Vector3::Zero(), Matrix3::Identity()); }
  const mjModel* model() const { return m_; }
  const mjData* data() const { return d_; }

 private:
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
};

// A wall facing the camera at z = 2 m (its front face) filling the view, and a 0.4 m x 0.4 m box in front of it
// whose front face is at z = 1 m, centred on the optical axis.
constexpr double kWall_m = 2.0, kFront_m = 1.0, kBoxHalf_m = 0.2;
const char* kBoxBeforeWall =
    "<geom type=\"box\" pos=\"0 0 2.05\" size=\"3 3 0.05\"/>"
    "<geom type=\"box\" pos=\"0 0 1.1\" size=\"0.2 0.2 0.1\"/>";

// Does pixel (u, v)'s ray hit the box's front face (it cannot hit the box's sides: the rays diverge from the
// axis)? -1 for a ray within 1e-6 of the silhouette, which a test must not depend on.
int seesTheBox(int u, int v) {
  const double x = std::abs(tanX(u)) * kFront_m, y = std::abs(tanY(v)) * kFront_m;
  if (std::abs(x - kBoxHalf_m) < 1e-6 || std::abs(y - kBoxHalf_m) < 1e-6) return -1;
  return x < kBoxHalf_m && y < kBoxHalf_m ? 1 : 0;
}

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

// The camera of config/vehicle.yaml at phi_t = 90 deg, by hand: in tof axes (= tool axes, origin at the camera,
// 6 cm to the -x_t side of the arm and 12 cm along it) the arm's axis is the line x = 0.06, y = 0 from z = -0.12 to
// 0.525 - 0.12 = 0.405 m (the builder ends the arm 5 mm before the tip sphere), radius 0.012 m; the tip sphere's
// centre is at (0.06, 0, 0.55 - 0.12) = (0.06, 0, 0.43) m, radius 0.02 m.
const Vector3 kTip_C(0.06, 0.0, 0.43), kArmEnd_C(0.06, 0.0, 0.405);
constexpr double kTipRadius_m = 0.02, kArmRadius_m = 0.012;

// Nearest positive hit of the unit ray r from the origin with a sphere, +inf if none.
double sphereHit(const Vector3& r, const Vector3& centre, double radius) {
  const double b = r.dot(centre), disc = b * b - centre.squaredNorm() + radius * radius;
  return disc >= 0.0 && b - std::sqrt(disc) > 0.0 ? b - std::sqrt(disc) : std::numeric_limits<double>::infinity();
}

// Distance of p to the arm's axis segment.
double armDistance(const Vector3& p) {
  const double z = std::clamp(p.z(), -0.12, kArmEnd_C.z());
  return (p - Vector3(kArmEnd_C.x(), 0.0, z)).norm();
}

TEST_F(TofOnWhiteboard, TheCameraSeesTheArmAndTheTipWhereGeometrySays) {
  TofRaycasterParams p = idealCamera();
  p.see_own_body = true;
  TofRaycaster own(p, 9);
  castAt(1.0);  // the board at z = 1 m
  Vector3 p_WC;
  Matrix3 R_WC;
  sim_.tofPose_W(p_WC, R_WC);
  own.cast(sim_.model(), sim_.data(), sim_.vehicleBodyId(), p_WC, R_WC);
  // Row 85 is the plane y = 0 through the arm's axis: a ray (t, 0, 1) meets the arm's top line x = 0.048 m at
  // z = 0.048 / t, else the end cap or the tip sphere, else the board.
  int on_tip = 0, on_arm = 0;
  for (int u = 0; u < kW; ++u) {
    const double t = tanX(u);
    const Vector3 r = ray(u, 85);
    double expected = r.norm() / r.z();  // the board
    bool tip = false;
    if (t > 0.0 && 0.048 / t <= kArmEnd_C.z()) expected = std::min(expected, 0.048 / t * std::sqrt(1.0 + t * t));
    expected = std::min(expected, sphereHit(r, kArmEnd_C, kArmRadius_m));
    if (sphereHit(r, kTip_C, kTipRadius_m) < expected) expected = sphereHit(r, kTip_C, kTipRadius_m), tip = true;
    const Eigen::Vector3f& point = own.points()[static_cast<std::size_t>(85 * kW + u)];
    if (expected < 0.1) {  // nearer than range_min_m: the arm's root at the image edge
      EXPECT_TRUE(point.array().isNaN().all()) << "u = " << u;
      continue;
    }
    ASSERT_NEAR(rangeOf(point), expected, 1e-5) << "u = " << u;
    if (tip) {
      ++on_tip;
      EXPECT_NEAR((point.cast<double>() - kTip_C).norm(), kTipRadius_m, 1e-5);
    }
    on_arm += !tip && expected < 0.5 ? 1 : 0;
  }
  EXPECT_GE(on_tip, 3);   // the upper rim of the tip, above the arm: u = 129..133 (the arm hides the rest)
  EXPECT_GE(on_arm, 70);  // 80: from 0.1 m (range_min_m) to the arm end
  // The whole image: whatever is nearer than the board is the arm's or the tip's surface, nothing else of the
  // vehicle (hull, rotor groups, legs) is seen.
  int near_points = 0;
  for (const Eigen::Vector3f& point : own.points()) {
    if (!point.allFinite() || point.z() > 0.9) continue;
    ++near_points;
    const Vector3 q = point.cast<double>();
    EXPECT_TRUE(std::abs(armDistance(q) - kArmRadius_m) < 1e-5 || std::abs((q - kTip_C).norm() - kTipRadius_m) < 1e-5)
        << q.transpose();
  }
  EXPECT_GT(near_points, 1000);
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
  TofRaycasterParams q;
  q.flying_pixel_depth_jump_m = -0.1;
  q.outlier_fraction = 0.7;
  q.grazing_min_cos = 1.0;
  const std::string what = test::refusal([&] { TofRaycaster camera(q, 1); });
  EXPECT_NE(what.find("tof.flying_pixel_depth_jump_m = -0.1"), std::string::npos) << what;
  EXPECT_NE(what.find("tof.outlier_fraction = 0.7"), std::string::npos) << what;
  EXPECT_NE(what.find("tof.grazing_min_cos = 1 "), std::string::npos) << what;
}

TEST(TofRaycaster, RaysSpanTheFieldOfView) {
  TofRaycaster camera(TofRaycasterParams(), 1);
  const Vector3 left = camera.ray_C(0, 85), right = camera.ray_C(223, 85);
  const double fov_x = std::atan2(right.x(), right.z()) - std::atan2(left.x(), left.z());
  EXPECT_NEAR(fov_x * 180.0 / 3.14159265358979, 62.0 * (223.0 / 224.0), 0.3);  // pixel centres
  EXPECT_GT(camera.ray_C(112, 170).y(), 0.0);                                  // rows along +y_tof
  EXPECT_GT(camera.ray_C(223, 85).x(), 0.0);                                   // columns along +x_tof
}

TEST(TofRaycaster, IntrinsicsInvertTheRays) {
  TofRaycaster camera(TofRaycasterParams(), 1);
  const PinholeIntrinsics k = camera.intrinsics();
  EXPECT_EQ(k.width_px, kW);
  EXPECT_EQ(k.height_px, kH);
  EXPECT_NEAR(k.fx, 112.0 / std::tan(31.0 * kPi / 180.0), 1e-9);  // 186.40 px
  EXPECT_NEAR(k.fy, 85.5 / std::tan(22.5 * kPi / 180.0), 1e-9);   // 206.41 px
  EXPECT_EQ(k.cx, 111.5);  // pixel centres at integer coordinates: the optical axis between columns 111 and 112
  EXPECT_EQ(k.cy, 85.0);   // and through the centre of row 85
  double worst = 0.0;
  for (int v = 0; v < kH; ++v) {
    for (int u = 0; u < kW; ++u) {
      const Vector3& r = camera.ray_C(u, v);
      ASSERT_NEAR(r.norm(), 1.0, 1e-12);
      worst = std::max({worst, std::abs(k.fx * r.x() / r.z() + k.cx - u), std::abs(k.fy * r.y() / r.z() + k.cy - v)});
    }
  }
  EXPECT_LT(worst, 1e-9);  // [px]
}

TEST(TofRaycaster, PlaneAtKnownDistanceGivesTheExactDepth) {
  const MjWorld world("<geom type=\"plane\" pos=\"0 0 1.5\" zaxis=\"0 0 -1\" size=\"10 10 0.1\"/>");
  TofRaycaster camera(idealCamera(), 3);
  EXPECT_EQ(world.cast(camera), kW * kH);
  for (int v = 0; v < kH; ++v) {
    for (int u = 0; u < kW; ++u) {
      const Eigen::Vector3f& p = camera.points()[static_cast<std::size_t>(v * kW + u)];
      ASSERT_NEAR(p.z(), 1.5, 1e-6) << u << ", " << v;
      ASSERT_NEAR(p.x(), 1.5 * tanX(u), 1e-6) << u << ", " << v;
      ASSERT_NEAR(p.y(), 1.5 * tanY(v), 1e-6) << u << ", " << v;
    }
  }
}

TEST(TofRaycaster, RangeNoiseGrowsWithTheRange) {
  for (const double distance : {1.0, 3.0}) {
    const MjWorld world("<geom type=\"plane\" pos=\"0 0 " + std::to_string(distance) +
                        "\" zaxis=\"0 0 -1\" size=\"20 20 0.1\"/>");
    TofRaycasterParams p;
    p.depth_noise_rel = 0.01;
    TofRaycaster camera(p, 4);
    world.cast(camera);
    double sum = 0.0, squares = 0.0;
    int n = 0;
    for (const auto& point : camera.points()) {
      if (!point.allFinite()) continue;
      const double error = point.z() - distance;  // z and range scale alike along a ray
      sum += error, squares += error * error, ++n;
    }
    ASSERT_GT(n, 30000);
    EXPECT_NEAR(sum / n, 0.0, 5.0 * 0.01 * distance / std::sqrt(n));
    EXPECT_NEAR(std::sqrt(squares / n), 0.01 * distance, 0.03 * 0.01 * distance);  // 1 sigma = 1 % of 1 m, 3 m
  }
}

TEST(TofRaycaster, FlyingPixelsLieBetweenTheSurfacesOnlyAtTheDepthEdge) {
  const MjWorld world(kBoxBeforeWall);
  TofRaycasterParams p = idealCamera();
  p.flying_pixel_depth_jump_m = 0.05;
  TofRaycaster camera(p, 5);
  EXPECT_EQ(world.cast(camera), kW * kH);
  int edge_pixels = 0, mixed = 0;
  double weights = 0.0;
  for (int v = 0; v < kH; ++v) {
    for (int u = 0; u < kW; ++u) {
      const int box = seesTheBox(u, v);
      ASSERT_GE(box, 0) << "a ray on the silhouette: move the box";
      bool edge = false;  // a 4-neighbour sees the other surface
      for (const auto& [du, dv] : {std::pair{-1, 0}, {1, 0}, {0, -1}, {0, 1}}) {
        const int un = u + du, vn = v + dv;
        if (un >= 0 && un < kW && vn >= 0 && vn < kH && seesTheBox(un, vn) != box) edge = true;
      }
      const double r_front = kFront_m / ray(u, v).z(), r_wall = kWall_m / ray(u, v).z();
      const double r = rangeOf(camera.points()[static_cast<std::size_t>(v * kW + u)]);
      const bool between = r > r_front + 1e-5 && r < r_wall - 1e-5;
      if (edge) {
        ++edge_pixels;
        EXPECT_GE(r, r_front - 1e-5) << u << ", " << v;
        EXPECT_LE(r, r_wall + 1e-5) << u << ", " << v;
        weights += (r - r_front) / (r_wall - r_front);
      } else {
        EXPECT_NEAR(r, box ? r_front : r_wall, 1e-5) << u << ", " << v;  // away from the edge: the exact range
      }
      mixed += between ? 1 : 0;
    }
  }
  // The box's silhouette is ~75 px square: ~4 x 75 pixels on each side of the edge.
  EXPECT_GT(edge_pixels, 500);
  EXPECT_LT(edge_pixels, 700);
  EXPECT_GE(mixed, edge_pixels - 2);  // a weight within 1e-5 of 0 or 1 is not "between": ~0.01 expected such draws
  EXPECT_NEAR(weights / edge_pixels, 0.5, 5.0 * std::sqrt(1.0 / 12.0 / edge_pixels));  // uniform weight
  // Disabled, the same frame has no point between the surfaces.
  TofRaycaster clean(idealCamera(), 5);
  world.cast(clean);
  for (const Eigen::Vector3f& point : clean.points())
    EXPECT_TRUE(std::abs(point.z() - kFront_m) < 1e-5 || std::abs(point.z() - kWall_m) < 1e-5) << point.transpose();
}

TEST(TofRaycaster, OutlierFractionMatchesWithinStatisticalBounds) {
  const MjWorld world("<geom type=\"plane\" pos=\"0 0 1.5\" zaxis=\"0 0 -1\" size=\"10 10 0.1\"/>");
  TofRaycasterParams p = idealCamera();
  p.outlier_fraction = 0.02;
  TofRaycaster camera(p, 6);
  const int frames = 5;
  int outliers = 0, returns = 0;
  double sum = 0.0;
  for (int f = 0; f < frames; ++f) {
    returns += world.cast(camera);
    for (int v = 0; v < kH; ++v) {
      for (int u = 0; u < kW; ++u) {
        const Eigen::Vector3f& point = camera.points()[static_cast<std::size_t>(v * kW + u)];
        const double r = rangeOf(point);
        if (std::abs(point.z() - 1.5) < 1e-5) continue;
        ++outliers, sum += r;
        EXPECT_GE(r, 0.1 - 1e-6);
        EXPECT_LE(r, 4.0 + 1e-6);
        EXPECT_NEAR((point.cast<double>() / r - ray(u, v)).norm(), 0.0, 1e-6);  // along the pixel's ray
      }
    }
  }
  EXPECT_EQ(returns, frames * kW * kH);                                                        // an outlier is a return
  const double n = frames * kW * kH, expected = 0.02 * n, sigma = std::sqrt(n * 0.02 * 0.98);  // 3830 +/- 61
  EXPECT_NEAR(outliers, expected, 5.0 * sigma);
  EXPECT_NEAR(sum / outliers, 0.5 * (0.1 + 4.0), 5.0 * 3.9 / std::sqrt(12.0 * expected));  // uniform in the gate
}

// A large box whose face passes through (0, 0, 1) m with its outward normal n = (sin a, 0, -cos a): the central
// ray meets it at incidence a.
std::string tiltedBoard(double a_deg) {
  const double a = a_deg * kPi / 180.0;
  const Vector3 n(std::sin(a), 0.0, -std::cos(a)), centre = Vector3(0.0, 0.0, 1.0) - 0.05 * n;
  std::ostringstream x;
  x << std::setprecision(17) << "<geom type=\"box\" size=\"6 6 0.05\" pos=\"" << centre.x() << ' ' << centre.y() << ' '
    << centre.z() << "\" zaxis=\"" << n.x() << ' ' << n.y() << ' ' << n.z() << "\"/>";
  return x.str();
}

TEST(TofRaycaster, GrazingSurfacesGiveNoReturn) {
  TofRaycasterParams p = idealCamera();
  p.grazing_min_cos = 0.1;  // 84.26 deg
  for (const double a_deg : {85.0, 80.0}) {
    const MjWorld world(tiltedBoard(a_deg));
    TofRaycaster camera(p, 7);
    world.cast(camera);
    const double a = a_deg * kPi / 180.0;
    const Vector3 n(std::sin(a), 0.0, -std::cos(a));
    int seen = 0, grazing = 0;
    for (int v = 0; v < kH; ++v) {
      for (int u = 0; u < kW; ++u) {
        const Vector3 r = ray(u, v);
        const double cos_incidence = r.dot(-n), s = -n.z() / cos_incidence;  // face: n . (x - e_z) = 0
        if (!(cos_incidence > 0.0) || s < 0.1 || s > 4.0 || std::abs(cos_incidence - 0.1) < 1e-6) continue;
        const bool expected = cos_incidence >= 0.1;
        const double range = rangeOf(camera.points()[static_cast<std::size_t>(v * kW + u)]);
        EXPECT_EQ(std::isfinite(range), expected) << u << ", " << v << ": cos " << cos_incidence;
        if (expected) {
          EXPECT_NEAR(range, s, 1e-5);
        }
        (expected ? seen : grazing) += 1;
      }
    }
    const double central = rangeOf(camera.points()[static_cast<std::size_t>(85 * kW + 112)]);
    if (a_deg > 84.26) {
      EXPECT_TRUE(std::isnan(central));  // tilted beyond the limit: the centre of the image is empty
      EXPECT_GT(grazing, 1000);
    } else {
      EXPECT_NEAR(central, 1.0 / ray(112, 85).dot(-n) * std::cos(a), 1e-5);  // below it: seen
      EXPECT_GT(seen, 10000);
    }
    // Disabled: every pixel that meets the face in range returns.
    TofRaycaster all(idealCamera(), 7);
    world.cast(all);
    EXPECT_TRUE(std::isfinite(rangeOf(all.points()[static_cast<std::size_t>(85 * kW + 112)])));
  }
}

TEST(TofRaycaster, SurfaceNormalsOfTheSceneGeomTypes) {
  // Box and cylinder rotated 90 deg about x (local y = world z, local z = world -y); normals by hand.
  const MjWorld world(
      "<geom type=\"box\" pos=\"1 2 3\" size=\"0.1 0.2 0.3\" euler=\"90 0 0\"/>"
      "<geom type=\"cylinder\" pos=\"0 0 5\" size=\"0.5 1\" euler=\"90 0 0\"/>"
      "<geom type=\"capsule\" pos=\"0 3 0\" size=\"0.1 0.4\"/>"
      "<geom type=\"sphere\" pos=\"2 0 0\" size=\"0.3\"/>"
      "<geom type=\"plane\" pos=\"0 0 -1\" size=\"1 1 1\" zaxis=\"0 1 0\"/>");
  const auto normal = [&](int geom, const Vector3& p) {
    return geomSurfaceNormal_W(world.model(), world.data(), geom, p);
  };
  using test::near;
  // box: local half sizes 0.1 0.2 0.3 along x, y, z; world: x = x, local y = world z, local z = world -y
  EXPECT_TRUE(near(normal(0, Vector3(1.0, 2.0 - 0.3, 3.05)), Vector3(0, -1, 0), 1e-12));  // local +z face
  EXPECT_TRUE(near(normal(0, Vector3(1.0, 2.05, 3.2)), Vector3(0, 0, 1), 1e-12));         // local +y face
  EXPECT_TRUE(near(normal(0, Vector3(0.9, 2.0, 3.0)), Vector3(-1, 0, 0), 1e-12));         // local -x face
  // cylinder, axis along world y: side and cap
  EXPECT_TRUE(near(normal(1, Vector3(0.3, 0.2, 5.4)), Vector3(0.6, 0, 0.8), 1e-12));
  EXPECT_TRUE(near(normal(1, Vector3(0.1, -1.0, 5.2)), Vector3(0, -1, 0), 1e-12));  // cap at local +z
  // capsule along world z: side and end
  EXPECT_TRUE(near(normal(2, Vector3(0.0, 3.1, 0.2)), Vector3(0, 1, 0), 1e-12));
  EXPECT_TRUE(near(normal(2, Vector3(0.06, 3.0, 0.48)), Vector3(0.6, 0, 0.8), 1e-12));
  EXPECT_TRUE(near(normal(3, Vector3(2.0, 0.0, -0.3)), Vector3(0, 0, -1), 1e-12));  // sphere
  EXPECT_TRUE(near(normal(4, Vector3(0.5, -1.0, 0.2)), Vector3(0, 1, 0), 1e-12));   // plane
}

TEST(TofRaycaster, FramesAreDeterministicPerSeed) {
  const MjWorld world(kBoxBeforeWall);
  TofRaycasterParams p;  // range noise on
  p.flying_pixel_depth_jump_m = 0.05;
  p.outlier_fraction = 0.005;
  p.grazing_min_cos = 0.1;
  TofRaycaster a(p, 11), b(p, 11), c(p, 12);
  const auto same = [](const TofRaycaster& x, const TofRaycaster& y) {
    for (std::size_t i = 0; i < x.points().size(); ++i) {
      const Eigen::Vector3f &px = x.points()[i], &py = y.points()[i];
      if (!(px.array() == py.array() || (px.array().isNaN() && py.array().isNaN())).all()) return false;
    }
    return true;
  };
  world.cast(a), world.cast(b), world.cast(c);
  EXPECT_TRUE(same(a, b));
  EXPECT_FALSE(same(a, c));
  const std::vector<Eigen::Vector3f> first = a.points();
  world.cast(a), world.cast(b);
  EXPECT_TRUE(same(a, b));
  EXPECT_NE(first[100], a.points()[100]);  // a new frame draws new noise
  a.reset(11);
  world.cast(a);
  EXPECT_EQ(std::memcmp(first.data(), a.points().data(), first.size() * sizeof(Eigen::Vector3f)), 0);
}

}  // namespace
}  // namespace omav_inspection

namespace omav_inspection {
namespace {

bool sameFrame(const std::vector<Eigen::Vector3f>& a, const std::vector<Eigen::Vector3f>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!(a[i].array() == b[i].array() || (a[i].array().isNaN() && b[i].array().isNaN())).all()) return false;
  return true;
}

// The shipped camera (config/plant.yaml: every artefact, the tool arm and tip in view), cast by 1, 2 and 3 threads
// over several frames and poses: the same frames, bit for bit (a pixel's noise does not depend on its thread).
TEST_F(TofOnWhiteboard, FramesAreTheSameForAnyThreadCount) {
  TofRaycasterParams p = loadPlantParams(sourcePath("config/plant.yaml")).tof;
  ASSERT_TRUE(p.see_own_body && p.flying_pixel_depth_jump_m > 0.0 && p.outlier_fraction > 0.0);
  std::vector<std::unique_ptr<TofRaycaster>> cameras;
  for (const int threads : {1, 2, 3}) {
    p.cast_threads = threads;
    cameras.push_back(std::make_unique<TofRaycaster>(p, 23));
  }
  for (const double distance : {0.9, 0.4, 1.5}) {
    castAt(distance, 0.3);  // yawed: the board's edge and the floor in view
    Vector3 p_WC;
    Matrix3 R_WC;
    sim_.tofPose_W(p_WC, R_WC);
    for (auto& c : cameras) c->cast(sim_.model(), sim_.data(), sim_.vehicleBodyId(), p_WC, R_WC);
    EXPECT_TRUE(sameFrame(cameras[0]->points(), cameras[1]->points())) << distance;
    EXPECT_TRUE(sameFrame(cameras[0]->points(), cameras[2]->points())) << distance;
  }
  EXPECT_EQ(cameras[2]->frames(), 3u);
}

// The range noise is N(0, sigma) in its tails too (the ziggurat's layers and its tail beyond 3.44): the fraction
// of errors beyond 1, 2, 3 and 3.5 sigma against erfc(k / sqrt 2), within 5 binomial standard deviations, over
// 6 frames of a plane 1 m ahead (about 230 000 draws).
TEST(TofRaycaster, RangeNoiseIsNormalInItsTails) {
  const MjWorld world("<geom type=\"plane\" pos=\"0 0 1\" zaxis=\"0 0 -1\" size=\"20 20 0.1\"/>");
  TofRaycasterParams p;
  p.depth_noise_rel = 0.01;
  TofRaycaster camera(p, 31);
  const double ks[] = {1.0, 2.0, 3.0, 3.5};
  long beyond[4] = {0, 0, 0, 0}, n = 0, positive = 0;
  for (int frame = 0; frame < 6; ++frame) {
    ASSERT_EQ(world.cast(camera), kW * kH);  // every pixel returns: none is left out of the counts
    for (const Eigen::Vector3f& point : camera.points()) {
      const double z = (point.z() - 1.0) / 0.01;  // the normal draw: z and range scale alike along a ray
      ++n;
      positive += z > 0.0 ? 1 : 0;
      for (int k = 0; k < 4; ++k) beyond[k] += std::abs(z) > ks[k] ? 1 : 0;
    }
  }
  EXPECT_NEAR(positive, 0.5 * n, 5.0 * std::sqrt(0.25 * n));
  for (int k = 0; k < 4; ++k) {
    const double q = std::erfc(ks[k] / std::sqrt(2.0));  // P(|N(0, 1)| > k)
    EXPECT_NEAR(beyond[k], q * n, 5.0 * std::sqrt(n * q * (1.0 - q))) << "beyond " << ks[k] << " sigma";
  }
}

// The camera thread's frame is the scene at the camera's instant, the plant's qpos: the frame a synchronous cast
// gives on an mjData whose kinematics were computed from that qpos, in every scene; after a physics step the plant's
// own geom poses are a step older (MuJoCo's kinematics come before its integration).
TEST(TofCameraThread, TheFrameShowsTheSceneAtTheInstantOfTheCameraPose) {
  const VehicleModel vehicle = loadVehicleModel(sourcePath("config/vehicle.yaml"));
  const TofRaycasterParams p = loadPlantParams(sourcePath("config/plant.yaml")).tof;
  for (const char* scene : {"whiteboard", "ceiling_vault", "concrete_block", "force_wall", "free_flight"}) {
    const Scene spec = loadScene(sourcePath(std::string("config/scenes/") + scene + ".yaml"));
    PlantSim sim(vehicle, PlantParams(), spec);
    ActuatorState idle;  // falling: a moving vehicle
    idle.rotor_speed_rad_s.setConstant(vehicle.rotor_speed_min_rad_s);
    sim.reset(spec.start_position_W_m, spec.start_yaw_rad, idle);
    sim.step(0.1);
    std::unique_ptr<mjData, void (*)(mjData*)> now(mj_makeData(sim.model()), mj_deleteData);
    std::copy(sim.data()->qpos, sim.data()->qpos + sim.model()->nq, now->qpos);
    mj_forward(sim.model(), now.get());
    const Eigen::Map<const Vector3> body_now(now->xpos + 3 * sim.vehicleBodyId());
    const Eigen::Map<const Vector3> body_plant(sim.data()->xpos + 3 * sim.vehicleBodyId());
    EXPECT_GT((body_now - body_plant).norm(), 1e-6) << scene << ": the plant's kinematics are a step old";
    Vector3 p_WC;
    Matrix3 R_WC;
    sim.tofPose_W(p_WC, R_WC);
    TofRaycaster reference(p, 3);
    TofCameraThread camera(p, 3, sim.model());
    const int returns = reference.cast(sim.model(), now.get(), sim.vehicleBodyId(), p_WC, R_WC);
    camera.expose(sim.data(), sim.vehicleBodyId(), p_WC, R_WC, sim.time());
    EXPECT_TRUE(sameFrame(camera.collect().points(), reference.points())) << scene;
    EXPECT_GT(returns, 0) << scene;
  }
}

// The tool arm and tip are cast once in the camera frame and again only when their pose there changes: a camera that
// cast from another mounting first gives the frame of a fresh one (noise-free, so the frame count does not matter).
TEST_F(TofOnWhiteboard, TheOwnBodyIsCastAgainWhenItMovesInTheCameraFrame) {
  TofRaycasterParams p = idealCamera();
  p.see_own_body = true;
  TofRaycaster moved(p, 1), fresh(p, 1);
  castAt(1.0);
  Vector3 p_WC;
  Matrix3 R_WC;
  sim_.tofPose_W(p_WC, R_WC);
  const Matrix3 tilted = R_WC * Eigen::AngleAxisd(0.2, Vector3::UnitY()).toRotationMatrix();
  moved.cast(sim_.model(), sim_.data(), sim_.vehicleBodyId(), p_WC + Vector3(0.0, 0.03, 0.0), tilted);
  const std::vector<Eigen::Vector3f> elsewhere = moved.points();
  moved.cast(sim_.model(), sim_.data(), sim_.vehicleBodyId(), p_WC, R_WC);
  fresh.cast(sim_.model(), sim_.data(), sim_.vehicleBodyId(), p_WC, R_WC);
  EXPECT_TRUE(sameFrame(moved.points(), fresh.points()));  // the cache check
  EXPECT_FALSE(sameFrame(elsewhere, fresh.points()));      // (the first frame was another one)
}

// The plant's camera with its latency: a frame exposed at t shows the scene at t, whatever the plant did while it
// was cast, and is the frame a synchronous cast at t gives (same seed, same frames before it).
TEST(TofCameraThread, AFrameShowsTheSceneAtItsExposure) {
  const VehicleModel vehicle = loadVehicleModel(sourcePath("config/vehicle.yaml"));
  const TofRaycasterParams p = loadPlantParams(sourcePath("config/plant.yaml")).tof;
  PlantSim sim(vehicle, PlantParams(), loadScene(sourcePath("config/scenes/whiteboard.yaml")));
  sim.reset(Vector3(0.0, 0.0, 1.2), 0.0, nominalHoverCommand(vehicle));
  TofCameraThread camera(p, 41, sim.model());
  TofRaycaster reference(p, 41);
  EXPECT_FALSE(camera.inFlight());
  EXPECT_THROW(camera.collect(), std::logic_error);
  for (int frame = 0; frame < 3; ++frame) {
    sim.reset(Vector3(0.2 * frame, 0.1 * frame, 1.2), 0.3 * frame, nominalHoverCommand(vehicle));  // mj_forward
    Vector3 p_WC;
    Matrix3 R_WC;
    sim.tofPose_W(p_WC, R_WC);
    reference.cast(sim.model(), sim.data(), sim.vehicleBodyId(), p_WC, R_WC);
    camera.expose(sim.data(), sim.vehicleBodyId(), p_WC, R_WC, sim.time());
    EXPECT_TRUE(camera.inFlight());
    EXPECT_NEAR(camera.dueAt_s() - camera.exposedAt_s(), p.latency_s, 1e-12);
    EXPECT_THROW(camera.expose(sim.data(), sim.vehicleBodyId(), p_WC, R_WC, sim.time()), std::logic_error);
    sim.reset(Vector3(-0.5, 0.4, 1.0), 1.0, nominalHoverCommand(vehicle));  // the plant moves on meanwhile
    sim.step(0.02);
    const TofRaycaster& got = camera.collect();
    EXPECT_FALSE(camera.inFlight());
    EXPECT_TRUE(sameFrame(got.points(), reference.points())) << "frame " << frame;
  }
  EXPECT_EQ(camera.framesCollected(), 3u);
}

}  // namespace
}  // namespace omav_inspection

namespace omav_inspection {
namespace {

// Draws of the ToF noise, by hand against the normal distribution function: chi-square over 40 bins of 0.2 on
// [-4, 4] and the two tails beyond, below its 1e-4 quantile for 41 degrees of freedom (79.9), both as the camera
// uses the streams (one normal from each of many pixels' streams) and as one long stream; mean and variance too.
TEST(PixelNoise, TheZigguratIsTheNormalDistribution) {
  const auto cdf = [](double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); };
  constexpr int kBins = 42;  // (-inf, -4), 40 of 0.2, [4, inf)
  const auto bin = [](double x) { return x < -4.0 ? 0 : x >= 4.0 ? kBins - 1 : 1 + static_cast<int>((x + 4.0) / 0.2); };
  std::vector<double> expected(kBins);
  for (int b = 0; b < kBins; ++b) {
    const double lo = b == 0 ? -INFINITY : -4.0 + 0.2 * (b - 1), hi = b == kBins - 1 ? INFINITY : -4.0 + 0.2 * b;
    expected[static_cast<std::size_t>(b)] = cdf(hi) - cdf(lo);
  }
  const long n = 4000000;
  for (const bool per_pixel : {true, false}) {
    std::vector<long> count(kBins, 0);
    double sum = 0.0, squares = 0.0;
    PixelStream one{12345};
    for (long i = 0; i < n; ++i) {
      PixelStream pixel{0xABCDEFull + static_cast<std::uint64_t>(i) * 0xD1B54A32D192ED03ull};
      const double x = per_pixel ? pixel.normal() : one.normal();
      ++count[static_cast<std::size_t>(bin(x))];
      sum += x, squares += x * x;
    }
    double chi2 = 0.0;
    for (int b = 0; b < kBins; ++b) {
      const double e = expected[static_cast<std::size_t>(b)] * static_cast<double>(n);
      chi2 += (count[static_cast<std::size_t>(b)] - e) * (count[static_cast<std::size_t>(b)] - e) / e;
    }
    EXPECT_LT(chi2, 79.9) << (per_pixel ? "per pixel" : "one stream");
    EXPECT_NEAR(sum / n, 0.0, 5.0 / std::sqrt(static_cast<double>(n)));
    EXPECT_NEAR(squares / n, 1.0, 5.0 * std::sqrt(2.0 / static_cast<double>(n)));
    std::printf("[noise] %s: chi2 %.1f (41 dof), mean %.5f, variance %.5f\n", per_pixel ? "per pixel" : "one stream",
                chi2, sum / n, squares / n);
  }
}

}  // namespace
}  // namespace omav_inspection

namespace omav_inspection {
namespace {

// Pixel by pixel against MuJoCo's own caster: each pixel's range is mj_ray's (the vehicle excluded), and with the
// grazing limit a pixel returns iff mj_ray hits and |cos| from geomSurfaceNormal_W at mj_ray's hit is >= the limit
// (rays within 1e-9 of the grazing limit are not judged; silhouettes are, to 1e-5 m). `what` names the case.
void expectMjRaysFrame(const mjModel* m, const mjData* d, int body, const Vector3& p_WC, const Matrix3& R_WC,
                       const std::string& what) {
  for (const double min_cos : {0.0, 0.1}) {
    TofRaycasterParams p = idealCamera();
    p.range_min_m = 0.0;
    p.range_max_m = 1e4;  // the ground plane is hit kilometres away near the horizon
    p.grazing_min_cos = min_cos;
    TofRaycaster camera(p, 1);
    camera.cast(m, d, body, p_WC, R_WC);
    int hits = 0, mismatches = 0;
    for (int v = 0; v < kH; ++v) {
      for (int u = 0; u < kW; ++u) {
        const Vector3 dir_W = R_WC * camera.ray_C(u, v);
        int geom = -1;
        double expected = mj_ray(m, d, p_WC.data(), dir_W.data(), nullptr, 1, body, &geom);
        if (expected > 1e4 * (1.0 - 1e-9)) continue;  // at the gate
        if (expected >= 0.0 && min_cos > 0.0) {
          const Vector3 n_W = geomSurfaceNormal_W(m, d, geom, p_WC + expected * dir_W);
          const double c = std::abs(n_W.dot(dir_W));
          if (std::abs(c - min_cos) < 1e-9) continue;
          if (!n_W.isZero() && c < min_cos) expected = -1.0;
        }
        const double got = rangeOf(camera.points()[static_cast<std::size_t>(v * kW + u)]);
        const bool agree = expected < 0.0 ? std::isnan(got) : std::abs(got - expected) < 1e-5 * (1.0 + expected);
        if (!agree && ++mismatches <= 5)
          ADD_FAILURE() << what << ", min_cos " << min_cos << ", pixel " << u << ", " << v << ": mj_ray " << expected
                        << ", cast " << got;
        hits += expected >= 0.0 ? 1 : 0;
      }
    }
    EXPECT_EQ(mismatches, 0) << what << ", min_cos " << min_cos;
    EXPECT_GT(hits, 100) << what << ": the case must see something";
  }
}

// Every primitive type, a finite plane, a plane seen from behind, an invisible box, rotated geoms.
TEST(TofRaycaster, TheSceneIsCastAsMjRayCastsIt) {
  const MjWorld world(
      "<geom type=\"plane\" pos=\"0.3 0 3\" zaxis=\"0.2 0 -1\" size=\"1 0.8 0.1\"/>"
      "<geom type=\"plane\" pos=\"0 0 2.5\" zaxis=\"0 0 1\" size=\"5 5 0.1\"/>"     // from behind: not seen
      "<geom type=\"box\" pos=\"0 0 0.8\" size=\"0.1 0.1 0.1\" rgba=\"1 1 1 0\"/>"  // invisible: not seen
      "<geom type=\"box\" pos=\"-0.5 -0.3 2\" euler=\"20 35 10\" size=\"0.3 0.2 0.25\"/>"
      "<geom type=\"sphere\" pos=\"0.5 0.3 1.8\" size=\"0.2\"/>"
      "<geom type=\"capsule\" pos=\"0 0.5 2.2\" euler=\"0 80 0\" size=\"0.08 0.4\"/>"
      "<geom type=\"cylinder\" pos=\"0.6 -0.4 2.4\" euler=\"30 0 60\" size=\"0.15 0.2\"/>"
      "<geom type=\"ellipsoid\" pos=\"-0.6 0.5 2.6\" size=\"0.3 0.15 0.2\"/>");
  for (const double yaw : {0.0, 0.15, -0.2}) {
    const Matrix3 R_WC = Eigen::AngleAxisd(yaw, Vector3::UnitY()).toRotationMatrix();
    expectMjRaysFrame(world.model(), world.data(), -1, Vector3(0.0, 0.05 * yaw, 0.0), R_WC,
                      "primitives, yaw " + std::to_string(yaw));
  }
  // a mesh in the scene: the frame goes to mj_ray (and a plane's or box's grazing to geomSurfaceNormal_W)
  const MjWorld mesh(
      "<geom type=\"mesh\" mesh=\"wedge\" pos=\"0.3 0.1 1.5\" euler=\"10 -20 30\"/>"
      "<geom type=\"box\" pos=\"-0.5 -0.3 2\" euler=\"20 35 10\" size=\"0.3 0.2 0.25\"/>"
      "<geom type=\"plane\" pos=\"0 0 3\" zaxis=\"0.3 0.1 -1\" size=\"0 0 0.1\"/>",
      "<mesh name=\"wedge\" vertex=\"-0.3 -0.3 0  0.3 -0.3 0  0 0.3 0  0 0 0.3\"/>");
  expectMjRaysFrame(mesh.model(), mesh.data(), -1, Vector3::Zero(), Matrix3::Identity(), "a mesh in the scene");
  // the camera inside a box: every ray leaves it through a face
  const MjWorld inside("<geom type=\"box\" pos=\"0.1 -0.05 0.2\" euler=\"10 20 30\" size=\"0.5 0.6 0.7\"/>");
  expectMjRaysFrame(inside.model(), inside.data(), -1, Vector3::Zero(), Matrix3::Identity(), "inside a box");
}

// The plant's scenes from poses of their own, the vehicle excluded.
TEST(TofRaycaster, ThePlantsScenesAreCastAsMjRayCastsThem) {
  const VehicleModel vehicle = loadVehicleModel(sourcePath("config/vehicle.yaml"));
  for (const char* scene : {"whiteboard", "ceiling_vault", "concrete_block", "force_wall", "free_flight"}) {
    const Scene spec = loadScene(sourcePath(std::string("config/scenes/") + scene + ".yaml"));
    PlantSim sim(vehicle, PlantParams(), spec);
    for (const double yaw : {0.0, 1.3, 3.0}) {
      sim.reset(spec.start_position_W_m + Vector3(0.1, -0.2, 0.1), spec.start_yaw_rad + yaw,
                nominalHoverCommand(vehicle));
      Vector3 p_WC;
      Matrix3 R_WC;
      sim.tofPose_W(p_WC, R_WC);
      const Matrix3 tilted = R_WC * Eigen::AngleAxisd(0.3 * yaw, Vector3::UnitX()).toRotationMatrix();
      if (spec.name == "free_flight" && yaw > 0.0) continue;  // nothing but the ground, once is enough
      expectMjRaysFrame(sim.model(), sim.data(), sim.vehicleBodyId(), p_WC, tilted,
                        std::string(scene) + ", yaw +" + std::to_string(yaw));
    }
  }
}

}  // namespace
}  // namespace omav_inspection
