// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/perception/surface_estimator.h"

#include <Eigen/Cholesky>
#include <pcl/common/centroid.h>
#include <pcl/common/eigen.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "omav_inspection/common/refusals.h"

namespace omav_inspection {
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr int kMinProbePoints = 5;          // on the axis: fewer, and there is no surface to estimate
constexpr double kProbeBin_m = 0.01;        // [m] probe histogram
constexpr double kProbeSpan_m = 8.0;        // [m] longest axis the histogram covers
constexpr int kProbeWindow = 5;             // [bins] the surface's peak (noise: 3.4 cm at 3 m ahead)
constexpr double kProbeBehind_m = 0.05;     // [m] the probe looks this far behind the tip (oblique contact)
constexpr double kProbeDenseDepth_m = 1.2;  // [m] beyond, the probe reads every pixel; nearer, every second one
constexpr int kCoarseStride = 3;            // [px] of the first candidates
constexpr int kMinCoarsePoints = 12;
constexpr double kFirstPlaneTilt = 0.05;  // [rad] assumed error of the first plane (slab: tilt x radius)
constexpr int kCellsPerSide = 4;          // the first plane: medians of 4 x 4 cells
constexpr int kCells = kCellsPerSide * kCellsPerSide;
constexpr int kMinCellPoints = 3;
constexpr int kSectors = 8;                      // edge test
constexpr int kCoverageStride = 2;               // [px] the edge test reads every second pixel
constexpr int kMinSectorPixels = 6;              // a sector with fewer expected pixels says nothing
constexpr int kRimBins = 16;                     // edge test on the rim: 22.5 deg bins of the ring [0.7 r, r]
constexpr double kRimInner = 0.7;                // [-] x radius: inner edge of the rim ring (every pixel read there)
constexpr int kMinRimPixels = 12;                // a rim bin with fewer expected pixels says nothing
constexpr int kMinStepPoints = 10;               // a sector with fewer inliers is left out of the step test
constexpr double kSectorMeanTolerance_m = 5e-4;  // [m] systematic sector mean a true surface may keep (model)
constexpr double kCurvedMeanTolerance = 0.02;    // [-] x curvature x extent^2: what a curved one keeps beyond it
constexpr std::size_t kMadSamples = 128;         // the robust sigma from 128 to 255 residuals
constexpr double kMadToSigma = 1.4826;           // median absolute deviation of a normal distribution -> sigma
constexpr double kMinResidualScale_m = 5e-4;     // [m] floor of the robust sigma (noise-free clouds)
constexpr double kDegenerateSpread = 0.15;       // sqrt(middle eigenvalue) below this x radius: a line, no plane
constexpr double kThickRatio = 4.0;              // middle / smallest eigenvalue below this: a blob, no plane
constexpr int kWindowMarginPx = 1;
constexpr int kRimSamples = 16;           // slabWindow: points on the cylinder's rim
constexpr double kMaxToolRadius_m = 0.1;  // [m] bound of the tool's radii and the clearance (validate)

// Octant 0..7 of (x, y), counter-clockwise from +x, by sign and magnitude only.
int sectorOf(double x, double y) {
  int s = 0;
  if (y < 0.0) x = -x, y = -y, s = 4;             // rotate by 180 deg into the upper half
  if (x <= 0.0) std::swap(x, y), y = -y, s += 2;  // rotate by -90 deg into the first quadrant
  return y > x ? s + 1 : s;
}

// Bin 0..15 of (x, y), 22.5 deg wide, counter-clockwise from +x.
int rimBinOf(double x, double y) {
  constexpr double kTan22_5 = 0.41421356237309503;
  int s = 0;
  if (y < 0.0) x = -x, y = -y, s = 8;
  if (x <= 0.0) std::swap(x, y), y = -y, s += 4;
  if (y < x) return s + (y < kTan22_5 * x ? 0 : 1);
  return s + (x < kTan22_5 * y ? 3 : 2);
}

// Distance of the ray from the camera along unit d to the tip sphere centre t, and to the arm: the z_t axis from
// the camera plane to the tip (the arm starts at O_b, behind the camera).
void toolDistances(const Vector3& d, const Vector3& t, double& tip_m, double& arm_m) {
  const double along = std::max(0.0, t.dot(d));
  tip_m = (t - along * d).norm();
  const double dxy2 = d.x() * d.x() + d.y() * d.y();
  double s = dxy2 > 0.0 ? (d.x() * t.x() + d.y() * t.y()) / dxy2 : 0.0;
  s = std::clamp(s, 0.0, t.z() / d.z());  // ray points whose depth lies along the arm
  arm_m = std::hypot(s * d.x() - t.x(), s * d.y() - t.y());
}

// The median of the first n values (reordered).
float medianOf(std::vector<float>& values, std::size_t n) {
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(n / 2),
                   values.begin() + static_cast<std::ptrdiff_t>(n));
  return values[n / 2];
}

}  // namespace

void TofCameraModel::validate() const {
  Refusals r("tof camera model");
  if (width_px < 2 || width_px > 4096) r.refuse("camera.width_px", width_px, "must be in [2, 4096]");
  if (height_px < 2 || height_px > 4096) r.refuse("camera.height_px", height_px, "must be in [2, 4096]");
  if (!(fov_x_deg > 1.0 && fov_x_deg < 170.0)) r.refuse("camera.fov_x_deg", fov_x_deg, "must be in (1, 170)");
  if (!(fov_y_deg > 1.0 && fov_y_deg < 170.0)) r.refuse("camera.fov_y_deg", fov_y_deg, "must be in (1, 170)");
  r.nonNegative("camera.range_min_m", range_min_m);
  if (!(range_max_m > range_min_m && std::isfinite(range_max_m)))
    r.refuse("camera.range_max_m", range_max_m, "must be finite and > range_min_m");
  for (int k = 0; k < 3; ++k) r.finite("camera.tool_tip_C_m[" + std::to_string(k) + "]", tool_tip_C_m[k]);
  if (!(tool_tip_C_m.z() > 0.0)) r.refuse("camera.tool_tip_C_m[2]", tool_tip_C_m.z(), "the tip must be in front");
  if (!(tool_tip_C_m.norm() < range_max_m))  // NaN fails
    r.refuse("camera.tool_tip_C_m", tool_tip_C_m.norm(),
             "the tip's range [m] must be < camera.range_max_m = " + std::to_string(range_max_m));
  if (!(tool_tip_radius_m >= 0.0 && tool_tip_radius_m <= kMaxToolRadius_m))
    r.refuse("camera.tool_tip_radius_m", tool_tip_radius_m, "must be in [0, 0.1] m");
  if (!(tool_arm_radius_m >= 0.0 && tool_arm_radius_m <= kMaxToolRadius_m))
    r.refuse("camera.tool_arm_radius_m", tool_arm_radius_m, "must be in [0, 0.1] m");
  r.throwIfAny();
}

void SurfaceEstimatorParams::validate() const {
  Refusals r("surface estimator");
  r.positive("surface.min_radius_m", min_radius_m);
  r.nonNegative("surface.radius_per_range", radius_per_range);
  if (!(max_radius_m >= min_radius_m && std::isfinite(max_radius_m)))
    r.refuse("surface.max_radius_m", max_radius_m, "must be finite and >= min_radius_m");
  if (!(tip_clearance_m >= 0.0 && tip_clearance_m <= kMaxToolRadius_m))
    r.refuse("surface.tip_clearance_m", tip_clearance_m, "must be in [0, 0.1] m");
  r.positive("surface.max_range_m", max_range_m);
  if (min_points < 3) r.refuse("surface.min_points", min_points, "must be >= 3");
  r.nonNegative("surface.max_residual_rms_m", max_residual_rms_m);
  if (!(range_noise_rel >= 0.0 && range_noise_rel < 0.5))
    r.refuse("surface.range_noise_rel", range_noise_rel, "must be in [0, 0.5)");
  if (!(max_obliquity_deg > 0.0 && max_obliquity_deg <= 85.0))
    r.refuse("surface.max_obliquity_deg", max_obliquity_deg, "must be in (0, 85]");
  if (!(trim_residual_sigma >= 1.0 && std::isfinite(trim_residual_sigma)))
    r.refuse("surface.trim_residual_sigma", trim_residual_sigma, "must be finite and >= 1");
  if (trim_iterations < 1 || trim_iterations > 20)
    r.refuse("surface.trim_iterations", trim_iterations, "must be in [1, 20]");
  if (!(max_curvature >= 0.1 && std::isfinite(max_curvature)))  // 0.02 would be the old surface variation
    r.refuse("surface.max_curvature", max_curvature, "must be finite and >= 0.1 [1/m] (1.0: radius of curvature 1 m)");
  r.nonNegative("surface.curvature_sigma", curvature_sigma);
  if (!(edge_sector_ratio >= 0.0 && edge_sector_ratio <= 1.0))
    r.refuse("surface.edge_sector_ratio", edge_sector_ratio, "must be in [0, 1]");
  if (!(min_inlier_fraction >= 0.0 && min_inlier_fraction <= 1.0))
    r.refuse("surface.min_inlier_fraction", min_inlier_fraction, "must be in [0, 1]");
  if (!(edge_rim_ratio >= 0.0 && edge_rim_ratio <= 1.0))
    r.refuse("surface.edge_rim_ratio", edge_rim_ratio, "must be in [0, 1]");
  if (!(edge_step_chi2 > 0.0 && std::isfinite(edge_step_chi2)))
    r.refuse("surface.edge_step_chi2", edge_step_chi2, "must be finite and > 0");
  r.throwIfAny();
}

const char* reasonName(SurfaceFit::Reason reason) {
  switch (reason) {
    case SurfaceFit::Reason::kOk:
      return "ok";
    case SurfaceFit::Reason::kInvalidInput:
      return "invalid_input";
    case SurfaceFit::Reason::kTooFewPoints:
      return "too_few_points";
    case SurfaceFit::Reason::kResidual:
      return "residual";
    case SurfaceFit::Reason::kOblique:
      return "oblique";
    case SurfaceFit::Reason::kEdge:
      return "edge";
    case SurfaceFit::Reason::kCurvature:
      return "curvature";
    case SurfaceFit::Reason::kOutOfRange:
      return "out_of_range";
  }
  return "unknown";
}

SurfaceEstimator::SurfaceEstimator(const SurfaceEstimatorParams& params, const TofCameraModel& camera)
    : params_(params), camera_(camera) {
  Refusals r("surface estimator");
  r.include([this] { params_.validate(); });
  r.include([this] { camera_.validate(); });
  r.throwIfAny();
  const int w = camera_.width_px, h = camera_.height_px;
  const double tx = std::tan(0.5 * camera_.fov_x_deg * kDeg), ty = std::tan(0.5 * camera_.fov_y_deg * kDeg);
  fx_ = 0.5 * w / tx, fy_ = 0.5 * h / ty, cx_ = 0.5 * (w - 1), cy_ = 0.5 * (h - 1);
  tan_max_obliquity_ = std::tan(params_.max_obliquity_deg * kDeg);
  tan_x_.resize(static_cast<std::size_t>(w));
  tan_y_.resize(static_cast<std::size_t>(h));
  for (int u = 0; u < w; ++u) tan_x_[static_cast<std::size_t>(u)] = (u - cx_) / fx_;
  for (int v = 0; v < h; ++v) tan_y_[static_cast<std::size_t>(v)] = (v - cy_) / fy_;
  // The tool's pixels: their ray passes within the tip sphere or the arm (plus the clearance).
  tool_mask_.assign(static_cast<std::size_t>(w * h), 0);
  const double tip_r = camera_.tool_tip_radius_m + params_.tip_clearance_m;
  const double arm_r = camera_.tool_arm_radius_m + params_.tip_clearance_m;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const Vector3 d =
          Vector3(tan_x_[static_cast<std::size_t>(u)], tan_y_[static_cast<std::size_t>(v)], 1.0).normalized();
      double tip_m = 0.0, arm_m = 0.0;
      toolDistances(d, camera_.tool_tip_C_m, tip_m, arm_m);
      tool_mask_[static_cast<std::size_t>(v * w + u)] = (tip_m < tip_r || arm_m < arm_r) ? 1 : 0;
    }
  }
  const std::size_t n = static_cast<std::size_t>(w * h);
  for (Cloud* c : {&coarse_T_, &candidates_T_, &selected_}) c->reserve(n);
  medians_T_.reserve(kCells);
  median_inliers_.reserve(kCells);
  for (auto& b : block_normals_) b.resize(kCells);
  inliers_.reserve(n);
  residuals_.resize(n);
  scratch_.resize(n);
  probe_hist_.resize(static_cast<std::size_t>(kProbeSpan_m / kProbeBin_m) + 1);
  cell_of_.resize(n);
  cell_order_.resize(n);
}

bool SurfaceEstimator::inputOk(const Cloud& cloud_C) const {
  return !cloud_C.empty() && static_cast<int>(cloud_C.width) == camera_.width_px &&
         static_cast<int>(cloud_C.height) == camera_.height_px &&
         cloud_C.size() == static_cast<std::size_t>(camera_.width_px * camera_.height_px);
}

// The pixels a point of the cylinder of radius_m about the z_t axis with a_lo <= a <= a_hi (a: along z_t from the
// tip) can lie on: x / z and y / z are extreme at the cylinder's nearest or farthest depth.
SurfaceEstimator::Window SurfaceEstimator::window(double radius_m, double a_lo_m, double a_hi_m) const {
  const Vector3& t = camera_.tool_tip_C_m;
  const double z_lo = std::max(t.z() + a_lo_m, 1e-3), z_hi = std::max(t.z() + a_hi_m, z_lo);
  const auto lo = [&](double c) { return std::min((c - radius_m) / z_lo, (c - radius_m) / z_hi); };
  const auto hi = [&](double c) { return std::max((c + radius_m) / z_lo, (c + radius_m) / z_hi); };
  const auto px = [](double value, int limit) {
    return static_cast<int>(std::clamp(value, -1.0, static_cast<double>(limit)));
  };
  Window w;
  w.u0 = std::max(0, px(std::floor(fx_ * lo(t.x()) + cx_), camera_.width_px) - kWindowMarginPx);
  w.u1 = std::min(camera_.width_px - 1, px(std::ceil(fx_ * hi(t.x()) + cx_), camera_.width_px) + kWindowMarginPx);
  w.v0 = std::max(0, px(std::floor(fy_ * lo(t.y()) + cy_), camera_.height_px) - kWindowMarginPx);
  w.v1 = std::min(camera_.height_px - 1, px(std::ceil(fy_ * hi(t.y()) + cy_), camera_.height_px) + kWindowMarginPx);
  return w;
}

// The pixels of the cylinder of radius_m about the axis between the planes plane +- slab_m (rim points projected;
// the polygon of kRimSamples circumscribes the circle). Whole image if a rim point is not in front of the camera.
SurfaceEstimator::Window SurfaceEstimator::slabWindow(const Plane& plane, double radius_m, double slab_m) const {
  const Vector3& t = camera_.tool_tip_C_m;
  const Vector3& n = plane.normal_T;
  const double rim = radius_m / std::cos(kPi / kRimSamples), offset = n.dot(plane.centroid_T);
  double u_lo = 1e9, u_hi = -1e9, v_lo = 1e9, v_hi = -1e9;
  for (int k = 0; k < kRimSamples; ++k) {
    const double x = rim * std::cos(2.0 * kPi * k / kRimSamples), y = rim * std::sin(2.0 * kPi * k / kRimSamples);
    for (const double side : {-1.0, 1.0}) {
      const double a = (offset + side * slab_m - n.x() * x - n.y() * y) / n.z(), z = t.z() + a;
      if (!(z > 1e-3)) return Window{0, camera_.width_px - 1, 0, camera_.height_px - 1};
      u_lo = std::min(u_lo, fx_ * (t.x() + x) / z + cx_), u_hi = std::max(u_hi, fx_ * (t.x() + x) / z + cx_);
      v_lo = std::min(v_lo, fy_ * (t.y() + y) / z + cy_), v_hi = std::max(v_hi, fy_ * (t.y() + y) / z + cy_);
    }
  }
  const auto px = [](double value, int limit) {
    return static_cast<int>(std::clamp(value, -1.0, static_cast<double>(limit)));
  };
  Window w;
  w.u0 = std::max(0, px(std::floor(u_lo), camera_.width_px) - kWindowMarginPx);
  w.u1 = std::min(camera_.width_px - 1, px(std::ceil(u_hi), camera_.width_px) + kWindowMarginPx);
  w.v0 = std::max(0, px(std::floor(v_lo), camera_.height_px) - kWindowMarginPx);
  w.v1 = std::min(camera_.height_px - 1, px(std::ceil(v_hi), camera_.height_px) + kWindowMarginPx);
  return w;
}

// Step 1: where along the axis the surface is. The points within min_radius_m of the axis go into a histogram of
// their distance ahead of the tip, each weighted by the area its pixel covers (~z^2, x 4 where only every second
// pixel is read): outliers spread along the rays then weigh the same per metre at any depth and cannot outnumber a
// distant surface, whose weight is in a few bins. d0: the weighted mean about the heaviest kProbeWindow bins.
int SurfaceEstimator::probeDepth(const Cloud& cloud_C, double& d0_m) {
  const Vector3& t = camera_.tool_tip_C_m;
  const double r = params_.min_radius_m, r2 = r * r, a_lo = -kProbeBehind_m;
  const double a_hi = std::min(camera_.range_max_m * (1.0 + 5.0 * params_.range_noise_rel) - t.z(),
                               a_lo + (probe_hist_.size() - 1) * kProbeBin_m);
  const Window w = window(r, a_lo, a_hi), dense = window(r, std::max(a_lo, kProbeDenseDepth_m - t.z()), a_hi);
  std::fill(probe_hist_.begin(), probe_hist_.end(), 0.0);
  const float tx = static_cast<float>(t.x()), ty = static_cast<float>(t.y()), tz = static_cast<float>(t.z());
  const float r2f = static_cast<float>(r2), lo = static_cast<float>(a_lo), hi = static_cast<float>(a_hi);
  int n = 0;
  const auto add = [&](int u, int v, double weight) {
    if (isTool(u, v)) return;
    const pcl::PointXYZ& p = cloud_C[static_cast<std::size_t>(v * camera_.width_px + u)];
    const float qx = p.x - tx, qy = p.y - ty, a = p.z - tz;
    if (!(qx * qx + qy * qy <= r2f && a >= lo && a <= hi)) return;  // NaN fails
    probe_hist_[static_cast<std::size_t>((a - lo) / static_cast<float>(kProbeBin_m))] += weight * p.z * p.z;
    ++n;
  };
  for (int v = w.v0 & ~1; v <= w.v1; v += 2)  // every second pixel outside the dense window, weight 4
    for (int u = w.u0 & ~1; u <= w.u1; u += 2)
      if (!(v >= dense.v0 && v <= dense.v1 && u >= dense.u0 && u <= dense.u1)) add(u, v, 4.0);
  for (int v = dense.v0; v <= dense.v1; ++v)
    for (int u = dense.u0; u <= dense.u1; ++u) add(u, v, 1.0);
  if (n < kMinProbePoints) return n;
  const int bins = static_cast<int>((a_hi - a_lo) / kProbeBin_m) + 1;
  double sum = 0.0, best = -1.0;
  int best_begin = 0;
  for (int b = 0; b < bins; ++b) {  // running sum of kProbeWindow bins
    sum += probe_hist_[static_cast<std::size_t>(b)];
    if (b >= kProbeWindow) sum -= probe_hist_[static_cast<std::size_t>(b - kProbeWindow)];
    if (sum > best) best = sum, best_begin = b + 1 - kProbeWindow;
  }
  double weight = 0.0, moment = 0.0;
  for (int b = std::max(0, best_begin - kProbeWindow); b < std::min(bins, best_begin + 2 * kProbeWindow); ++b) {
    weight += probe_hist_[static_cast<std::size_t>(b)];
    moment += probe_hist_[static_cast<std::size_t>(b)] * (b + 0.5);
  }
  d0_m = a_lo + (weight > 0.0 ? moment / weight : best_begin + 0.5 * kProbeWindow) * kProbeBin_m;
  return n;
}

double SurfaceEstimator::selectionRadius(double d0_m) const {
  return std::clamp(params_.min_radius_m + params_.radius_per_range * std::max(d0_m, 0.0), params_.min_radius_m,
                    params_.max_radius_m);
}

// Every stride-th pixel of w whose point lies in the cylinder of radius_m about the axis with a_lo <= a <= a_hi
// and, with a slab plane, within slab_m of it; not the tool's. Appended, tool frame.
void SurfaceEstimator::scanCandidates(const Cloud& cloud_C, const Window& w, int stride, double radius_m, double a_lo_m,
                                      double a_hi_m, const Plane* slab_plane, double slab_m, Cloud& out_T) const {
  const Eigen::Vector3f t = camera_.tool_tip_C_m.cast<float>();
  const float r2 = static_cast<float>(radius_m * radius_m), lo = static_cast<float>(a_lo_m);
  const float hi = static_cast<float>(a_hi_m);
  const Eigen::Vector3f n =
      slab_plane != nullptr ? Eigen::Vector3f(slab_plane->normal_T.cast<float>()) : Eigen::Vector3f::Zero();
  const float offset =
      slab_plane != nullptr ? static_cast<float>(slab_plane->normal_T.dot(slab_plane->centroid_T)) : 0.f;
  const float slab = slab_plane != nullptr ? static_cast<float>(slab_m) : std::numeric_limits<float>::max();
  for (int v = w.v0; v <= w.v1; v += stride) {
    const pcl::PointXYZ* row = &cloud_C[static_cast<std::size_t>(v * camera_.width_px)];
    const std::uint8_t* tool = &tool_mask_[static_cast<std::size_t>(v * camera_.width_px)];
    for (int u = w.u0; u <= w.u1; u += stride) {
      const float qx = row[u].x - t.x(), qy = row[u].y - t.y(), a = row[u].z - t.z();
      if (!(qx * qx + qy * qy <= r2 && a >= lo && a <= hi) || tool[u] != 0) continue;  // NaN fails
      if (!(std::abs(n.x() * qx + n.y() * qy + n.z() * a - offset) <= slab)) continue;
      pcl::PointXYZ& q = out_T.points.emplace_back();  // no temporary: its partial stores stall the copy
      q.x = qx, q.y = qy, q.z = a;
    }
  }
  out_T.width = static_cast<std::uint32_t>(out_T.size());
  out_T.height = 1;
}

// Steps 1-2. The band: the depths a surface within max_obliquity through the axis near d0 can occupy inside the
// cylinder (d0 may be off by the probe's own spread), plus 4 sigma of range noise, never deeper behind the tip than
// such a surface through the tip. The cylinder is wider than the radius by 5 sigma of range noise at its far rim
// (the rays fan out), so that no point whose ray meets the surface within the radius is missing.
double SurfaceEstimator::select(const Cloud& cloud_C, Cloud& candidates_T) {
  candidates_T.clear();
  first_plane_ok_ = false;
  double d0 = 0.0;
  if (!inputOk(cloud_C) || probeDepth(cloud_C, d0) < kMinProbePoints) return 0.0;
  const double r = selectionRadius(d0), noise = params_.range_noise_rel * (d0 + camera_.tool_tip_C_m.z());
  const double half = (r + params_.min_radius_m) * tan_max_obliquity_ + 4.0 * noise + 0.01;
  const double lo = std::max(d0 - half, -r * tan_max_obliquity_), hi = d0 + half;
  const double r_c = r + 5.0 * params_.range_noise_rel * (r + camera_.tool_tip_C_m.head<2>().norm()) + 0.002;
  // First candidates: every third pixel of the window where a surface up to 45 deg lies (a steeper one is seen there
  // in part, enough for its first plane; the near end of the band is large in the image and costly to read).
  const Window steep = window(r_c, std::max(lo, d0 - (r + params_.min_radius_m) - 4.0 * noise - 0.01), hi);
  coarse_T_.clear();
  scanCandidates(cloud_C, steep, kCoarseStride, r_c, lo, hi, nullptr, 0.0, coarse_T_);
  if (static_cast<int>(coarse_T_.size()) < kMinCoarsePoints || !initialPlane(coarse_T_, r_c, first_plane_)) {
    scanCandidates(cloud_C, window(r_c, lo, hi), 1, r_c, lo, hi, nullptr, 0.0, candidates_T);  // the whole band
    first_plane_ok_ = candidates_T.size() >= 3 && initialPlane(candidates_T, r_c, first_plane_);
    return r;
  }
  // The slab: noise, the first plane's tilt error, and the sagitta of a surface of max_curvature across the
  // selection's extent on the plane (r / cos(obliquity), obliquity counted up to 60 deg).
  const double extent = r_c / std::max(-first_plane_.normal_T.z(), 0.5);
  const double slab =
      std::min(half, 5.0 * noise + kFirstPlaneTilt * r_c + 0.5 * params_.max_curvature * extent * extent + 0.01);
  scanCandidates(cloud_C, slabWindow(first_plane_, r_c, slab), 1, r_c, lo, hi, &first_plane_, slab, candidates_T);
  first_plane_ok_ = true;
  return r;
}

// Least-squares plane (PCL mean and covariance, eigen33). With correct_ray, the covariance loses the share of range
// noise along the mean ray r that makes it singular (cov - s r r^T, s = 1 / r^T cov^-1 r): ToF noise lies along
// the rays, and least squares perpendicular to an oblique plane would tilt its normal toward them.
bool SurfaceEstimator::fitPlane(const Cloud& points_T, const pcl::Indices* indices, bool correct_ray,
                                Plane& plane) const {
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  Eigen::Vector4d mean = Eigen::Vector4d::Zero();
  const unsigned n = indices != nullptr ? pcl::computeMeanAndCovarianceMatrix(points_T, *indices, cov, mean)
                                        : pcl::computeMeanAndCovarianceMatrix(points_T, cov, mean);
  if (n < 3 || !cov.allFinite() || !mean.allFinite()) return false;
  plane.points = static_cast<int>(n);
  plane.centroid_T = mean.head<3>();
  plane.covariance = cov;
  Matrix3 vectors;
  pcl::eigen33(cov, vectors, plane.eigenvalues);
  Vector3 normal = vectors.col(0);
  if (correct_ray) {
    const Vector3 ray = (plane.centroid_T + camera_.tool_tip_C_m).normalized();
    const double s = 1.0 / ray.dot(cov.ldlt().solve(ray));
    if (std::isfinite(s) && s > 0.0 && s < plane.eigenvalues(1)) {
      double lambda = 0.0;
      Vector3 corrected;
      pcl::eigen33(Matrix3(cov - s * ray * ray.transpose()), lambda, corrected);
      if (corrected.allFinite() && corrected.norm() > 0.5) normal = corrected;
    }
  }
  normal.normalize();
  if (!normal.allFinite()) return false;
  plane.normal_T = normal.z() > 0.0 ? Vector3(-normal) : normal;  // n_t . z_t < 0 (Section IV-D)
  return true;
}

// Component-wise medians of points_T in 4 x 4 cells over [-r, r]^2 (cell_median_[c]: index in medians_T_ or -1), of
// the cells holding at least a quarter of the mean count (a cell the surface misses holds outliers only, and few).
void SurfaceEstimator::cellMedians(const Cloud& points_T, double radius_m) {
  const std::size_t n = points_T.size();
  const double cell = 2.0 * radius_m / kCellsPerSide;
  cell_start_.fill(0);
  for (std::size_t i = 0; i < n; ++i) {
    const int cx = std::clamp(static_cast<int>((points_T[i].x + radius_m) / cell), 0, kCellsPerSide - 1);
    const int cy = std::clamp(static_cast<int>((points_T[i].y + radius_m) / cell), 0, kCellsPerSide - 1);
    cell_of_[i] = cy * kCellsPerSide + cx;
    ++cell_start_[static_cast<std::size_t>(cell_of_[i] + 1)];
  }
  for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
  std::array<int, kCells> cursor{};
  std::copy(cell_start_.begin(), cell_start_.end() - 1, cursor.begin());
  for (std::size_t i = 0; i < n; ++i)
    cell_order_[static_cast<std::size_t>(cursor[cell_of_[i]]++)] = static_cast<int>(i);
  const int min_count = std::max(kMinCellPoints, static_cast<int>(n / (4 * kCells)));
  medians_T_.clear();
  cell_median_.fill(-1);
  for (int c = 0; c < kCells; ++c) {
    const int begin = cell_start_[static_cast<std::size_t>(c)], end = cell_start_[static_cast<std::size_t>(c + 1)];
    if (end - begin < min_count) continue;
    pcl::PointXYZ median;
    for (int k = 0; k < 3; ++k) {
      for (int j = begin; j < end; ++j)
        scratch_[static_cast<std::size_t>(j - begin)] =
            points_T[static_cast<std::size_t>(cell_order_[static_cast<std::size_t>(j)])].data[k];
      median.data[k] = medianOf(scratch_, static_cast<std::size_t>(end - begin));
    }
    cell_median_[static_cast<std::size_t>(c)] = static_cast<int>(medians_T_.size());
    medians_T_.push_back(median);
  }
}

// A first plane that neither outliers nor a second surface can tilt. Cell medians are robust while less than half
// of a cell is outliers; a second surface (beyond an edge) holds whole cells. The normal is the component-wise
// median of the normals of the 2 x 2 blocks of cells (a block across an edge is one vote of nine), the offset the
// median over the cells; the cells within 3 robust sigmas of that plane are fitted by least squares.
bool SurfaceEstimator::initialPlane(const Cloud& points_T, double radius_m, Plane& plane) {
  cellMedians(points_T, radius_m);
  const auto median_at = [&](int cx, int cy) {
    const int i = cell_median_[static_cast<std::size_t>(cy * kCellsPerSide + cx)];
    return i < 0 ? Vector3::Constant(std::numeric_limits<double>::quiet_NaN())
                 : Vector3(medians_T_[static_cast<std::size_t>(i)].getVector3fMap().cast<double>());
  };
  std::array<std::vector<float>, 3>& normals = block_normals_;
  int blocks = 0;
  for (int by = 0; by + 1 < kCellsPerSide; ++by) {
    for (int bx = 0; bx + 1 < kCellsPerSide; ++bx) {
      Vector3 n = (median_at(bx + 1, by + 1) - median_at(bx, by)).cross(median_at(bx, by + 1) - median_at(bx + 1, by));
      if (!(n.norm() > 0.0)) continue;  // a missing cell (NaN) or a degenerate block
      n = n.z() > 0.0 ? Vector3(-n.normalized()) : n.normalized();
      for (int k = 0; k < 3; ++k)
        normals[static_cast<std::size_t>(k)][static_cast<std::size_t>(blocks)] = static_cast<float>(n[k]);
      ++blocks;
    }
  }
  const std::size_t m = medians_T_.size();
  Vector3 n0;
  if (blocks >= 3) {
    for (int k = 0; k < 3; ++k)
      n0[k] = medianOf(normals[static_cast<std::size_t>(k)], static_cast<std::size_t>(blocks));
  } else if (m >= 3 && fitPlane(medians_T_, nullptr, false, plane)) {
    n0 = plane.normal_T;
  } else {
    return fitPlane(points_T, nullptr, false, plane);
  }
  n0.normalize();
  for (std::size_t i = 0; i < m; ++i)
    residuals_[i] = static_cast<float>(medians_T_[i].getVector3fMap().cast<double>().dot(n0));
  std::copy(residuals_.begin(), residuals_.begin() + static_cast<std::ptrdiff_t>(m), scratch_.begin());
  const double offset = medianOf(scratch_, m);
  for (std::size_t i = 0; i < m; ++i) residuals_[i] = static_cast<float>(std::abs(residuals_[i] - offset));
  std::copy(residuals_.begin(), residuals_.begin() + static_cast<std::ptrdiff_t>(m), scratch_.begin());
  const double gate = 3.0 * std::max<double>(kMadToSigma * medianOf(scratch_, m), kMinResidualScale_m);
  median_inliers_.clear();
  for (std::size_t i = 0; i < m; ++i)
    if (residuals_[i] <= gate) median_inliers_.push_back(static_cast<int>(i));
  const double min_spread = kDegenerateSpread * radius_m;
  if (median_inliers_.size() >= 3 && fitPlane(medians_T_, &median_inliers_, false, plane) &&
      plane.eigenvalues(1) > min_spread * min_spread)
    return true;
  return fitPlane(points_T, nullptr, false, plane);  // too few cells: all points
}

// (u, v, g) = (a_u . d, a_v . d, a_g . d): g = n . d / n . ray, the foot d - g ray in-plane, / radius.
void SurfaceEstimator::Quadric::setFrame(const Vector3& origin_T, const Vector3& normal_T, const Vector3& ray_T,
                                         double radius_m) {
  origin = origin_T, normal = normal_T, ray = ray_T, radius = radius_m;
  e1 = normal.unitOrthogonal();
  e2 = normal.cross(e1);
  cos_ray = -normal.dot(ray);
  a_g = normal / normal.dot(ray);
  a_u = (e1 - e1.dot(ray) * a_g) / radius;
  a_v = (e2 - e2.dot(ray) * a_g) / radius;
}

// The normal of the surface S(U, V) = origin + U e1 + V e2 + g(U, V) ray above the in-plane point p_T:
// dS/dU x dS/dV = n + g_V (e1 x ray) + g_U (ray x e2), flipped toward the camera.
Vector3 SurfaceEstimator::Quadric::normalAt(const Vector3& p_T) const {
  const Vector3 d = p_T - origin;
  const double u = a_u.dot(d), v = a_v.dot(d);
  const double g_u = (b(1) + 2.0 * b(3) * u + b(4) * v) / radius, g_v = (b(2) + b(4) * u + 2.0 * b(5) * v) / radius;
  const Vector3 n = (normal + g_v * e1.cross(ray) + g_u * ray.cross(e2)).normalized();
  return n.z() > 0.0 ? Vector3(-n) : n;
}

// The inliers: residual (to the quadric if there is one, else to the plane) within trim_residual_sigma robust sigmas
// (1.4826 x the median absolute residual of all candidates, so the gate cannot shrink onto a truncated
// distribution), and the point's ray meets the plane within the radius of the axis. Membership by the ray, not by
// the measured point: range noise moves a point along its ray, in and out of a cylinder of measured points, and
// such a selection keeps the nearer points at its rim (0.25 deg of tilt at contact). Returns the gate [m].
double SurfaceEstimator::trim(const Plane& plane, const Quadric& quadric, double radius_m) {
  const std::size_t n = candidates_T_.size();
  const Vector3& nrm = plane.normal_T;
  const double offset = nrm.dot(plane.centroid_T);
  if (quadric.ok) {  // quadric.residual() in float
    const Eigen::Vector3f o = quadric.origin.cast<float>(), au = quadric.a_u.cast<float>();
    const Eigen::Vector3f av = quadric.a_v.cast<float>(), ag = quadric.a_g.cast<float>();
    const Eigen::Matrix<float, 6, 1> b = quadric.b.cast<float>();
    const float c = static_cast<float>(quadric.cos_ray);
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3f d = candidates_T_[i].getVector3fMap() - o;
      const float u = au.dot(d), v = av.dot(d), g = ag.dot(d);
      residuals_[i] = (g - (b(0) + b(1) * u + b(2) * v + b(3) * u * u + b(4) * u * v + b(5) * v * v)) * c;
    }
  } else {
    const Eigen::Vector3f nf = nrm.cast<float>();
    const float of = static_cast<float>(offset);
    for (std::size_t i = 0; i < n; ++i) residuals_[i] = nf.dot(candidates_T_[i].getVector3fMap()) - of;
  }
  const std::size_t step = std::max<std::size_t>(1, n / kMadSamples);
  std::size_t m = 0;
  for (std::size_t i = 0; i < n; i += step) scratch_[m++] = std::abs(residuals_[i]);
  const double gate = params_.trim_residual_sigma * std::max(kMadToSigma * medianOf(scratch_, m), kMinResidualScale_m);
  const Eigen::Vector3f t = camera_.tool_tip_C_m.cast<float>(), nf = nrm.cast<float>();
  const float offset_C = static_cast<float>(offset + nrm.dot(camera_.tool_tip_C_m));
  const float r2 = static_cast<float>(radius_m * radius_m), gate_f = static_cast<float>(gate);
  inliers_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    if (!(std::abs(residuals_[i]) <= gate_f)) continue;
    const Eigen::Vector3f p_C = candidates_T_[i].getVector3fMap() + t;
    const float scale = offset_C / nf.dot(p_C);  // along the ray from the camera onto the plane
    const float qx = scale * p_C.x() - t.x(), qy = scale * p_C.y() - t.y();
    if (scale > 0.f && qx * qx + qy * qy <= r2) inliers_.push_back(static_cast<int>(i));
  }
  return gate;
}

// Step 3: trimmed refits on the plane, then one about the quadric (a curved surface's rim is no outlier) with the
// ray-noise correction; that quadric gives the curvature and the normal at the axis.
bool SurfaceEstimator::robustFit(double radius_m, Plane& plane, Quadric& quadric, double& gate_m) {
  if (!first_plane_ok_) return false;
  plane = first_plane_;
  quadric = Quadric();
  for (int it = 0; it < params_.trim_iterations; ++it) {
    gate_m = trim(plane, quadric, radius_m);
    if (!fitPlane(candidates_T_, &inliers_, false, plane)) return false;
  }
  fitQuadric(plane, radius_m, quadric);
  gate_m = trim(plane, quadric, radius_m);
  return fitPlane(candidates_T_, &inliers_, true, plane);
}

// g(u, v) fitted by least squares (Eigen's LDLT) to the inliers' heights above the plane along the mean ray, where
// ToF noise lies (heights along the normal would carry the noise into u and v and undo the ray-noise correction);
// the largest principal curvature [1/m] (the Hessian of g x cos(normal, ray), PCL's eigen22) and its standard error.
void SurfaceEstimator::fitQuadric(const Plane& plane, double radius_m, Quadric& quadric) const {
  quadric = Quadric();
  Quadric q;
  q.setFrame(plane.centroid_T, plane.normal_T, (plane.centroid_T + camera_.tool_tip_C_m).normalized(), radius_m);
  const int n = static_cast<int>(inliers_.size());
  if (n < 12 || !(q.cos_ray > 0.1)) return;
  using Moments = Eigen::Matrix<double, 22, 1>;  // u^i v^j (i + j <= 4), g u^i v^j (i + j <= 2), g^2
  Moments sum = Moments::Zero(), m;
  for (const int i : inliers_) {
    const Vector3 d = candidates_T_[static_cast<std::size_t>(i)].getVector3fMap().cast<double>() - q.origin;
    const double u = q.a_u.dot(d), v = q.a_v.dot(d), g = q.a_g.dot(d);
    const double uu = u * u, uv = u * v, vv = v * v;
    m << 1.0, u, v, uu, uv, vv, uu * u, uu * v, u * vv, vv * v, uu * uu, uu * uv, uu * vv, uv * vv, vv * vv, g, g * u,
        g * v, g * uu, g * uv, g * vv, g * g;
    sum += m;
  }
  const double* s = sum.data();
  const double* sg = sum.data() + 15;
  const double gg = sum(21);
  // phi = (1, u, v, u^2, uv, v^2): phi_i phi_j is the monomial moment[index[i][j]]
  static constexpr int index[6][6] = {{0, 1, 2, 3, 4, 5},    {1, 3, 4, 6, 7, 8},    {2, 4, 5, 7, 8, 9},
                                      {3, 6, 7, 10, 11, 12}, {4, 7, 8, 11, 12, 13}, {5, 8, 9, 12, 13, 14}};
  Matrix6 ata;
  Vector6 atg;
  for (int i = 0; i < 6; ++i) {
    atg(i) = sg[i];
    for (int j = 0; j < 6; ++j) ata(i, j) = s[index[i][j]];
  }
  const Eigen::LDLT<Matrix6> ldlt(ata);
  if (ldlt.info() != Eigen::Success) return;
  q.b = ldlt.solve(atg);
  const Matrix6 inverse = ldlt.solve(Matrix6::Identity());
  if (!q.b.allFinite() || !inverse.allFinite()) return;
  const double s2 = std::max(gg - q.b.dot(atg), 0.0) / (n - 6), scale = q.cos_ray / (radius_m * radius_m);
  Eigen::Matrix2d hessian, vectors;
  Eigen::Vector2d values;
  hessian << 2.0 * q.b(3) * scale, q.b(4) * scale, q.b(4) * scale, 2.0 * q.b(5) * scale;
  pcl::eigen22(hessian, vectors, values);
  q.curvature_per_m = std::max(std::abs(values(0)), std::abs(values(1)));
  q.sigma_per_m = std::sqrt(s2 * std::max({4.0 * inverse(3, 3), inverse(4, 4), 4.0 * inverse(5, 5)})) * scale;
  q.ok = std::isfinite(q.curvature_per_m) && std::isfinite(q.sigma_per_m);
  if (q.ok) quadric = q;
}

// Which pixels should see the surface inside the selection (their ray meets the plane within the radius, within
// the camera's range less 3 sigma of range noise, not through the tool), and how many of them do (residual within
// the gate): every second pixel per sector of the whole footprint, every pixel per 22.5 deg bin of its rim ring
// [kRimInner r, r]. An edge at f r from the axis leaves a rim bin facing it at most (1 - f^2) / (1 - 0.49) of its
// pixels at f = 0.8 (0.64 to 0.68 missing, by the edge's direction): below edge_rim_ratio x the ring's share.
SurfaceEstimator::Coverage SurfaceEstimator::coverage(const Cloud& cloud_C, const Plane& plane, const Quadric& quadric,
                                                      double radius_m, double gate_m) const {
  const Vector3& t = camera_.tool_tip_C_m;
  const Vector3& nrm = plane.normal_T;
  const double offset = nrm.dot(plane.centroid_T), offset_C = offset + nrm.dot(t), r2 = radius_m * radius_m;
  const double inner2 = kRimInner * kRimInner * r2;
  std::array<int, kSectors> expected{}, seen{};
  std::array<int, kRimBins> rim_expected{}, rim_seen{};
  const Window win = slabWindow(plane, radius_m, 0.0);
  const double margin = 3.0 * params_.range_noise_rel;  // a return this close to the range limits may be cut
  const double range_min = camera_.range_min_m * (1.0 + margin), range_max = camera_.range_max_m * (1.0 - margin);
  const double range2_min = range_min * range_min, range2_max = range_max * range_max;
  for (int v = win.v0; v <= win.v1; ++v) {
    const bool sparse_row = (v - win.v0) % kCoverageStride == 0;
    const double my = tan_y_[static_cast<std::size_t>(v)], den_row = nrm.y() * my + nrm.z();
    for (int u = win.u0; u <= win.u1; ++u) {
      const bool sparse = sparse_row && (u - win.u0) % kCoverageStride == 0;
      const double mx = tan_x_[static_cast<std::size_t>(u)];
      const double z = offset_C / (nrm.x() * mx + den_row);
      const double qx = z * mx - t.x(), qy = z * my - t.y(), rho2 = qx * qx + qy * qy;
      if (!(z > 0.0) || rho2 > r2) continue;
      const bool rim = rho2 >= inner2;
      if ((!sparse && !rim) || isTool(u, v)) continue;
      const double range2 = z * z * (mx * mx + my * my + 1.0);
      if (range2 < range2_min || range2 > range2_max) continue;
      const pcl::PointXYZ& p = cloud_C[static_cast<std::size_t>(v * camera_.width_px + u)];
      bool on = false;
      if (std::isfinite(p.z)) {
        const pcl::PointXYZ q(p.x - static_cast<float>(t.x()), p.y - static_cast<float>(t.y()),
                              p.z - static_cast<float>(t.z()));
        const double res = quadric.ok ? quadric.residual(q) : nrm.x() * q.x + nrm.y() * q.y + nrm.z() * q.z - offset;
        on = std::abs(res) <= gate_m;  // NaN fails
      }
      if (sparse) {
        const std::size_t s = static_cast<std::size_t>(sectorOf(qx, qy));
        ++expected[s];
        if (on) ++seen[s];
      }
      if (rim) {
        const std::size_t b = static_cast<std::size_t>(rimBinOf(qx, qy));
        ++rim_expected[b];
        if (on) ++rim_seen[b];
      }
    }
  }
  Coverage c;
  int total_expected = 0, total_seen = 0, rim_total_expected = 0, rim_total_seen = 0;
  for (int s = 0; s < kSectors; ++s) total_expected += expected[static_cast<std::size_t>(s)];
  for (int s = 0; s < kSectors; ++s) total_seen += seen[static_cast<std::size_t>(s)];
  for (int b = 0; b < kRimBins; ++b) rim_total_expected += rim_expected[static_cast<std::size_t>(b)];
  for (int b = 0; b < kRimBins; ++b) rim_total_seen += rim_seen[static_cast<std::size_t>(b)];
  if (total_expected <= 0) return c;
  c.overall = static_cast<double>(total_seen) / total_expected;
  const double min_pixels = std::max<double>(kMinSectorPixels, 0.25 * total_expected / kSectors);
  for (int s = 0; s < kSectors; ++s) {
    const int e = expected[static_cast<std::size_t>(s)];
    if (e >= min_pixels && seen[static_cast<std::size_t>(s)] < params_.edge_sector_ratio * c.overall * e) c.edge = true;
  }
  if (rim_total_expected > 0) {
    const double rim_overall = static_cast<double>(rim_total_seen) / rim_total_expected;
    const double min_rim = std::max<double>(kMinRimPixels, 0.25 * rim_total_expected / kRimBins);
    for (int b = 0; b < kRimBins; ++b) {
      const int e = rim_expected[static_cast<std::size_t>(b)];
      if (e >= min_rim && rim_seen[static_cast<std::size_t>(b)] < params_.edge_rim_ratio * rim_overall * e)
        c.edge = true;
    }
  }
  return c;
}

// A second surface inside the selection that the gate lets in (a step of a few cm: a board on a wall) leaves the
// fit between the two, the residuals' mean of one sign on either side of the step. Each of the 8 sectors' mean
// residual of the final inliers (to the quadric, else the plane) against zero, by its standard error (the sector's
// own scatter) widened by what the model may leave: kSectorMeanTolerance_m plus, on a curved surface, its terms
// beyond the quadric (kCurvedMeanTolerance x curvature x extent^2, the extent r / cos(obliquity)): their sum of squares
// is ~chi^2 of 8 degrees of freedom on one surface. Returns that sum.
double SurfaceEstimator::stepStatistic(const Plane& plane, const Quadric& quadric, double radius_m) const {
  std::array<double, kSectors> count{}, sum{}, sum2{};
  const Vector3& nrm = plane.normal_T;
  const double offset = nrm.dot(plane.centroid_T);
  for (const int i : inliers_) {
    const pcl::PointXYZ& q = candidates_T_[static_cast<std::size_t>(i)];
    const double res = quadric.ok ? quadric.residual(q) : nrm.x() * q.x + nrm.y() * q.y + nrm.z() * q.z - offset;
    const std::size_t s = static_cast<std::size_t>(sectorOf(q.x, q.y));
    count[s] += 1.0, sum[s] += res, sum2[s] += res * res;
  }
  const double extent = radius_m / std::max(-nrm.z(), 0.1);
  const double tolerance =
      kSectorMeanTolerance_m + (quadric.ok ? kCurvedMeanTolerance * quadric.curvature_per_m * extent * extent : 0.0);
  double chi2 = 0.0;
  for (std::size_t s = 0; s < static_cast<std::size_t>(kSectors); ++s) {
    if (count[s] < kMinStepPoints) continue;
    const double mean = sum[s] / count[s], var = std::max(sum2[s] - count[s] * mean * mean, 0.0) / (count[s] - 1.0);
    chi2 += mean * mean / (var / count[s] + tolerance * tolerance);
  }
  return std::isfinite(chi2) ? chi2 : 0.0;
}

namespace {

SurfaceFit finish(SurfaceFit e, SurfaceFit::Reason reason) {
  e.reason = reason;
  e.valid = reason == SurfaceFit::Reason::kOk;
  const bool finite = e.contact_point_T.allFinite() && e.mean_point_T.allFinite() && e.normal_T.allFinite() &&
                      e.plane_normal_T.allFinite() && std::isfinite(e.distance_m) && std::isfinite(e.residual_rms_m) &&
                      std::isfinite(e.radius_m) && std::isfinite(e.curvature_per_m) && std::isfinite(e.coverage);
  if (!finite) {  // cannot happen by construction; never hand a NaN on
    SurfaceFit zero;
    zero.reason = e.valid ? SurfaceFit::Reason::kInvalidInput : reason;
    return zero;
  }
  return e;
}

}  // namespace

SurfaceFit SurfaceEstimator::estimate(const Cloud& cloud_C) {
  using Reason = SurfaceFit::Reason;
  SurfaceFit e;
  selected_.clear();
  inliers_.clear();
  if (!inputOk(cloud_C)) return finish(e, Reason::kInvalidInput);
  e.radius_m = select(cloud_C, candidates_T_);
  if (e.radius_m <= 0.0 || static_cast<int>(candidates_T_.size()) < params_.min_points) {
    e.points = static_cast<int>(candidates_T_.size());
    return finish(e, Reason::kTooFewPoints);
  }
  const double r = e.radius_m;
  Plane plane;
  Quadric quadric;
  double gate = 0.0;
  if (!robustFit(r, plane, quadric, gate)) return finish(e, Reason::kInvalidInput);
  const Vector3& n = plane.normal_T;
  e.points = plane.points;
  e.mean_point_T = plane.centroid_T;  // C0_t, Section IV-D
  e.normal_T = e.plane_normal_T = n;
  e.residual_rms_m = std::sqrt(std::max(n.dot(plane.covariance * n), 0.0));
  e.curvature_per_m = quadric.curvature_per_m;
  const Eigen::Vector3f tip = camera_.tool_tip_C_m.cast<float>();
  selected_.resize(inliers_.size());
  for (std::size_t k = 0; k < inliers_.size(); ++k)
    selected_[k].getVector3fMap() = candidates_T_[static_cast<std::size_t>(inliers_[k])].getVector3fMap() + tip;
  if (plane.points < params_.min_points) return finish(e, Reason::kTooFewPoints);
  const Vector3& ev = plane.eigenvalues;
  const double min_spread = kDegenerateSpread * r;
  if (!(ev(1) > min_spread * min_spread)) return finish(e, Reason::kInvalidInput);  // a line
  if (!(ev(1) > kThickRatio * ev(0))) return finish(e, Reason::kResidual);          // as thick as wide: no plane
  if (!(-n.z() >= std::cos(params_.max_obliquity_deg * kDeg))) return finish(e, Reason::kOblique);
  // The contact point: the z_t axis (0, 0, s) meets the plane n . (p - mean) = 0.
  e.distance_m = n.dot(plane.centroid_T) / n.z();
  e.contact_point_T = Vector3(0.0, 0.0, e.distance_m);
  if (e.distance_m > params_.max_range_m || e.distance_m < -camera_.tool_tip_radius_m)
    return finish(e, Reason::kOutOfRange);
  if (quadric.ok) {  // else (numerically singular) no curvature verdict, the plane's normal
    if (quadric.curvature_per_m - params_.curvature_sigma * quadric.sigma_per_m > params_.max_curvature)
      return finish(e, Reason::kCurvature);
    // n_t where the axis meets the surface: the plane's normal is that of A0_t's mean, which the tool's shadow and
    // the camera's range make lopsided; on a curved surface the two differ by the curvature times the offset.
    e.normal_T = quadric.normalAt(e.contact_point_T);
  }
  const Coverage cov = coverage(cloud_C, plane, quadric, r, gate);
  e.coverage = cov.overall;
  if (cov.edge || stepStatistic(plane, quadric, r) > params_.edge_step_chi2) return finish(e, Reason::kEdge);
  const double range = (plane.centroid_T + camera_.tool_tip_C_m).norm();
  if (e.residual_rms_m > params_.max_residual_rms_m + params_.range_noise_rel * range ||
      cov.overall < params_.min_inlier_fraction)
    return finish(e, Reason::kResidual);
  return finish(e, Reason::kOk);
}

}  // namespace omav_inspection
