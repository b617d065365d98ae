// SPDX-License-Identifier: BSD-3-Clause
// One instance per process: libomav_chain_queue is linked by the flight and the sim nodelets alike.
#include "chain_queue.h"

namespace omav_inspection {

std::shared_ptr<ChainQueue> ChainQueue::acquire(Kind kind) {
  static std::mutex mutex;
  static std::weak_ptr<ChainQueue> current[2];  // one of each kind per process while anyone holds it
  std::lock_guard<std::mutex> lock(mutex);
  std::shared_ptr<ChainQueue> q = current[kind].lock();
  if (!q) {
    q.reset(new ChainQueue());
    current[kind] = q;
  }
  return q;
}

ChainQueue::ChainQueue() : thread_([this] { spin(); }) {}

ChainQueue::~ChainQueue() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    running_ = false;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

ChainQueue::Adoption::Adoption(ChainQueue* q) : q_(q) {
  std::lock_guard<std::mutex> lock(q_->mutex_);
  ++q_->adoptions_;
}

ChainQueue::Adoption::~Adoption() {
  {
    std::lock_guard<std::mutex> lock(q_->mutex_);
    --q_->adoptions_;
  }
  q_->cv_.notify_all();
}

void ChainQueue::spin() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (running_) {
    if (adoptions_ > 0) {
      cv_.wait(lock, [this] { return !running_ || adoptions_ == 0; });
      continue;
    }
    lock.unlock();
    // callOne returns at once while callbacks are queued (a stage's publish queued the next one), else after at
    // most 10 ms, so an adoption or the end is seen within 10 ms.
    queue_.callOne(ros::WallDuration(0.01));
    lock.lock();
  }
}

}  // namespace omav_inspection
