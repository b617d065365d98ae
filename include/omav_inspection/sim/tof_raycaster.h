// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <mujoco/mujoco.h>

#include <cstdint>
#include <random>
#include <vector>

#include "omav_inspection/common/types.h"

namespace omav_inspection {

// pmd picoflexx-like time-of-flight camera (Section IV-D): organised 224 x 171 cloud, 62 x 45 deg.
struct TofRaycasterParams {
  int width_px = 224;             // [px]
  int height_px = 171;            // [px]
  double fov_x_deg = 62.0;        // [deg] full horizontal field of view (along x_tof = x_t)
  double fov_y_deg = 45.0;        // [deg] full vertical field of view (along y_tof = y_t)
  double range_min_m = 0.1;       // [m] radial distance; nearer returns are NaN
  double range_max_m = 4.0;       // [m] radial distance; farther returns are NaN
  double depth_noise_rel = 0.01;  // [-] 1-sigma range noise relative to the range
  double rate_hz = 45.0;          // [Hz] frame rate (the caller schedules casts)
  void validate() const;          // throws std::invalid_argument naming the field and value
};

// Ray-cast ToF camera. Pinhole model with its optical centre at the image centre: pixel (u, v), column u along
// +x_tof, row v along +y_tof, ray direction (tan_x(u), tan_y(v), 1) normalised. Rays start at the camera
// position and ignore the geoms of `exclude_body` (the vehicle). The point of pixel (u, v) is at index
// v * width + u, in the tof frame (optical axis z), [m]; NaN for no return or out of range.
// Range noise is multiplicative and Gaussian along the ray, seeded (std::mt19937_64).
class TofRaycaster {
 public:
  TofRaycaster(const TofRaycasterParams& params, std::uint64_t seed);

  void reset(std::uint64_t seed);

  // Casts one frame with the camera at p_WC, orientation R_WC (columns: tof axes in world). `d` must hold
  // current geom poses (mj_forward / mj_step). Writes `points()`. No allocation; returns the number of returns.
  int cast(const mjModel* m, const mjData* d, int exclude_body, const Vector3& p_WC, const Matrix3& R_WC);

  const std::vector<Eigen::Vector3f>& points() const { return points_; }
  const TofRaycasterParams& params() const { return params_; }
  // Unit ray of pixel (u, v) in the tof frame.
  const Vector3& ray_C(int u, int v) const { return rays_C_[static_cast<std::size_t>(v * params_.width_px + u)]; }

 private:
  TofRaycasterParams params_;
  std::vector<Vector3> rays_C_;          // unit rays, tof frame
  std::vector<Eigen::Vector3f> points_;  // [m] output, tof frame
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace omav_inspection
