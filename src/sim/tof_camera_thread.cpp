// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/sim/tof_camera_thread.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>

namespace omav_inspection {

TofCameraThread::TofCameraThread(const TofRaycasterParams& params, std::uint64_t seed, const mjModel* m)
    : model_(m), raycaster_(params, seed), data_(mj_makeData(m), mj_deleteData) {
  if (!data_) throw std::runtime_error("tof camera: mj_makeData failed");
  thread_ = std::thread(&TofCameraThread::serve, this);
}

TofCameraThread::~TofCameraThread() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void TofCameraThread::expose(const mjData* d, int exclude_body, const Vector3& p_WC, const Matrix3& R_WC, double t_s) {
  if (in_flight_) throw std::logic_error("tof camera: expose() with a frame in flight");
  {
    std::lock_guard<std::mutex> lock(mutex_);  // the cast thread is idle: nothing in flight
    std::copy(d->qpos, d->qpos + model_->nq, data_->qpos);
    std::copy(d->mocap_pos, d->mocap_pos + 3 * model_->nmocap, data_->mocap_pos);
    std::copy(d->mocap_quat, d->mocap_quat + 4 * model_->nmocap, data_->mocap_quat);
    exclude_body_ = exclude_body;
    p_WC_ = p_WC;
    R_WC_ = R_WC;
    job_ = true;
    done_ = false;
  }
  cv_.notify_all();
  exposed_at_s_ = t_s;
  in_flight_ = true;
}

const TofRaycaster& TofCameraThread::collect() {
  if (!in_flight_) throw std::logic_error("tof camera: collect() with no frame in flight");
  std::unique_lock<std::mutex> lock(mutex_);
  if (!done_) {
    const auto start = std::chrono::steady_clock::now();
    cv_.wait(lock, [this] { return done_; });
    ++waited_;
    wait_wall_s_ = wait_wall_s_ + std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  done_ = false;
  in_flight_ = false;
  ++collected_;
  return raycaster_;
}

void TofCameraThread::serve() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    cv_.wait(lock, [this] { return stop_ || job_; });
    if (stop_) return;
    job_ = false;
    lock.unlock();  // expose() writes the job only while nothing is in flight, i.e. not during this cast
    mj_kinematics(model_, data_.get());  // the geom poses of the exposed qpos
    raycaster_.cast(model_, data_.get(), exclude_body_, p_WC_, R_WC_);
    lock.lock();
    done_ = true;
    cv_.notify_all();
  }
}

}  // namespace omav_inspection
