// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "omav_inspection/common/types.h"

namespace omav_inspection {

// pmd picoflexx-like time-of-flight camera (Section IV-D): organised 224 x 171 cloud, 62 x 45 deg.
// The artefacts below default to 0 / false (disabled: an ideal camera with range noise only, as before
// issue 10); config/plant.yaml sets realistic values.
struct TofRaycasterParams {
  int width_px = 224;             // [px]
  int height_px = 171;            // [px]
  double fov_x_deg = 62.0;        // [deg] full horizontal field of view (along x_tof = x_t)
  double fov_y_deg = 45.0;        // [deg] full vertical field of view (along y_tof = y_t)
  double range_min_m = 0.1;       // [m] radial distance; nearer returns are NaN
  double range_max_m = 4.0;       // [m] radial distance; farther returns are NaN
  double depth_noise_rel = 0.01;  // [-] 1-sigma range noise relative to the range
  double rate_hz = 45.0;          // [Hz] frame rate (the caller schedules casts)
  // [m] mixed ("flying") pixels: a pixel whose true range differs from one of its 4-neighbours' by more than
  // this returns a range drawn uniformly between the nearer (foreground) and the farther (background) of the
  // two, along its own ray. 0: disabled.
  double flying_pixel_depth_jump_m = 0.0;
  double outlier_fraction = 0.0;  // [-] fraction of valid returns replaced by a range ~ U[range_min, range_max]
  // [-] no return where |cos(ray, surface normal)| is below this (the reflected amplitude is too weak).
  // 0: disabled. 0.1 is 84.3 deg incidence.
  double grazing_min_cos = 0.0;
  bool see_own_body = false;  // true: the rays also hit the vehicle's tool arm and tool tip (kTofVisibleOwnGeoms)
  // [s] from a frame's exposure (its stamp, the scene it shows) to the cloud reaching the stack, in [0, 1 / rate_hz]
  // (at most one frame in flight). Applied by the plant (plant_sim_nodelet), not by cast(). 0: at once.
  double latency_s = 0.0;
  // Simulation only, not the camera: threads that cast one frame (the caller's and cast_threads - 1 helpers), in
  // [1, 16]. A frame is the same for any count (the noise of a pixel does not depend on which thread draws it).
  int cast_threads = 1;
  void validate() const;  // throws std::invalid_argument naming the field and value
};

// The vehicle geoms the camera sees when see_own_body is set: the MJCF builder's tool arm and tool tip sphere
// (sim/mjcf_builder.h). The hull (the camera sits on its rim), the rotor groups (their geoms are spheres
// enclosing the spinning discs, not a surface a camera sees) and the landing gear are not seen.
constexpr std::array<const char*, 2> kTofVisibleOwnGeoms = {"tool_arm", "tool_tip"};

// Pinhole intrinsics of the ray-caster in the ROS / OpenCV convention (sensor_msgs/CameraInfo, REP 104): the
// centre of pixel (u, v) is at image coordinates (u, v), so a point (x, y, z) of the tof frame projects to
// u = fx x / z + cx, v = fy y / z + cy with
//   fx = (width / 2) / tan(fov_x / 2), fy = (height / 2) / tan(fov_y / 2), cx = (width - 1) / 2, cy = (height - 1) / 2,
// exactly the inverse of TofRaycaster::ray_C(u, v). No distortion.
struct PinholeIntrinsics {
  int width_px = 0, height_px = 0;  // [px]
  double fx = 0.0, fy = 0.0;        // [px] focal lengths
  double cx = 0.0, cy = 0.0;        // [px] principal point
};
PinholeIntrinsics tofIntrinsics(const TofRaycasterParams& params);

// Unit outward surface normal, world frame, of geom `geom` at the world point `point_W` on (or next to) its surface,
// from the geom's current pose in `d`: plane (local +z), sphere, capsule, cylinder (side or cap, whichever surface
// is nearer), box (the nearest face), ellipsoid (gradient). Zero for other types (mesh, hfield): no normal known.
Vector3 geomSurfaceNormal_W(const mjModel* m, const mjData* d, int geom, const Vector3& point_W);

// Ray-cast ToF camera. Pinhole model with its optical centre at the image centre: pixel (u, v), column u along
// +x_tof, row v along +y_tof, ray direction (x, y, 1) normalised with
//   x = tan(fov_x / 2) (2 (u + 0.5) / width - 1),  y = tan(fov_y / 2) (2 (v + 0.5) / height - 1)
// (pixel centres span the field of view symmetrically; tofIntrinsics() is its CameraInfo). Rays start at the
// camera position. The point of pixel (u, v) is at index v * width + u, in the tof frame (optical axis z), [m];
// NaN for no return.
// One frame, per pixel, in this order:
//  1. true range: mj_ray against the scene, ignoring the geoms of `exclude_body` (the vehicle); with see_own_body
//     also mju_rayGeom against the kTofVisibleOwnGeoms of `exclude_body`, the nearer hit wins. No hit: no return.
//  2. grazing (grazing_min_cos > 0): no return where |cos| between the ray and geomSurfaceNormal_W of the hit geom
//     at the hit point is below grazing_min_cos (geoms without a known normal are kept).
//  3. mixed pixels (flying_pixel_depth_jump_m > 0): with r the pixel's true range and r_n the 4-neighbour's true
//     range (pixels with a return after 2 only) differing most from r: if |r_n - r| > jump,
//     r = min(r, r_n) + w |r_n - r|, w ~ U(0, 1).
//  4. gate: r outside [range_min, range_max]: no return.
//  5. noise: r (1 + depth_noise_rel n), n ~ N(0, 1) (may leave the gate slightly).
//  6. outliers (outlier_fraction > 0): with probability outlier_fraction the return is replaced by a range
//     ~ U[range_min, range_max] along the same ray.
// Step 1 casts the scene's planes and boxes itself, in the camera frame (the ray's hit as mj_ray finds it: a plane
// from its front only and within its size if that is > 0, a box at the first face along the ray), other primitives
// with mju_rayGeom, and a scene with a mesh or a height field with mj_ray; |cos| of a plane's or box face's hit is
// then the ray's component along that face's axis.
// Random numbers: pixel i of frame k draws from its own stream, SplitMix64 started at a hash of (seed, k, i): a
// uniform per mixed pixel, one normal (ziggurat) per gated return, and for outlier_fraction > 0 one uniform per
// return and one more per outlier. A frame depends only on the seed, the number of frames cast since the
// constructor / reset() and the scene: not on the order in which, or the thread by which, pixels are cast.
// The rays against the tool arm and tip are cast once in the camera frame (they are rigid on the vehicle) and again
// only when their pose in the camera frame changes.
class TofRaycaster {
 public:
  TofRaycaster(const TofRaycasterParams& params, std::uint64_t seed);  // validates; preallocates every buffer

  void reset(std::uint64_t seed);

  ~TofRaycaster();
  TofRaycaster(const TofRaycaster&) = delete;
  TofRaycaster& operator=(const TofRaycaster&) = delete;

  // Casts one frame with the camera at p_WC, orientation R_WC (columns: tof axes in world). `d` must hold the geom
  // poses of that instant (mj_kinematics / mj_forward; of d, cast() reads geom_xpos and geom_xmat only). Writes
  // `points()`. No allocation; returns the number of returns. Not reentrant.
  int cast(const mjModel* m, const mjData* d, int exclude_body, const Vector3& p_WC, const Matrix3& R_WC);

  const std::vector<Eigen::Vector3f>& points() const { return points_; }
  const TofRaycasterParams& params() const { return params_; }
  PinholeIntrinsics intrinsics() const { return tofIntrinsics(params_); }
  // Unit ray of pixel (u, v) in the tof frame.
  const Vector3& ray_C(int u, int v) const { return rays_C_[static_cast<std::size_t>(v * params_.width_px + u)]; }
  // Frames cast since the constructor / reset().
  std::uint64_t frames() const { return frame_; }

 private:
  struct Frame;    // what one cast() shares with its helpers (the .cpp)
  struct Helpers;  // the cast_threads - 1 helper threads

  // Steps 1-2 for the pixels [begin, end): true_range_m_ (-1 for no return).
  void castRays(const Frame& f, std::size_t begin, std::size_t end);
  // Step 2 for a hit of scene geom `geom` at `range` along dir_W, where castScene() gives no |cos| (mj_ray's frames,
  // primitives other than planes and boxes): |cos| from geomSurfaceNormal_W below grazing_min_cos.
  bool grazing(const Frame& f, int geom, double range, const Vector3& dir_W) const;
  // The scene's geoms mj_ray would consider for this frame (not the vehicle's, not invisible), each in the camera
  // frame; false if one of them is a mesh or a height field (then mj_ray casts the frame).
  bool collectScene(const Frame& f);
  // Step 1 against scene_ for the unit ray r_C of the tof frame: the nearest hit's range (-1: none), its geom and
  // |cos| of the incidence (NaN: not known here, ask grazing()).
  double castScene(const Frame& f, const Vector3& r_C, int* geom, double* abs_cos) const;
  // Steps 3-6 for the pixels [begin, end): points_; returns their number of returns.
  int measure(std::size_t begin, std::size_t end);
  // Step 3 for pixel (u, v) with true range r >= 0: the 4-neighbour's true range differing most from r if it differs
  // by more than flying_pixel_depth_jump_m (a mixed pixel), else r.
  double mixingNeighbour(int u, int v, double r) const;
  // The tool arm and tip (see_own_body): their ranges and grazing verdicts per pixel, re-cast when their pose in
  // the camera frame has changed.
  void updateOwnBody(const mjModel* m, const mjData* d, int exclude_body, const Vector3& p_WC, const Matrix3& R_WC);

  TofRaycasterParams params_;
  std::vector<Vector3> rays_C_;          // unit rays, tof frame
  std::vector<double> true_range_m_;     // [m] steps 1-2 of the current frame, -1: no return
  std::vector<Eigen::Vector3f> points_;  // [m] output, tof frame
  // see_own_body: per pixel the nearest hit of the tool arm or tip [m] (-1: none) and whether it is grazing; the
  // geoms' poses in the camera frame they were cast for (within 1e-12).
  std::vector<double> own_range_m_;
  std::vector<char> own_grazing_;
  std::vector<double> own_pose_C_;
  const mjModel* own_model_ = nullptr;  // the model and geoms they were cast for
  std::array<int, kTofVisibleOwnGeoms.size()> own_geoms_{};
  std::uint64_t seed_key_ = 0;   // hash of the seed
  std::uint64_t frame_ = 0;      // frames cast since reset
  std::uint64_t frame_key_ = 0;  // hash of (seed, frame) of the frame being cast
  // A scene geom in the camera frame: x_G = R_GC x_C + o_G; planes and boxes are cast here, any other primitive by
  // mju_rayGeom in the world frame.
  struct SceneGeom {
    int id = -1;
    int type = 0;
    const mjtNum* size = nullptr;
    Eigen::Matrix3d R_GC;
    Vector3 o_G;
  };
  std::vector<SceneGeom> scene_;  // this frame's, preallocated (ngeom) on the first cast
  bool scene_cast_here_ = true;   // this frame: scene_ (true) or mj_ray (a mesh or height field in the scene)
  std::unique_ptr<Helpers> helpers_;
};

}  // namespace omav_inspection
