// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/sim/tof_raycaster.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "omav_inspection/common/refusals.h"

namespace omav_inspection {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

using RowMajor3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

// Outward normal of a geom's surface in its local frame at the local point p (on or next to the surface).
Vector3 localNormal(int type, const mjtNum* size, const Vector3& p) {
  switch (type) {
    case mjGEOM_PLANE:
      return Vector3::UnitZ();
    case mjGEOM_SPHERE:
      return p.normalized();
    case mjGEOM_ELLIPSOID:
      return Vector3(p.x() / (size[0] * size[0]), p.y() / (size[1] * size[1]), p.z() / (size[2] * size[2]))
          .normalized();
    case mjGEOM_CAPSULE:  // from the nearest point of the axis segment
      return Vector3(p.x(), p.y(), p.z() - std::clamp(p.z(), -size[1], size[1])).normalized();
    case mjGEOM_CYLINDER: {
      const double radial = std::hypot(p.x(), p.y());
      if (std::abs(p.z()) - size[1] > radial - size[0]) return Vector3(0.0, 0.0, p.z() >= 0.0 ? 1.0 : -1.0);
      return Vector3(p.x(), p.y(), 0.0) / radial;
    }
    case mjGEOM_BOX: {
      int face = 0;  // the face whose plane is nearest to p
      double best = -std::numeric_limits<double>::infinity();
      for (int k = 0; k < 3; ++k) {
        const double gap = std::abs(p[k]) - size[k];
        if (gap > best) best = gap, face = k;
      }
      Vector3 n = Vector3::Zero();
      n[face] = p[face] >= 0.0 ? 1.0 : -1.0;
      return n;
    }
    default:
      return Vector3::Zero();
  }
}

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
  if (!(flying_pixel_depth_jump_m >= 0.0 && std::isfinite(flying_pixel_depth_jump_m)))
    r.refuse("tof.flying_pixel_depth_jump_m", flying_pixel_depth_jump_m, "must be finite and >= 0 (0: disabled)");
  if (!(outlier_fraction >= 0.0 && outlier_fraction <= 0.5))
    r.refuse("tof.outlier_fraction", outlier_fraction, "must be in [0, 0.5]");
  if (!(grazing_min_cos >= 0.0 && grazing_min_cos < 1.0))
    r.refuse("tof.grazing_min_cos", grazing_min_cos, "must be in [0, 1) (0: disabled)");
  r.throwIfAny();
}

PinholeIntrinsics tofIntrinsics(const TofRaycasterParams& params) {
  PinholeIntrinsics k;
  k.width_px = params.width_px;
  k.height_px = params.height_px;
  k.fx = 0.5 * params.width_px / std::tan(0.5 * params.fov_x_deg * kDeg);
  k.fy = 0.5 * params.height_px / std::tan(0.5 * params.fov_y_deg * kDeg);
  k.cx = 0.5 * (params.width_px - 1);
  k.cy = 0.5 * (params.height_px - 1);
  return k;
}

Vector3 geomSurfaceNormal_W(const mjModel* m, const mjData* d, int geom, const Vector3& point_W) {
  const Eigen::Map<const Vector3> p_WG(d->geom_xpos + 3 * geom);
  const Eigen::Map<const RowMajor3> R_WG(d->geom_xmat + 9 * geom);
  const Vector3 n_G = localNormal(m->geom_type[geom], m->geom_size + 3 * geom, R_WG.transpose() * (point_W - p_WG));
  return R_WG * n_G;
}

TofRaycaster::TofRaycaster(const TofRaycasterParams& params, std::uint64_t seed) : params_(params) {
  params_.validate();
  const int w = params_.width_px, h = params_.height_px;
  const double tan_x = std::tan(0.5 * params_.fov_x_deg * kDeg), tan_y = std::tan(0.5 * params_.fov_y_deg * kDeg);
  rays_C_.resize(static_cast<std::size_t>(w * h));
  points_.resize(rays_C_.size());
  true_range_m_.resize(rays_C_.size(), -1.0);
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
  uniform_.reset();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (auto& p : points_) p = Eigen::Vector3f(nan, nan, nan);
  std::fill(true_range_m_.begin(), true_range_m_.end(), -1.0);
}

double TofRaycaster::trueRange(const mjModel* m, const mjData* d, int exclude_body, const Vector3& p_WC,
                               const Matrix3& R_WC, std::size_t i) const {
  const Vector3 dir_W = R_WC * rays_C_[i];
  int geom = -1;
  double range = mj_ray(m, d, p_WC.data(), dir_W.data(), nullptr, 1, exclude_body, &geom);
  for (std::size_t k = 0; k < own_geom_count_; ++k) {
    const int g = own_geoms_[k];
    const double r = mju_rayGeom(d->geom_xpos + 3 * g, d->geom_xmat + 9 * g, m->geom_size + 3 * g, p_WC.data(),
                                 dir_W.data(), m->geom_type[g]);
    if (r >= 0.0 && (range < 0.0 || r < range)) range = r, geom = g;
  }
  if (range < 0.0 || geom < 0) return -1.0;
  if (params_.grazing_min_cos > 0.0) {
    const Vector3 n_W = geomSurfaceNormal_W(m, d, geom, p_WC + range * dir_W);
    if (!n_W.isZero() && std::abs(n_W.dot(dir_W)) < params_.grazing_min_cos) return -1.0;
  }
  return range;
}

double TofRaycaster::mixedRange(int u, int v, double r) {
  const int w = params_.width_px, h = params_.height_px;
  double r_n = r;  // the neighbour's range differing most from r
  const auto consider = [&](int un, int vn) {
    if (un < 0 || un >= w || vn < 0 || vn >= h) return;
    const double range = true_range_m_[static_cast<std::size_t>(vn * w + un)];
    if (range >= 0.0 && std::abs(range - r) > std::abs(r_n - r)) r_n = range;
  };
  consider(u - 1, v);
  consider(u + 1, v);
  consider(u, v - 1);
  consider(u, v + 1);
  if (!(std::abs(r_n - r) > params_.flying_pixel_depth_jump_m)) return r;
  return std::min(r, r_n) + uniform_(rng_) * std::abs(r_n - r);
}

int TofRaycaster::cast(const mjModel* m, const mjData* d, int exclude_body, const Vector3& p_WC, const Matrix3& R_WC) {
  own_geom_count_ = 0;
  if (params_.see_own_body) {
    for (const char* name : kTofVisibleOwnGeoms) {
      const int g = mj_name2id(m, mjOBJ_GEOM, name);
      if (g >= 0 && m->geom_bodyid[g] == exclude_body) own_geoms_[own_geom_count_++] = g;
    }
  }
  for (std::size_t i = 0; i < rays_C_.size(); ++i) true_range_m_[i] = trueRange(m, d, exclude_body, p_WC, R_WC, i);

  const float nan = std::numeric_limits<float>::quiet_NaN();
  const int w = params_.width_px;
  int returns = 0;
  for (std::size_t i = 0; i < rays_C_.size(); ++i) {
    double range = true_range_m_[i];
    if (range >= 0.0 && params_.flying_pixel_depth_jump_m > 0.0)
      range = mixedRange(static_cast<int>(i) % w, static_cast<int>(i) / w, range);
    if (range < 0.0 || range < params_.range_min_m || range > params_.range_max_m) {
      points_[i] = Eigen::Vector3f(nan, nan, nan);
      continue;
    }
    double measured = range * (1.0 + params_.depth_noise_rel * normal_(rng_));
    if (params_.outlier_fraction > 0.0 && uniform_(rng_) < params_.outlier_fraction)
      measured = params_.range_min_m + uniform_(rng_) * (params_.range_max_m - params_.range_min_m);
    points_[i] = (measured * rays_C_[i]).cast<float>();
    ++returns;
  }
  return returns;
}

}  // namespace omav_inspection
