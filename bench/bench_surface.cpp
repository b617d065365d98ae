// SPDX-License-Identifier: BSD-3-Clause
// The ToF surface estimate (Section IV-D) against what a user would write instead: PCL's RANSAC plane
// (SACSegmentation, SACMODEL_PLANE, SAC_RANSAC, p = 0.99 with PCL's adaptive iteration count, threshold 3 sigma of
// the range noise, coefficients optimised on the inliers) on the same selected points, then the same contact point.
// Frames: the plant's camera (config/plant.yaml: 1 % range noise, mixed pixels, grazing, the tool in view) on a wall
// at 30 deg. Args: {outliers [%], distance ahead of the tip [cm], fresh}: both start from the full 224 x 171 cloud;
// fresh = 1: a new copy of one of 16 frames per iteration (untimed: the cloud and nothing else in the cache, as after
// the driver or fromROSMsg wrote it), fresh = 0: the same frame again (everything hot). The counter normal_error_deg
// is the mean over the 16 frames against the wall's true normal (max: normal_error_max_deg). BM_SurfaceSelect is the
// selection both share.
#include <benchmark/benchmark.h>
#include <pcl/ModelCoefficients.h>
#include <pcl/PointIndices.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "omav_inspection/perception/surface_estimator.h"
#include "omav_inspection/sim/plant_sim.h"
#include "omav_inspection/sim/tof_raycaster.h"

namespace omav_inspection {
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;
constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr int kFrames = 16;              // noise realisations, cycled through
constexpr double kObliquity_deg = 30.0;  // wall normal tilted from -z_t toward +x_t

std::string path(const std::string& relative) { return std::string(OMAV_SOURCE_DIR) + "/" + relative; }

double angleDeg(const Vector3& a, const Vector3& b) { return std::atan2(a.cross(b).norm(), a.dot(b)) / kDeg; }

struct Frames {
  std::vector<Cloud> clouds;
  TofCameraModel camera;
  Vector3 normal_T = Vector3::Zero();  // true, toward the camera
  double distance_m = 0.0;             // true, tip to the wall along z_t
  double range_noise_m = 0.0;          // 1 sigma at the wall's range
};

// kFrames casts of the plant's camera at a level vehicle facing a wall through (2, 0, 2) m.
Frames makeFrames(int outlier_percent, int distance_cm) {
  const VehicleModel v = loadVehicleModel(path("config/vehicle.yaml"));
  TofRaycasterParams tof = loadPlantParams(path("config/plant.yaml")).tof;
  tof.outlier_fraction = 0.01 * outlier_percent;
  Frames f;
  f.distance_m = 0.01 * distance_cm;
  const Matrix3 R_WT = v.R_BT();  // level, yaw 0
  f.normal_T = Vector3(-std::sin(kObliquity_deg * kDeg), 0.0, -std::cos(kObliquity_deg * kDeg));
  const Vector3 n_W = R_WT * f.normal_T, u_W = R_WT.col(1), X_W(2.0, 0.0, 2.0);
  SceneSurface wall;
  wall.name = "wall";
  wall.size_m = Vector3(0.05, 3.0, 3.0);
  wall.position_W_m = X_W - 0.05 * n_W;
  Matrix3 R_WS;
  R_WS << -n_W, u_W, (-n_W).cross(u_W);
  const Vector3 ypr = R_WS.eulerAngles(2, 1, 0);
  wall.rpy_rad = Vector3(ypr.z(), ypr.y(), ypr.x());
  Scene scene;
  scene.name = "bench_surface";
  scene.ground = false;
  scene.surfaces = {wall};
  PlantSim sim(v, PlantParams(), scene);
  sim.reset(X_W - f.distance_m * R_WT.col(2) - v.toolTip_B(), 0.0, nominalHoverCommand(v));
  Vector3 p_WC;
  Matrix3 R_WC;
  sim.tofPose_W(p_WC, R_WC);
  TofRaycaster camera(tof, 1000 + outlier_percent);
  for (int k = 0; k < kFrames; ++k) {
    camera.cast(sim.model(), sim.data(), sim.vehicleBodyId(), p_WC, R_WC);
    Cloud c;
    c.resize(camera.points().size());
    c.width = static_cast<std::uint32_t>(tof.width_px);
    c.height = static_cast<std::uint32_t>(tof.height_px);
    c.is_dense = false;
    for (std::size_t i = 0; i < c.size(); ++i) c[i].getVector3fMap() = camera.points()[i];
    f.clouds.push_back(std::move(c));
  }
  f.camera.tool_tip_C_m = v.R_BT().transpose() * (v.toolTip_B() - v.tofPosition_B());
  f.camera.tool_tip_radius_m = v.tool_tip_radius_m;
  f.range_noise_m = tof.depth_noise_rel * (f.camera.tool_tip_C_m.z() + f.distance_m);
  return f;
}

const Frames& frames(int outlier_percent, int distance_cm) {
  static std::map<std::pair<int, int>, Frames> cache;
  const auto key = std::make_pair(outlier_percent, distance_cm);
  auto it = cache.find(key);
  if (it == cache.end()) it = cache.emplace(key, makeFrames(outlier_percent, distance_cm)).first;
  return it->second;
}

// Runs fit(cloud) per iteration on a fresh copy of the next frame (state.range(2) = 1) or on the first frame.
template <typename Fit>
void timeOnFrames(benchmark::State& state, const Frames& f, Fit&& fit) {
  const bool fresh = state.range(2) != 0;
  Cloud live = f.clouds[0];
  std::size_t k = 0;
  for (auto _ : state) {
    if (fresh) {
      state.PauseTiming();
      live = f.clouds[k++ % f.clouds.size()];
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(fit(live));
  }
}

const std::vector<std::vector<int64_t>> kArgs = {{0, 10, 30}, {30, 100, 300}, {0, 1}};

void BM_SurfaceSelect(benchmark::State& state) {
  const Frames& f = frames(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  SurfaceEstimator selector(SurfaceEstimatorParams(), f.camera);
  Cloud candidates_T;
  timeOnFrames(state, f, [&](const Cloud& c) { return selector.select(c, candidates_T); });
  state.counters["points"] = static_cast<double>(candidates_T.size());
}
BENCHMARK(BM_SurfaceSelect)
    ->ArgsProduct(kArgs)
    ->ArgNames({"outliers_pct", "distance_cm", "fresh"})
    ->Unit(benchmark::kMicrosecond);

void BM_SurfaceEstimate(benchmark::State& state) {
  const Frames& f = frames(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  SurfaceEstimator estimator(SurfaceEstimatorParams(), f.camera);
  double error_sum = 0.0, error_max = 0.0, points = 0.0;
  int valid = 0;
  for (const Cloud& c : f.clouds) {  // accuracy, untimed
    const SurfaceFit e = estimator.estimate(c);
    error_sum += angleDeg(e.normal_T, f.normal_T);
    error_max = std::max(error_max, angleDeg(e.normal_T, f.normal_T));
    points += e.points;
    valid += e.valid ? 1 : 0;
  }
  timeOnFrames(state, f, [&](const Cloud& c) { return estimator.estimate(c).distance_m; });
  state.counters["normal_error_deg"] = error_sum / kFrames;
  state.counters["normal_error_max_deg"] = error_max;
  state.counters["points"] = points / kFrames;
  state.counters["valid"] = static_cast<double>(valid) / kFrames;
}
BENCHMARK(BM_SurfaceEstimate)
    ->ArgsProduct(kArgs)
    ->ArgNames({"outliers_pct", "distance_cm", "fresh"})
    ->Unit(benchmark::kMicrosecond);

// The user's version: the same selection (SurfaceEstimator::select: window, radius, depth band, tool mask), RANSAC,
// the contact point where the z_t axis meets the plane n . p + w = 0 of the tool frame: (0, 0, -w / n_z).
struct RansacResult {
  Vector3 normal_T = Vector3::Zero();
  double distance_m = 0.0;
  int inliers = 0;
};

RansacResult ransacEstimate(SurfaceEstimator& selector, pcl::SACSegmentation<pcl::PointXYZ>& seg, const Cloud& cloud,
                            const Cloud::Ptr& selection_T, pcl::PointIndices& inliers, pcl::ModelCoefficients& plane) {
  RansacResult r;
  if (selector.select(cloud, *selection_T) <= 0.0 || selection_T->size() < 3) return r;
  seg.setInputCloud(selection_T);
  seg.segment(inliers, plane);
  if (plane.values.size() != 4) return r;
  Vector3 n(plane.values[0], plane.values[1], plane.values[2]);
  double w = plane.values[3];
  if (n.z() > 0.0) n = -n, w = -w;
  r.normal_T = n.normalized();
  r.distance_m = -w / n.z();
  r.inliers = static_cast<int>(inliers.indices.size());
  return r;
}

void BM_SurfaceRansacBaseline(benchmark::State& state) {
  const Frames& f = frames(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  SurfaceEstimator selector(SurfaceEstimatorParams(), f.camera);
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setOptimizeCoefficients(true);
  seg.setModelType(pcl::SACMODEL_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setProbability(0.99);
  seg.setMaxIterations(100000);  // PCL's adaptive count decides, not this cap (its default is 50)
  seg.setDistanceThreshold(3.0 * f.range_noise_m);
  const Cloud::Ptr selection_T(new Cloud);
  pcl::PointIndices inliers;
  pcl::ModelCoefficients plane;
  double error_sum = 0.0, error_max = 0.0, points = 0.0;
  for (const Cloud& c : f.clouds) {  // accuracy, untimed
    const RansacResult r = ransacEstimate(selector, seg, c, selection_T, inliers, plane);
    error_sum += angleDeg(r.normal_T, f.normal_T);
    error_max = std::max(error_max, angleDeg(r.normal_T, f.normal_T));
    points += static_cast<double>(selection_T->size());
  }
  timeOnFrames(state, f, [&](const Cloud& c) {
    return ransacEstimate(selector, seg, c, selection_T, inliers, plane).distance_m;
  });
  state.counters["normal_error_deg"] = error_sum / kFrames;
  state.counters["normal_error_max_deg"] = error_max;
  state.counters["points"] = points / kFrames;
}
BENCHMARK(BM_SurfaceRansacBaseline)
    ->ArgsProduct(kArgs)
    ->ArgNames({"outliers_pct", "distance_cm", "fresh"})
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace omav_inspection

BENCHMARK_MAIN();
