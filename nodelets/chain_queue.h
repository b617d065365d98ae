// SPDX-License-Identifier: BSD-3-Clause
// The flight chain's own callback queue. The chain odometry -> WrenchEstimator -> wrench_estimate ->
// ImpedanceController -> command/wrench -> Allocator -> command/actuators (+ wrench_applied back to the estimator)
// is serial: each stage waits for the one before. On the nodelet manager's queues every hand-off costs two thread
// wake-ups (the manager's dispatch thread, then a worker), and on the 2-core development VM one wake-up of an idle
// thread costs about 50 us at the median and 400 us at the 99th percentile (bench/chain_bench.py measures the
// chain). Here the chain's subscriptions share one queue per process, served by one thread: a stage's publish
// queues the next stage's callback while that thread is still running, so it goes on without sleeping.
//
// In lockstep the plant adopts the queue (adopt()): its own thread then serves it while it waits for the
// actuators of the sample it just published (serve()), and the chain's thread stands by. The whole chain then
// runs on the plant's thread with no wake-up at all, in one deterministic order (the order the callbacks were
// queued), and the wrench_applied of a sample is through the estimator before the next odometry goes out.
//
// What is on it: the estimator's odometry and wrench_applied, the controller's odometry and wrench_estimate, the
// allocator's command/wrench and odometry, and (lockstep) the plant's command/actuators; what runs beside the chain
// at the sample rate is on a second one (kBeside). Everything else of those nodelets (set points, trajectories,
// tares, NDT readings, clouds, services, timers, diagnostics) stays on the manager's queues, as before; their state
// is under their own mutexes either way. A standalone nodelet (nodelet standalone) has the queues of its process.
//
// Lifetime: the first acquire() starts the thread, the last holder's release joins it. A nodelet holds the
// shared_ptr in a member declared before its subscribers, so they are shut down (their pending callbacks removed,
// a running one waited for) before the queue can go. And its destructor shuts its subscribers down before anything
// else: the nodelet framework disables a nodelet's own queues before it destroys the nodelet, but not this one, whose
// thread (or the adopting plant's) may be inside a callback while the members it uses are destroyed: members
// declared after the subscribers (mutexes, state) go first. Without this, a recorded lockstep run ended with
// "malloc(): unsorted double linked list corrupted" as roslaunch unloaded the nodelets (no bag was closed) in about
// one test_record_replay_py run in three.
#pragma once
#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>

namespace omav_inspection {

class ChainQueue {
 public:
  // kControl: the chain itself. kBeside: the per-sample subscriptions of what runs beside it (the surface
  // planner's odometry, wrench_estimate and surface/estimate, the frame publisher's odometry, the joint states'
  // actuators, and in lockstep the plant's awaited answers): its own thread, so on the vehicle a planner's update
  // never delays the control chain; in lockstep the plant serves both.
  enum Kind { kControl = 0, kBeside = 1 };
  static std::shared_ptr<ChainQueue> acquire(Kind kind = kControl);
  ~ChainQueue();
  ChainQueue(const ChainQueue&) = delete;
  ChainQueue& operator=(const ChainQueue&) = delete;

  // A node handle like `nh` (its namespace and remappings) whose subscriptions run on this queue.
  ros::NodeHandle handle(const ros::NodeHandle& nh) {
    ros::NodeHandle h(nh);
    h.setCallbackQueue(&queue_);
    return h;
  }

  // While an Adoption lives, the chain's own thread serves nothing (within 10 ms: it may be in one last wait) and
  // its holder must call serve() whenever it waits for the chain.
  class Adoption {
   public:
    explicit Adoption(ChainQueue* q);
    ~Adoption();
    Adoption(const Adoption&) = delete;
    Adoption& operator=(const Adoption&) = delete;

   private:
    ChainQueue* q_;
  };
  std::unique_ptr<Adoption> adopt() { return std::make_unique<Adoption>(this); }

  // Runs every queued callback on the calling thread, waiting up to `timeout` for the first one.
  void serve(ros::WallDuration timeout) { queue_.callAvailable(timeout); }

  // The queue itself (test_chain_queue adds callbacks to it directly).
  ros::CallbackQueueInterface* queue() { return &queue_; }

 private:
  ChainQueue();
  void spin();

  ros::CallbackQueue queue_;
  std::mutex mutex_;
  std::condition_variable cv_;
  int adoptions_ = 0;  // under mutex_
  bool running_ = true;
  std::thread thread_;  // last: started once the rest exists
};

}  // namespace omav_inspection
