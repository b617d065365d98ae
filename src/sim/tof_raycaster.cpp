// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/sim/tof_raycaster.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

#include "omav_inspection/common/refusals.h"
#include "omav_inspection/sim/pixel_noise.h"

namespace omav_inspection {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr std::uint64_t kPixelStride = 0xD1B54A32D192ED03ull;  // odd: the pixels' streams start far apart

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
  if (!(latency_s >= 0.0 && (!(rate_hz > 0.0) || latency_s <= 1.0 / rate_hz + 1e-12)))  // a bad rate: said above
    r.refuse("tof.latency_s", latency_s, "must be in [0, 1 / rate_hz] s (at most one frame in flight)");
  if (cast_threads < 1 || cast_threads > 16) r.refuse("tof.cast_threads", cast_threads, "must be in [1, 16]");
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

// What one cast() shares with its helpers.
struct TofRaycaster::Frame {
  const mjModel* m;
  const mjData* d;
  int exclude_body;
  Vector3 p_WC;
  Matrix3 R_WC;
};

// The helper threads of a cast: each frame is cut into chunks of pixels, which the caller and the helpers claim
// in turn: first the rays of every chunk, then (once all rays are in: a mixed pixel reads its neighbours') the
// measurements.
struct TofRaycaster::Helpers {
  static constexpr std::size_t kChunk_px = 1024;

  Helpers(TofRaycaster& caster, int count) : caster_(caster) {
    for (int i = 0; i < count; ++i) threads_.emplace_back([this] { serve(); });
  }
  ~Helpers() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : threads_) t.join();
  }
  Helpers(const Helpers&) = delete;
  Helpers& operator=(const Helpers&) = delete;

  int run(const Frame& f) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      frame_ = &f;
      chunks_ = (caster_.rays_C_.size() + kChunk_px - 1) / kChunk_px;
      next_rays_ = 0, rays_done_ = 0, next_measure_ = 0, returns_ = 0;
      busy_ = threads_.size();
      ++generation_;
    }
    wake_.notify_all();
    work(f);
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [this] { return busy_ == 0; });  // no helper touches this frame after it returns
    frame_ = nullptr;
    return returns_.load();
  }

 private:
  void serve() {
    std::uint64_t seen = 0;
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      const Frame* f = frame_;
      lock.unlock();
      work(*f);
      lock.lock();
      if (--busy_ == 0) done_.notify_one();
    }
  }

  void work(const Frame& f) {
    const std::size_t n = caster_.rays_C_.size();
    for (std::size_t c; (c = next_rays_.fetch_add(1)) < chunks_;) {
      caster_.castRays(f, c * kChunk_px, std::min(n, (c + 1) * kChunk_px));
      rays_done_.fetch_add(1, std::memory_order_release);
    }
    while (rays_done_.load(std::memory_order_acquire) < chunks_) std::this_thread::yield();
    int returns = 0;
    for (std::size_t c; (c = next_measure_.fetch_add(1)) < chunks_;)
      returns += caster_.measure(c * kChunk_px, std::min(n, (c + 1) * kChunk_px));
    returns_.fetch_add(returns);
  }

  TofRaycaster& caster_;
  std::vector<std::thread> threads_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  bool stop_ = false;             // under mutex_
  std::uint64_t generation_ = 0;  // under mutex_: one per frame
  std::size_t busy_ = 0;          // under mutex_: helpers not yet through the frame
  const Frame* frame_ = nullptr;  // under mutex_
  std::size_t chunks_ = 0;        // set under mutex_ before the frame's wake-up
  std::atomic<std::size_t> next_rays_{0}, rays_done_{0}, next_measure_{0};
  std::atomic<int> returns_{0};
};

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
  if (params_.see_own_body) {
    own_range_m_.resize(rays_C_.size(), -1.0);
    own_grazing_.resize(rays_C_.size(), 0);
    own_pose_C_.reserve(12 * kTofVisibleOwnGeoms.size());
  }
  reset(seed);
  if (params_.cast_threads > 1) helpers_ = std::make_unique<Helpers>(*this, params_.cast_threads - 1);
}

TofRaycaster::~TofRaycaster() = default;

void TofRaycaster::reset(std::uint64_t seed) {
  seed_key_ = mix64(seed);
  frame_ = 0;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (auto& p : points_) p = Eigen::Vector3f(nan, nan, nan);
  std::fill(true_range_m_.begin(), true_range_m_.end(), -1.0);
}

void TofRaycaster::updateOwnBody(const mjModel* m, const mjData* d, int exclude_body, const Vector3& p_WC,
                                 const Matrix3& R_WC) {
  std::array<int, kTofVisibleOwnGeoms.size()> geoms{};
  std::size_t count = 0;
  std::array<double, 12 * kTofVisibleOwnGeoms.size()> pose{};  // per geom: p_CG, then R_CG row-major
  for (const char* name : kTofVisibleOwnGeoms) {
    const int g = mj_name2id(m, mjOBJ_GEOM, name);
    if (g < 0 || m->geom_bodyid[g] != exclude_body) continue;
    const Eigen::Map<const Vector3> p_WG(d->geom_xpos + 3 * g);
    const Eigen::Map<const RowMajor3> R_WG(d->geom_xmat + 9 * g);
    Eigen::Map<Vector3>(pose.data() + 12 * count) = R_WC.transpose() * (p_WG - p_WC);
    Eigen::Map<RowMajor3>(pose.data() + 12 * count + 3) = R_WC.transpose() * R_WG;
    geoms[count++] = g;
  }
  const std::size_t size = 12 * count;
  if (m == own_model_ && own_geoms_ == geoms && own_pose_C_.size() == size &&
      std::equal(pose.begin(), pose.begin() + static_cast<std::ptrdiff_t>(size), own_pose_C_.begin(),
                 [](double a, double b) { return std::abs(a - b) <= 1e-12; }))
    return;  // rigid on the vehicle: the same model, geoms and pose in the camera frame as the frame before
  own_model_ = m;
  own_geoms_ = geoms;
  own_pose_C_.assign(pose.begin(), pose.begin() + static_cast<std::ptrdiff_t>(size));
  const mjtNum origin[3] = {0.0, 0.0, 0.0};
  for (std::size_t i = 0; i < rays_C_.size(); ++i) {
    double best = -1.0;
    std::size_t hit = 0;
    for (std::size_t k = 0; k < count; ++k) {
      const int g = geoms[k];
      const double r = mju_rayGeom(own_pose_C_.data() + 12 * k, own_pose_C_.data() + 12 * k + 3, m->geom_size + 3 * g,
                                   origin, rays_C_[i].data(), m->geom_type[g]);
      if (r >= 0.0 && (best < 0.0 || r < best)) best = r, hit = k;
    }
    own_range_m_[i] = best;
    own_grazing_[i] = 0;
    if (best >= 0.0 && params_.grazing_min_cos > 0.0) {
      const Eigen::Map<const Vector3> p_CG(own_pose_C_.data() + 12 * hit);
      const Eigen::Map<const RowMajor3> R_CG(own_pose_C_.data() + 12 * hit + 3);
      const int g = geoms[hit];
      const Vector3 n_C =
          R_CG * localNormal(m->geom_type[g], m->geom_size + 3 * g, R_CG.transpose() * (best * rays_C_[i] - p_CG));
      own_grazing_[i] = !n_C.isZero() && std::abs(n_C.dot(rays_C_[i])) < params_.grazing_min_cos ? 1 : 0;
    }
  }
}

bool TofRaycaster::collectScene(const Frame& f) {
  const mjModel* m = f.m;
  scene_.clear();
  for (int g = 0; g < m->ngeom; ++g) {  // what mj_ray eliminates with no geomgroup and flg_static 1
    if (m->geom_bodyid[g] == f.exclude_body) continue;
    const int material = m->geom_matid[g];
    if ((material < 0 ? m->geom_rgba[4 * g + 3] : m->mat_rgba[4 * material + 3]) == 0.0f) continue;  // invisible
    if (m->geom_type[g] == mjGEOM_MESH || m->geom_type[g] == mjGEOM_HFIELD) return false;
    const Eigen::Map<const Vector3> p_WG(f.d->geom_xpos + 3 * g);
    const Eigen::Map<const RowMajor3> R_WG(f.d->geom_xmat + 9 * g);
    SceneGeom s;
    s.id = g;
    s.type = m->geom_type[g];
    s.size = m->geom_size + 3 * g;
    s.R_GC = R_WG.transpose() * f.R_WC;
    s.o_G = R_WG.transpose() * (f.p_WC - p_WG);
    scene_.push_back(s);
  }
  return true;
}

double TofRaycaster::castScene(const Frame& f, const Vector3& r_C, int* geom, double* abs_cos) const {
  double best = -1.0;
  const double kParallel = mjMINVAL;  // a ray this close to parallel to a face's plane misses the face
  for (const SceneGeom& s : scene_) {
    const Vector3 d = s.R_GC * r_C;  // the ray in the geom's frame, from o_G
    const Vector3& o = s.o_G;
    double x = -1.0, c = std::numeric_limits<double>::quiet_NaN();
    if (s.type == mjGEOM_PLANE) {  // the front (+z) side only; a size > 0 bounds it
      if (!(d.z() < -kParallel)) continue;
      x = -o.z() / d.z();
      if (x < 0.0) continue;
      if ((s.size[0] > 0.0 && std::abs(o.x() + x * d.x()) > s.size[0]) ||
          (s.size[1] > 0.0 && std::abs(o.y() + x * d.y()) > s.size[1]))
        continue;
      c = -d.z();
    } else if (s.type == mjGEOM_BOX) {  // slabs: entry at the latest near face, exit at the earliest far face
      double t_in = -std::numeric_limits<double>::infinity(), t_out = std::numeric_limits<double>::infinity();
      int face_in = -1, face_out = -1;
      bool miss = false;
      for (int k = 0; k < 3 && !miss; ++k) {
        if (std::abs(d[k]) <= kParallel) {
          miss = std::abs(o[k]) > s.size[k];
          continue;
        }
        double t1 = (-s.size[k] - o[k]) / d[k], t2 = (s.size[k] - o[k]) / d[k];
        if (t1 > t2) std::swap(t1, t2);
        if (t1 > t_in) t_in = t1, face_in = k;
        if (t2 < t_out) t_out = t2, face_out = k;
      }
      if (miss || t_in > t_out || t_out < 0.0) continue;
      const int face = t_in >= 0.0 ? face_in : face_out;  // from inside the box: where the ray leaves it
      x = t_in >= 0.0 ? t_in : t_out;
      c = std::abs(d[face]);
    } else {
      const Vector3 dir_W = f.R_WC * r_C;
      x = mju_rayGeom(f.d->geom_xpos + 3 * s.id, f.d->geom_xmat + 9 * s.id, s.size, f.p_WC.data(), dir_W.data(),
                      s.type);
      if (x < 0.0) continue;
    }
    if (best < 0.0 || x < best) best = x, *geom = s.id, *abs_cos = c;  // the first of equal hits, as mj_ray
  }
  return best;
}

void TofRaycaster::castRays(const Frame& f, std::size_t begin, std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) {
    int geom = -1;
    double abs_cos = std::numeric_limits<double>::quiet_NaN();
    double range;
    if (scene_cast_here_) {
      range = castScene(f, rays_C_[i], &geom, &abs_cos);
    } else {
      const Vector3 dir_W = f.R_WC * rays_C_[i];
      range = mj_ray(f.m, f.d, f.p_WC.data(), dir_W.data(), nullptr, 1, f.exclude_body, &geom);
    }
    if (!own_range_m_.empty()) {  // the tool arm or tip in front of the scene
      const double own = own_range_m_[i];
      if (own >= 0.0 && (range < 0.0 || own < range)) {
        true_range_m_[i] = own_grazing_[i] ? -1.0 : own;
        continue;
      }
    }
    if (range < 0.0 || geom < 0) {
      true_range_m_[i] = -1.0;
      continue;
    }
    if (params_.grazing_min_cos > 0.0 &&
        (std::isnan(abs_cos) ? grazing(f, geom, range, f.R_WC * rays_C_[i]) : abs_cos < params_.grazing_min_cos)) {
      true_range_m_[i] = -1.0;
      continue;
    }
    true_range_m_[i] = range;
  }
}

bool TofRaycaster::grazing(const Frame& f, int geom, double range, const Vector3& dir_W) const {
  const Vector3 n_W = geomSurfaceNormal_W(f.m, f.d, geom, f.p_WC + range * dir_W);
  return !n_W.isZero() && std::abs(n_W.dot(dir_W)) < params_.grazing_min_cos;  // no normal known: kept
}

double TofRaycaster::mixingNeighbour(int u, int v, double r) const {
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
  return std::abs(r_n - r) > params_.flying_pixel_depth_jump_m ? r_n : r;
}

int TofRaycaster::measure(std::size_t begin, std::size_t end) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const int w = params_.width_px;
  int returns = 0;
  for (std::size_t i = begin; i < end; ++i) {
    double range = true_range_m_[i];
    PixelStream rng{frame_key_ + static_cast<std::uint64_t>(i) * kPixelStride};  // pixel i's own stream
    if (range >= 0.0 && params_.flying_pixel_depth_jump_m > 0.0) {
      const double r_n = mixingNeighbour(static_cast<int>(i) % w, static_cast<int>(i) / w, range);
      if (r_n != range) range = std::min(range, r_n) + rng.uniform() * std::abs(r_n - range);
    }
    if (range < 0.0 || range < params_.range_min_m || range > params_.range_max_m) {
      points_[i] = Eigen::Vector3f(nan, nan, nan);
      continue;
    }
    double measured = range * (1.0 + params_.depth_noise_rel * rng.normal());
    if (params_.outlier_fraction > 0.0 && rng.uniform() < params_.outlier_fraction)
      measured = params_.range_min_m + rng.uniform() * (params_.range_max_m - params_.range_min_m);
    points_[i] = (measured * rays_C_[i]).cast<float>();
    ++returns;
  }
  return returns;
}

int TofRaycaster::cast(const mjModel* m, const mjData* d, int exclude_body, const Vector3& p_WC, const Matrix3& R_WC) {
  frame_key_ = mix64(seed_key_ ^ mix64(frame_ + 1));
  if (params_.see_own_body) updateOwnBody(m, d, exclude_body, p_WC, R_WC);
  const Frame f{m, d, exclude_body, p_WC, R_WC};
  if (scene_.capacity() < static_cast<std::size_t>(m->ngeom)) scene_.reserve(static_cast<std::size_t>(m->ngeom));
  scene_cast_here_ = collectScene(f);
  int returns;
  if (helpers_) {
    returns = helpers_->run(f);
  } else {
    castRays(f, 0, rays_C_.size());
    returns = measure(0, rays_C_.size());
  }
  ++frame_;
  return returns;
}

}  // namespace omav_inspection
