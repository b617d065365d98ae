// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "omav_inspection/common/types.h"

namespace omav_inspection {

// The ToF camera as the estimator sees it: an organised cloud of width x height pixels in the camera frame
// (`tof`, oriented like `tool`: z along the optical axis = z_t), a pinhole of the given fields of view whose pixel
// centres span them symmetrically (the ray-caster's and tofIntrinsics()' convention: u = fx x / z + (width - 1) / 2,
// fx = (width / 2) / tan(fov_x / 2)), and the tool in front of it.
struct TofCameraModel {
  int width_px = 224;        // [px] pmd picoflexx
  int height_px = 171;       // [px]
  double fov_x_deg = 62.0;   // [deg]
  double fov_y_deg = 45.0;   // [deg]
  double range_min_m = 0.1;  // [m] radial: nearer returns are NaN (tof.range_min_m of config/plant.yaml)
  double range_max_m = 4.0;  // [m] radial: farther returns are NaN; a surface beyond is not an edge
  // The tool frame seen from the camera: the tool tip (origin of `tool`) in camera coordinates [m]; the
  // camera is oriented like the tool, so z_t = +z of the camera. From vehicle.yaml: the camera sits at
  // tof.offset_in_tool_axes_m from O_b, the tip tool.length_m along z_t, so p_C(tip) = (0, 0, L) - offset
  // = R_BT^T (toolTip_B - tofPosition_B).
  Vector3 tool_tip_C_m = Vector3(0.06, 0.0, 0.43);
  double tool_tip_radius_m = 0.02;   // [m] <= 0.1; the tip sphere about tool_tip_C_m (vehicle.yaml tool.tip_radius_m)
  double tool_arm_radius_m = 0.012;  // [m] <= 0.1; the arm, a tube along the z_t axis behind the tip (assumption: the
                                     // simulated arm of sim/mjcf_builder.cpp)
  // std::invalid_argument naming the field and value; the tip's range |tool_tip_C_m| must be < range_max_m.
  void validate() const;
};

// Limits of the estimate (Section IV-D plus what a real ToF needs). Units in the names.
struct SurfaceEstimatorParams {
  static constexpr double kEdgeDetectedFraction = 0.8;  // [-] x radius: an edge this near the axis is detected
  // Selection radius about the z_t axis: clamp(min_radius_m + radius_per_range * d, min, max), d where the points
  // within min_radius_m of the axis are. The normal's noise grows with (range / radius)^2: 1 % range noise needs a
  // radius of ~0.15 x the range for a normal within 1 deg (0.3 deg RMS) from contact to 3 m.
  double min_radius_m = 0.065;     // [m] at contact (the tool and its shadow hide the inner ~3 cm)
  double radius_per_range = 0.15;  // [m/m] growth with the distance ahead of the tip
  double max_radius_m = 0.55;      // [m] reached 3.2 m ahead
  // [m] margin about the tool: pixels whose ray passes within the tip sphere's or the arm's radius plus this are
  // the tool (or a mixed pixel at its silhouette) and never used, neither fitted nor counted as missing surface.
  double tip_clearance_m = 0.005;  // <= 0.1 m
  double max_range_m = 3.2;        // [m] ahead of the tip: farther surfaces are out of range (3 m and noise)
  int min_points = 30;             // [-] in the final fit
  // [m] RMS point-to-plane distance of the final fit beyond the camera's noise:
  // limit = max_residual_rms_m + range_noise_rel * (range of the centroid).
  double max_residual_rms_m = 0.01;
  double range_noise_rel = 0.01;  // [-] 1 sigma range noise of the camera relative to the range
  // [deg] angle between -n_t and z_t; it also bounds the depth band of the first selection.
  double max_obliquity_deg = 70.0;
  // Robust refit: trim_iterations times the points within trim_residual_sigma robust sigmas (1.4826 x the median
  // absolute residual of all candidates) of the current plane are refitted, then once about a quadric.
  double trim_residual_sigma = 2.5;  // [-]
  int trim_iterations = 1;           // [-] plane refits before the one about the quadric
  // [1/m] largest principal curvature (of a quadric fitted along the rays) above which the surface is not a plane
  // at this scale: 1.0 is a radius of curvature of 1 m. Only a curvature significantly above the limit
  // (curvature_sigma standard errors) invalidates: near contact the small selection cannot tell. >= 0.1.
  double max_curvature = 1.0;
  double curvature_sigma = 3.0;  // [-]
  // Edge (invalid, reason edge): a depth discontinuity, a hole, a second surface or nothing behind, inside the
  // selection. Detected out to kEdgeDetectedFraction = 0.8 x the radius from the axis (an edge there and nearer
  // is an edge; one beyond the radius is not: the estimate stays valid; between 0.8 and 1.0 either). Three tests:
  //  - the footprint of the selection on the fitted surface is cut into 8 sectors about the axis; a sector whose
  //    share of pixels on the surface (of those that should see it) is below edge_sector_ratio x the whole
  //    footprint's share holds an edge;
  //  - its rim ring [0.7 r, r] is cut into 16 bins of 22.5 deg, every pixel read; a bin whose share is below
  //    edge_rim_ratio x the ring's holds an edge (an edge at 0.8 r leaves a facing bin 32-36 % of its pixels);
  //  - a step the residual gate lets in (a second parallel surface a few cm behind, a board on a wall): the mean
  //    signed residual of the final inliers of each of the 8 sectors against zero by its standard error; the sum
  //    of the 8 squares (~chi^2 of 8 degrees of freedom on one surface) above edge_step_chi2 is an edge. A 2 cm
  //    step through the axis is caught to 1 m with 1 % range noise, 3 cm to 2 m, 5 cm to 3 m (noise-free: 2 cm
  //    from contact to 2 m); a smaller step tilts the normal by at most ~2.8 deg.
  double edge_sector_ratio = 0.5;    // [-]
  double edge_rim_ratio = 0.6;       // [-]
  double edge_step_chi2 = 40.0;      // [-] chi^2 (8 dof) above which the sectors' mean residuals are a step (p ~3e-6)
  double min_inlier_fraction = 0.4;  // [-] share of the footprint's pixels on the surface; below: residual
  void validate() const;             // std::invalid_argument naming the field and value
};

// What the surface looks like along the tool axis, in the tool frame (`tool`, origin at the tip). Every field is
// finite, valid or not; an invalid estimate keeps what was computed before the verdict (zero where nothing was).
struct SurfaceFit {
  // kInvalidInput: a malformed cloud, or points that do not span a plane (collinear, a single point).
  enum class Reason { kOk, kInvalidInput, kTooFewPoints, kResidual, kOblique, kEdge, kCurvature, kOutOfRange };
  bool valid = false;
  Reason reason = Reason::kInvalidInput;
  Vector3 contact_point_T = Vector3::Zero();  // [m] where the z_t axis meets the fitted plane
  Vector3 mean_point_T = Vector3::Zero();     // [m] C0_t of the paper: the mean of the selected points A0_t
  // [-] n_t, unit, toward the camera (n_t . z_t < 0): the surface's normal where the z_t axis meets it (the
  // plane's, turned by the fitted curvature from A0_t's mean to the contact point)
  Vector3 normal_T = Vector3::Zero();
  Vector3 plane_normal_T = Vector3::Zero();  // [-] the least-squares plane's: the normal at A0_t's mean
  double distance_m = 0.0;                   // [m] d_t: from the tip to the contact point along z_t
  int points = 0;                            // [-] used in the final fit
  double residual_rms_m = 0.0;               // [m] of the final fit, perpendicular to the plane
  double radius_m = 0.0;                     // [m] selection radius used
  double curvature_per_m = 0.0;              // [1/m] largest principal curvature estimated
  double coverage = 0.0;                     // [-] share of the footprint's pixels on the surface
};

const char* reasonName(SurfaceFit::Reason reason);  // "ok", "invalid_input", "too_few_points", ...

// Section IV-D: the points near the tool axis (A0_t) give the contact point and the normal (least-squares
// plane through their mean: the eigenvector of the smallest eigenvalue of their covariance, PCL's
// computeMeanAndCovarianceMatrix and eigen33). Only the image window the axis can hit is scanned:
//  1. probe: the points within min_radius_m of the axis, in a histogram of their distance ahead of the tip weighted
//     by their pixel's footprint (~z^2) -> d0 (the heaviest 5 cm); the radius follows from d0;
//  2. candidates: every third pixel of the window a surface up to 45 deg through the axis near d0 covers in the
//     cylinder of that radius (points within the depth band of max_obliquity) -> a first plane from medians of 4 x 4
//     cells (the component-wise median of the 2 x 2 blocks' normals, the median offset: robust to outliers and to a
//     second surface); then every pixel of the window this plane's slab (noise, tilt, curvature allowance) covers;
//  3. trimmed refits (median absolute residual of all candidates), the last about a quadric fitted along the rays
//     (a curved surface's rim is no outlier); points belong to A0_t when their ray meets the plane within the radius
//     (not by their noisy position); the covariance loses the range noise along the mean ray (else an oblique
//     normal tilts toward the ray);
//  4. verdicts: points, spread, obliquity, range, curvature, edges (per-sector coverage of the footprint and of its
//     rim, per-sector mean residual: a step), residual;
//     n_t is the quadric's normal where the axis meets the surface.
// The tool's pixels (tip sphere, arm, plus tip_clearance_m) are never used. Never throws and never returns NaN from
// estimate(): an invalid input is an invalid estimate with its reason. Not thread safe; estimate() does not allocate
// (buffers are sized by the constructor).
class SurfaceEstimator {
 public:
  SurfaceEstimator(const SurfaceEstimatorParams& params, const TofCameraModel& camera);  // validates both

  SurfaceFit estimate(const pcl::PointCloud<pcl::PointXYZ>& cloud_C);
  // A0_t of the last estimate (the points of the final fit), camera frame.
  const pcl::PointCloud<pcl::PointXYZ>& selected() const { return selected_; }
  const SurfaceEstimatorParams& params() const { return params_; }
  const TofCameraModel& camera() const { return camera_; }

  // Steps 1-2 alone, for a caller that fits the same points another way (bench/bench_surface.cpp): the candidates
  // (cylinder a little wider than the radius for range noise, depth band, first plane's slab, not the tool) in the
  // tool frame. Returns the selection radius, 0 if the axis sees no surface.
  double select(const pcl::PointCloud<pcl::PointXYZ>& cloud_C, pcl::PointCloud<pcl::PointXYZ>& candidates_T);

 private:
  struct Window {  // pixel bounds, inclusive
    int u0 = 0, u1 = -1, v0 = 0, v1 = -1;
  };
  struct Plane {
    Vector3 centroid_T = Vector3::Zero();
    Vector3 normal_T = Vector3::Zero();  // unit, n_z < 0
    Matrix3 covariance = Matrix3::Zero();
    Vector3 eigenvalues = Vector3::Zero();  // ascending, of the covariance
    int points = 0;
  };
  // g = b0 + b1 u + b2 v + b3 u^2 + b4 u v + b5 v^2: the surface's height above the plane through origin along
  // the mean ray from the camera; (u, v, g) = (a_u . d, a_v . d, a_g . d), d = q - origin, u and v in-plane and
  // divided by the radius.
  struct Quadric {
    Vector3 origin = Vector3::Zero(), a_u = Vector3::Zero(), a_v = Vector3::Zero(), a_g = Vector3::Zero();
    Vector3 normal = Vector3::UnitZ(), ray = Vector3::UnitZ(), e1 = Vector3::UnitX(), e2 = Vector3::UnitY();
    double radius = 1.0, cos_ray = 1.0;  // cos_ray = -normal . ray
    Vector6 b = Vector6::Zero();
    double curvature_per_m = 0.0, sigma_per_m = 0.0;  // largest principal curvature and its standard error
    bool ok = false;
    void setFrame(const Vector3& origin_T, const Vector3& normal_T, const Vector3& ray_T, double radius_m);
    double residual(const pcl::PointXYZ& q_T) const {  // [m] of q_T from the quadric, ~ along the normal
      const Vector3 d = Vector3(q_T.x, q_T.y, q_T.z) - origin;
      const double u = a_u.dot(d), v = a_v.dot(d), g = a_g.dot(d);
      return (g - (b(0) + b(1) * u + b(2) * v + b(3) * u * u + b(4) * u * v + b(5) * v * v)) * cos_ray;
    }
    Vector3 normalAt(const Vector3& p_T) const;  // unit, n . z_t < 0, above the in-plane point p_T
  };
  struct Coverage {
    double overall = 0.0;
    bool edge = false;
  };

  bool inputOk(const pcl::PointCloud<pcl::PointXYZ>& cloud_C) const;
  Window window(double radius_m, double a_lo_m, double a_hi_m) const;
  Window slabWindow(const Plane& plane, double radius_m, double slab_m) const;
  int probeDepth(const pcl::PointCloud<pcl::PointXYZ>& cloud_C, double& d0_m);
  double selectionRadius(double d0_m) const;
  void scanCandidates(const pcl::PointCloud<pcl::PointXYZ>& cloud_C, const Window& w, int stride, double radius_m,
                      double a_lo_m, double a_hi_m, const Plane* slab_plane, double slab_m,
                      pcl::PointCloud<pcl::PointXYZ>& out_T) const;
  bool fitPlane(const pcl::PointCloud<pcl::PointXYZ>& points_T, const pcl::Indices* indices, bool correct_ray,
                Plane& plane) const;
  void cellMedians(const pcl::PointCloud<pcl::PointXYZ>& points_T, double radius_m);
  bool initialPlane(const pcl::PointCloud<pcl::PointXYZ>& points_T, double radius_m, Plane& plane);
  double trim(const Plane& plane, const Quadric& quadric, double radius_m);
  bool robustFit(double radius_m, Plane& plane, Quadric& quadric, double& gate_m);
  void fitQuadric(const Plane& plane, double radius_m, Quadric& quadric) const;
  Coverage coverage(const pcl::PointCloud<pcl::PointXYZ>& cloud_C, const Plane& plane, const Quadric& quadric,
                    double radius_m, double gate_m) const;
  double stepStatistic(const Plane& plane, const Quadric& quadric, double radius_m) const;
  bool isTool(int u, int v) const { return tool_mask_[static_cast<std::size_t>(v * camera_.width_px + u)] != 0; }

  SurfaceEstimatorParams params_;
  TofCameraModel camera_;
  double fx_ = 0.0, fy_ = 0.0, cx_ = 0.0, cy_ = 0.0;  // [px] pinhole
  double tan_max_obliquity_ = 0.0;
  std::vector<double> tan_x_, tan_y_;    // [-] x / z of the ray of column u, y / z of row v
  std::vector<std::uint8_t> tool_mask_;  // 1: the pixel sees the tool
  pcl::PointCloud<pcl::PointXYZ> coarse_T_, candidates_T_, medians_T_;  // tool frame
  pcl::Indices inliers_, median_inliers_;
  std::vector<float> residuals_, scratch_;
  std::vector<double> probe_hist_;  // weights per depth bin of the probe
  std::vector<int> cell_of_, cell_order_;
  std::array<int, 17> cell_start_{};
  std::array<int, 16> cell_median_{};
  std::array<std::vector<float>, 3> block_normals_;  // x, y, z of the 2 x 2 blocks' normals
  Plane first_plane_;                                // of the last select()
  bool first_plane_ok_ = false;
  pcl::PointCloud<pcl::PointXYZ> selected_;
};

}  // namespace omav_inspection
