// SPDX-License-Identifier: BSD-3-Clause
// ChainQueue (nodelets/chain_queue.h): one queue of each kind per process; its own thread serves it unless adopted,
// and then only the adopter's serve() runs its callbacks, on the adopter's thread; the thread serves again once the
// adoption ends. No ROS master: the callbacks are put on the queue directly.
#include <gtest/gtest.h>
#include <ros/callback_queue_interface.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <thread>

#include "../nodelets/chain_queue.h"

namespace omav_inspection {
namespace {

// Records the thread it ran on.
class Recorder : public ros::CallbackInterface {
 public:
  CallResult call() override {
    ran_on = std::this_thread::get_id();
    ran = true;
    return Success;
  }
  std::atomic<bool> ran{false};
  std::thread::id ran_on;
};

bool waitFor(const std::atomic<bool>& flag, double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!flag && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return flag;
}

TEST(ChainQueue, OnePerKindPerProcess) {
  const auto a = ChainQueue::acquire(ChainQueue::kControl), b = ChainQueue::acquire(ChainQueue::kControl);
  const auto c = ChainQueue::acquire(ChainQueue::kBeside);
  EXPECT_EQ(a.get(), b.get());
  EXPECT_NE(a.get(), c.get());
}

TEST(ChainQueue, ItsThreadServesUnlessAdopted) {
  const auto q = ChainQueue::acquire(ChainQueue::kControl);
  auto before = boost::make_shared<Recorder>();
  q->queue()->addCallback(before, 1);
  ASSERT_TRUE(waitFor(before->ran, 2.0)) << "the queue's own thread did not run a callback";
  EXPECT_NE(before->ran_on, std::this_thread::get_id());

  {
    const auto adoption = q->adopt();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));  // the thread's last wait ends within 10 ms
    auto adopted = boost::make_shared<Recorder>();
    q->queue()->addCallback(adopted, 2);
    EXPECT_FALSE(waitFor(adopted->ran, 0.2)) << "the queue's thread ran a callback while adopted";
    q->serve(ros::WallDuration(0.1));
    ASSERT_TRUE(adopted->ran) << "serve() did not run the queued callback";
    EXPECT_EQ(adopted->ran_on, std::this_thread::get_id()) << "serve() ran it on another thread";
  }

  auto after = boost::make_shared<Recorder>();
  q->queue()->addCallback(after, 3);
  ASSERT_TRUE(waitFor(after->ran, 2.0)) << "the queue's thread did not take over again after the adoption";
  EXPECT_NE(after->ran_on, std::this_thread::get_id());
}

TEST(ChainQueue, ServeRunsWhatCallbacksQueueWithoutWaking) {
  // A stage's callback queues the next stage's: one serve loop runs the whole chain on the adopter's thread.
  const auto q = ChainQueue::acquire(ChainQueue::kControl);
  const auto adoption = q->adopt();
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  auto last = boost::make_shared<Recorder>();
  struct Stage : ros::CallbackInterface {
    Stage(ros::CallbackQueueInterface* queue, ros::CallbackInterfacePtr next) : queue_(queue), next_(next) {}
    CallResult call() override {
      queue_->addCallback(next_, 4);
      return Success;
    }
    ros::CallbackQueueInterface* queue_;
    ros::CallbackInterfacePtr next_;
  };
  ros::CallbackInterfacePtr chain = last;
  for (int i = 0; i < 3; ++i) chain = boost::make_shared<Stage>(q->queue(), chain);
  q->queue()->addCallback(chain, 4);
  for (int i = 0; i < 10 && !last->ran; ++i) q->serve(ros::WallDuration(0.01));
  ASSERT_TRUE(last->ran);
  EXPECT_EQ(last->ran_on, std::this_thread::get_id());
}

}  // namespace
}  // namespace omav_inspection
