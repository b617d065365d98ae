// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/sim/tof_raycaster.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "omav_inspection/common/refusals.h"

namespace omav_inspection {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

}  // namespace

void TofRaycasterParams::validate() const {
  Refusals r("tof camera");
  if (width_px < 2 || width_px > 4096) r.refuse("tof.width_px", width_px, "must be in [2, 4096]");
  if (height_px < 2 || height_px > 4096) r.refuse("tof.height_px", height_px, "must be in [2, 4096]");
  if (!(fov_x_deg > 1.0 && fov_x_deg < 170.0)) r.refuse("tof.fov_x_deg", fov_x_deg, "must be in (1, 170)");
  if (!(fov_y_deg > 1.0 && fov_y_deg < 170.0)) r.refuse("tof.fov_y_deg", fov_y_deg, "must be in (1, 170)");
  if (!(range_min_m >= 0.0)) r.refuse("tof.range_min_m", range_min_m, "must be >= 0");
  if (!(range_max_m > range_min_m && std::isfinite(range_max_m)))
    r.refuse("tof.range_max_m", range_max_m, "must be finite and > range_min_m");
  if (!(depth_noise_rel >= 0.0 && depth_noise_rel < 0.5))
    r.refuse("tof.depth_noise_rel", depth_noise_rel, "must be in [0, 0.5)");
  if (!(rate_hz > 0.0 && rate_hz <= 1000.0)) r.refuse("tof.rate_hz", rate_hz, "must be in (0, 1000]");
  r.throwIfAny();
}

TofRaycaster::TofRaycaster(const TofRaycasterParams& params, std::uint64_t seed) : params_(params) {
  params_.validate();
  const int w = params_.width_px, h = params_.height_px;
  const double tan_x = std::tan(0.5 * params_.fov_x_deg * kDeg), tan_y = std::tan(0.5 * params_.fov_y_deg * kDeg);
  rays_C_.resize(static_cast<std::size_t>(w * h));
  points_.resize(rays_C_.size());
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      // pixel centres span the field of view symmetrically about the optical axis
      const double x = tan_x * (2.0 * (u + 0.5) / w - 1.0);
      const double y = tan_y * (2.0 * (v + 0.5) / h - 1.0);
      rays_C_[static_cast<std::size_t>(v * w + u)] = Vector3(x, y, 1.0).normalized();
    }
  }
  reset(seed);
}

void TofRaycaster::reset(std::uint64_t seed) {
  rng_.seed(seed);
  normal_.reset();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (auto& p : points_) p = Eigen::Vector3f(nan, nan, nan);
}

int TofRaycaster::cast(const mjModel* m, const mjData* d, int exclude_body, const Vector3& p_WC, const Matrix3& R_WC) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  int returns = 0;
  for (std::size_t i = 0; i < rays_C_.size(); ++i) {
    const Vector3 dir_W = R_WC * rays_C_[i];
    int geom = -1;
    const double range = mj_ray(m, d, p_WC.data(), dir_W.data(), nullptr, 1, exclude_body, &geom);
    if (range < params_.range_min_m || range > params_.range_max_m) {  // also range = -1: no hit
      points_[i] = Eigen::Vector3f(nan, nan, nan);
      continue;
    }
    const double measured = range * (1.0 + params_.depth_noise_rel * normal_(rng_));
    points_[i] = (measured * rays_C_[i]).cast<float>();
    ++returns;
  }
  return returns;
}

}  // namespace omav_inspection
