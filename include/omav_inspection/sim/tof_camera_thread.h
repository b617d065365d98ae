// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <mujoco/mujoco.h>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>

#include "omav_inspection/common/types.h"
#include "omav_inspection/sim/tof_raycaster.h"

namespace omav_inspection {

// The plant's ToF camera with its latency (TofRaycasterParams::latency_s): a frame is exposed at sim time t with the
// scene as it is then, cast on a thread of its own while the plant steps on, and due for delivery at t + latency_s.
// The cast leaves the plant's own thread free for the chain (issue 18: in lockstep the cast on that thread bounded
// the stack at about 4x real time). At most one frame is in flight.
// expose() copies the joint positions and mocap poses; the camera's thread computes the geom poses from them
// (mj_kinematics on its own mjData), so the scene is that of the instant of qpos, the instant of the camera pose the
// plant computes from qpos. (The plant's own geom poses are those of its last physics step's start, one step older:
// MuJoCo computes the kinematics before it integrates.) The frame is the one TofRaycaster::cast() gives on an
// mjData whose kinematics were computed from that qpos: same seed, same number of frames before it.
// Used from one thread (the plant's); the cast thread only casts.
class TofCameraThread {
 public:
  // `m` must outlive this; the cast reads it concurrently with the plant (mjModel is not written while stepping).
  TofCameraThread(const TofRaycasterParams& params, std::uint64_t seed, const mjModel* m);
  ~TofCameraThread();
  TofCameraThread(const TofCameraThread&) = delete;
  TofCameraThread& operator=(const TofCameraThread&) = delete;

  // Starts a frame at sim time t_s of the scene in `d`'s qpos and mocap poses, the camera at p_WC, R_WC. Requires
  // !inFlight().
  void expose(const mjData* d, int exclude_body, const Vector3& p_WC, const Matrix3& R_WC, double t_s);
  bool inFlight() const { return in_flight_; }
  double exposedAt_s() const { return exposed_at_s_; }                   // [s] sim time of the frame in flight
  double dueAt_s() const { return exposed_at_s_ + params().latency_s; }  // [s] when it may be delivered
  // Waits for the frame in flight to be cast and takes it (no longer in flight): its points, valid until the next
  // expose(). Requires inFlight().
  const TofRaycaster& collect();

  const TofRaycasterParams& params() const { return raycaster_.params(); }  // const after construction
  // Counters (any thread may read them).
  std::uint64_t framesCollected() const { return collected_; }
  std::uint64_t collectsThatWaited() const { return waited_; }  // the cast was not done at collect()
  double collectWaitWall_s() const { return wait_wall_s_; }     // [s] of wall time spent waiting in collect()

 private:
  void serve();

  const mjModel* model_;
  TofRaycaster raycaster_;
  std::unique_ptr<mjData, void (*)(mjData*)> data_;  // the exposed frame's qpos and mocap poses, and its kinematics
  int exclude_body_ = -1;
  Vector3 p_WC_ = Vector3::Zero();
  Matrix3 R_WC_ = Matrix3::Identity();
  double exposed_at_s_ = 0.0;
  bool in_flight_ = false;  // the plant's thread only
  std::atomic<std::uint64_t> collected_{0}, waited_{0};
  std::atomic<double> wait_wall_s_{0.0};

  std::mutex mutex_;
  std::condition_variable cv_;
  bool job_ = false;   // under mutex_: a frame to cast
  bool done_ = false;  // under mutex_: it is cast
  bool stop_ = false;  // under mutex_
  std::thread thread_;
};

}  // namespace omav_inspection
