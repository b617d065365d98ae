// SPDX-License-Identifier: BSD-3-Clause
// Wiring of the allocator nodelet, on sim time driven by this node's /clock: answers a wrench with the core's
// 12 + 6 values and the same stamp; drops a NaN wrench (no actuator message, wrench_invalid + 1), a
// mis-framed one (wrench_frame + 1) and one whose stamp repeats the last (wrench_repeated + 1).
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/WrenchStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>

#include "../nodelets/ros_conversions.h"  // toMsg, as the nodelets convert
#include "omav_inspection/Actuators.h"
#include "omav_inspection/allocation/allocator.h"
#include "ros_test_helpers.h"

namespace omav_inspection {
namespace {

class AllocatorWiring : public ::testing::Test {
 protected:
  void SetUp() override {
    clock_ = std::make_unique<test::SimClock>(nh_, ros::Time(1000.0).toNSec());
    wrench_pub_ = nh_.advertise<geometry_msgs::WrenchStamped>("command/wrench", 10);
    actuators_sub_ = nh_.subscribe("command/actuators", 10, &AllocatorWiring::onActuators, this);
    applied_sub_ = nh_.subscribe("wrench_applied", 10, &AllocatorWiring::onApplied, this);
    diag_sub_ = nh_.subscribe("/diagnostics", 10, &AllocatorWiring::onDiagnostics, this);
    ASSERT_TRUE(waitFor(
        [&] {
          return wrench_pub_.getNumSubscribers() > 0 && actuators_sub_.getNumPublishers() > 0 &&
                 applied_sub_.getNumPublishers() > 0;
        },
        20.0))
        << "allocator nodelet did not come up";
    ros::WallDuration(0.2).sleep();  // a connection counted on one side may still be finishing on the other
  }

  template <typename Pred>
  bool waitFor(Pred pred, double timeout_s) {
    return test::waitFor(pred, timeout_s);
  }

  // The allocator reports on ROS time (diagnostic_period 1 ms here): move the clock on while waiting for a
  // report; the wrench stamps stay within inputs.command_max_age_s of it.
  template <typename Pred>
  bool waitForReport(Pred pred, double timeout_s) {
    return clock_->advanceUntil(pred, timeout_s);
  }

  // The clock first (a wrench stamped ahead of the allocator's clock by > inputs.max_future_s is refused).
  void publish(const Wrench& w, const ros::Time& stamp, const std::string& frame = "base_link") {
    clock_->set(static_cast<std::int64_t>(stamp.toNSec()));
    ros::WallDuration(0.05).sleep();
    geometry_msgs::WrenchStamped m;
    m.header.stamp = stamp;
    m.header.frame_id = frame;
    m.wrench = toMsg(w);
    wrench_pub_.publish(m);
  }

  void onActuators(const Actuators::ConstPtr& m) {
    actuators_ = *m;
    ++actuator_count_;
  }
  void onApplied(const geometry_msgs::WrenchStamped::ConstPtr& m) { applied_ = *m; }
  void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
    for (const auto& s : m->status) {
      if (s.name.find("allocation") == std::string::npos) continue;
      for (const auto& kv : s.values)
        if (kv.key == "wrench_invalid")
          dropped_nonfinite_ = std::stoi(kv.value);
        else if (kv.key == "wrench_frame")
          dropped_frame_ = std::stoi(kv.value);
        else if (kv.key == "wrench_repeated")
          dropped_repeated_ = std::stoi(kv.value);
    }
  }

  ros::NodeHandle nh_;
  ros::Publisher wrench_pub_;
  std::unique_ptr<test::SimClock> clock_;
  ros::Subscriber actuators_sub_, applied_sub_, diag_sub_;
  std::optional<Actuators> actuators_;
  std::optional<geometry_msgs::WrenchStamped> applied_;
  int actuator_count_ = 0;
  int dropped_nonfinite_ = -1;
  int dropped_frame_ = -1;
  int dropped_repeated_ = -1;
};

TEST_F(AllocatorWiring, AnswersAWrenchWithTheCoresValuesAndDropsBadOnes) {
  std::string path;
  ASSERT_TRUE(ros::NodeHandle("~").getParam("vehicle_config", path));
  const VehicleModel vehicle = loadVehicleModel(path);
  Allocator core(vehicle, Allocator::Params{});

  // 1) A feasible wrench near hover, first message (dt = nominal 4 ms in both).
  Wrench w;
  w << 2.0, -1.0, 47.0, 0.1, -0.2, 0.3;
  const ros::Time stamp(1000.0);
  publish(w, stamp);
  ASSERT_TRUE(waitFor([&] { return actuators_.has_value() && applied_.has_value(); }, 5.0));
  const AllocationResult expected = core.allocate(w, 0.004);
  ASSERT_EQ(actuators_->angular_velocities.size(), 12u);
  ASSERT_EQ(actuators_->angles.size(), 6u);
  for (int i = 0; i < kNumRotors; ++i)
    EXPECT_NEAR(actuators_->angular_velocities[i], expected.command.rotor_speed_rad_s[i], 1e-9) << "rotor " << i;
  for (int g = 0; g < kNumGroups; ++g) EXPECT_NEAR(actuators_->angles[g], expected.command.tilt_rad[g], 1e-12);
  EXPECT_EQ(actuators_->header.stamp, stamp);
  EXPECT_EQ(applied_->header.stamp, stamp);
  EXPECT_EQ(applied_->header.frame_id, "base_link");

  // Wait for a diagnostics snapshot before the bad input, to measure the increment.
  ASSERT_TRUE(waitForReport([&] { return dropped_nonfinite_ >= 0; }, 5.0));
  const int nonfinite_before = dropped_nonfinite_;
  const int frame_before = dropped_frame_;

  // 2) A NaN wrench: no actuator message within 0.5 s, the drop counter rises by exactly one.
  const int count_before = actuator_count_;
  Wrench bad = w;
  bad[4] = std::numeric_limits<double>::quiet_NaN();
  publish(bad, ros::Time(1000.004));
  EXPECT_FALSE(waitFor([&] { return actuator_count_ > count_before; }, 0.5)) << "a NaN wrench reached the actuators";
  EXPECT_TRUE(waitForReport([&] { return dropped_nonfinite_ == nonfinite_before + 1; }, 3.0))
      << "dropped_nonfinite " << dropped_nonfinite_ << " (before " << nonfinite_before << ")";

  // 3) A wrench in the wrong frame is dropped too.
  publish(w, ros::Time(1000.008), "world");
  EXPECT_FALSE(waitFor([&] { return actuator_count_ > count_before; }, 0.5))
      << "a mis-framed wrench reached the actuators";
  EXPECT_TRUE(waitForReport([&] { return dropped_frame_ == frame_before + 1; }, 3.0));

  // 4) The same stamp as the last answered wrench: a repeat never produces a command.
  const int repeated_before = dropped_repeated_;
  publish(w, stamp);
  EXPECT_FALSE(waitFor([&] { return actuator_count_ > count_before; }, 0.5)) << "a repeated stamp was answered";
  EXPECT_TRUE(waitForReport([&] { return dropped_repeated_ == repeated_before + 1; }, 3.0));

  // 5) The allocator still answers afterwards, with its state unchanged by the dropped messages.
  publish(w, ros::Time(1000.012));
  ASSERT_TRUE(waitFor([&] { return actuator_count_ > count_before; }, 5.0));
  const AllocationResult next = core.allocate(w, 0.012);
  for (int g = 0; g < kNumGroups; ++g) EXPECT_NEAR(actuators_->angles[g], next.command.tilt_rad[g], 1e-12);
}

}  // namespace
}  // namespace omav_inspection

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "rostest_allocator");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
