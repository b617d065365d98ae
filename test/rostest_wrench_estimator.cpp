// SPDX-License-Identifier: BSD-3-Clause
// Wiring of the wrench estimator nodelet. The test node plays the plant (odometry, at rest, stamps 4 ms apart
// from 100 s) and the allocator (wrench_applied of each sample, read by the estimator with the next one), and
// mirrors every accepted sample into a core WrenchEstimator to know the exact answer. It checks:
//   - one wrench_estimate per odometry sample, with its stamp, in base_link; ~0 at hover;
//   - a constant external force (+5 N along x_b) is found as the first-order rise of Eq. (3);
//   - NaN and mis-framed odometry are dropped (no estimate, odometry_invalid + 1, odometry_frame + 1), the
//     estimate continues;
//   - ~reset zeroes the estimate; a stamp 1 s back restarts it (time_resets + 1).
// The TESTs share one nodelet and run in the order written; each starts its own phase with a 1 s gap in the
// stamps (> max_dt_s), which restarts the observer from zero.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/WrenchStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "../nodelets/ros_conversions.h"  // toMsg, as the nodelets convert
#include "omav_inspection/common/vehicle_model.h"
#include "omav_inspection/estimation/wrench_estimator.h"
#include "ros_test_helpers.h"

namespace omav_inspection {
namespace {

constexpr std::int64_t kStart_ns = 100'000'000'000;  // first odometry stamp: 100 s
constexpr std::int64_t kSample_ns = 4'000'000;       // 250 Hz
constexpr double kSample_s = 0.004;
constexpr double kExternalForce_n = 5.0;  // [N] along +x_b

ros::Time stampOf(std::int64_t ns) {
  ros::Time t;
  t.fromNSec(static_cast<std::uint64_t>(ns));
  return t;
}

Wrench toWrench(const geometry_msgs::Wrench& m) {
  Wrench w;
  w << m.force.x, m.force.y, m.force.z, m.torque.x, m.torque.y, m.torque.z;
  return w;
}

class EstimatorHarness {
 public:
  EstimatorHarness() {
    ros::NodeHandle pnh("~");
    std::string vehicle_path, controller_path;
    if (!pnh.getParam("vehicle_config", vehicle_path) || !pnh.getParam("controller_config", controller_path))
      throw std::invalid_argument("~vehicle_config and ~controller_config are required");
    vehicle_ = loadVehicleModel(vehicle_path);
    core_ = std::make_unique<WrenchEstimator>(
        vehicle_, wrenchEstimatorParamsFromYaml(YAML::LoadFile(controller_path), controller_path));
    hover_ << 0.0, 0.0, vehicle_.mass_kg * vehicle_.gravity_m_s2, 0.0, 0.0, 0.0;
    applied_now_ = hover_;
    clock_ = std::make_unique<test::SimClock>(nh_, kStart_ns);
    odometry_pub_ = nh_.advertise<nav_msgs::Odometry>("odometry", 10);
    applied_pub_ = nh_.advertise<geometry_msgs::WrenchStamped>("wrench_applied", 10);
    estimate_sub_ = nh_.subscribe("wrench_estimate", 100, &EstimatorHarness::onEstimate, this);
    diag_sub_ = nh_.subscribe("/diagnostics", 100, &EstimatorHarness::onDiagnostics, this);
  }

  bool connect() {
    const bool up = waitFor(
        [&] {
          return odometry_pub_.getNumSubscribers() > 0 && applied_pub_.getNumSubscribers() > 0 &&
                 estimate_sub_.getNumPublishers() > 0;
        },
        20.0);
    ros::WallDuration(0.2).sleep();  // a connection counted on one side may still be finishing on the other
    return up && ros::service::waitForService("wrench_estimator/reset", ros::Duration(10.0));
  }

  template <typename Pred>
  bool waitFor(Pred pred, double timeout_s) {
    return test::waitFor(pred, timeout_s);
  }

  // One sample at rest (or with twist v, attitude q): first the allocator's wrench_applied stamped t_k (what
  // the estimator integrates with sample k+1; sent a round trip early so it is there in time), then the
  // odometry t_k; returns the estimate stamped t_k. The reference core sees the same inputs.
  std::optional<geometry_msgs::WrenchStamped> step(const Twist& v = Twist::Zero(),
                                                   const Quaternion& q = Quaternion::Identity()) {
    const std::int64_t t_ns = next_ns_;
    clock_->set(t_ns);  // the estimator checks stamps against its clock: it moves with the samples
    if (skip_applied_)  // a wrench_applied lost on its way: the next sample has none to pair with
      skip_applied_ = false;
    else
      publishApplied(t_ns, applied_now_);
    if (applied_lead_s_ > 0.0) ros::WallDuration(applied_lead_s_).sleep();  // it surely arrives first
    const auto prev = applied_sent_.find(last_ns_);
    core_->update(stampOf(t_ns).toSec(), q, v, prev != applied_sent_.end() ? prev->second : Wrench::Zero());
    estimates_.erase(t_ns);  // after a jump back a stamp may come again
    publishOdometry(t_ns, v, q, "base_link");
    ++odometry_sent_;
    last_ns_ = t_ns;
    next_ns_ = t_ns + kSample_ns;
    if (!waitFor([&] { return estimates_.count(t_ns) > 0; }, 3.0)) return std::nullopt;
    return estimates_.at(t_ns);
  }

  // The next sample comes dt_ns after the last one (negative: time goes backwards).
  void jump(std::int64_t dt_ns) { next_ns_ = last_ns_ + dt_ns; }
  double applied_lead_s_ = 0.0;  // [s] wall: step() waits this long between wrench_applied and odometry

  // A new phase: a 1 s gap (> max_dt_s) restarts the observer; this sample's estimate is zero.
  std::optional<geometry_msgs::WrenchStamped> restart() {
    if (last_ns_ > 0) jump(1'000'000'000);
    return step();
  }

  void publishOdometry(std::int64_t t_ns, const Twist& v, const Quaternion& q, const std::string& child) {
    OdometryState state;
    state.p_W = Vector3(0.0, 0.0, 1.0);
    state.q_WB = q;
    state.v_B = v;
    nav_msgs::Odometry m = toMsg(state, stampOf(t_ns));
    m.child_frame_id = child;  // the mis-framed case
    odometry_pub_.publish(m);
  }

  void publishApplied(std::int64_t t_ns, const Wrench& w) {
    geometry_msgs::WrenchStamped m;
    m.header.stamp = stampOf(t_ns);
    m.header.frame_id = "base_link";
    m.wrench = toMsg(w);
    applied_pub_.publish(m);
    applied_sent_[t_ns] = w;
  }

  // A diagnostics value from a snapshot taken after everything sent so far was handled: two new snapshots
  // (the first may have been in flight). -1 if none came.
  // The estimator reports on ROS time (diagnostic_period 1 ms here): the clock moves on by 0.5 ms steps, a
  // few ms ahead of the samples, which stay fresh (inputs.sample_max_age_s = 0.05 s).
  long freshDiagnostic(const std::string& key) {
    const int count = diag_count_;
    clock_->advanceUntil([&] { return diag_count_ >= count + 2; }, 3.0);
    const auto it = diag_.find(key);
    return it == diag_.end() ? -1 : std::stol(it->second);
  }
  // The last diagnostics' text value of `key`, "" if absent.
  std::string diagnosticText(const std::string& key) const {
    const auto it = diag_.find(key);
    return it == diag_.end() ? "" : it->second;
  }

  void onEstimate(const geometry_msgs::WrenchStamped::ConstPtr& m) {
    estimates_[static_cast<std::int64_t>(m->header.stamp.toNSec())] = *m;
    ++estimate_count_;
  }

  void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
    for (const auto& s : m->status) {
      if (s.name.find("wrench_estimator") == std::string::npos) continue;
      for (const auto& kv : s.values) diag_[kv.key] = kv.value;
      ++diag_count_;
    }
  }

  ros::NodeHandle nh_;
  VehicleModel vehicle_;
  std::unique_ptr<WrenchEstimator> core_;  // the answer: the same core fed the same samples
  Wrench hover_ = Wrench::Zero();          // [0 0 m g 0 0 0]: cancels the estimator's gravity term at rest
  Wrench applied_now_ = Wrench::Zero();    // what the "allocator" reports for the coming samples
  bool skip_applied_ = false;              // the next step() sends no wrench_applied
  ros::Publisher odometry_pub_, applied_pub_;
  std::unique_ptr<test::SimClock> clock_;
  ros::Subscriber estimate_sub_, diag_sub_;
  std::map<std::int64_t, Wrench> applied_sent_;
  std::map<std::int64_t, geometry_msgs::WrenchStamped> estimates_;
  std::map<std::string, std::string> diag_;
  std::int64_t next_ns_ = kStart_ns, last_ns_ = 0;
  int estimate_count_ = 0, odometry_sent_ = 0, diag_count_ = 0;
};

std::unique_ptr<EstimatorHarness> g_h;

// An external +5 N along x_b with the vehicle at rest: the allocator reports hover minus (5, 0, 0), since
// M v_dot = 0 = tau_a + tau_e - g gives tau_e = g - tau_a.
Wrench pushedHover() {
  Wrench w = g_h->hover_;
  w[0] -= kExternalForce_n;
  return w;
}

// Eq. (3) by forward Euler, K_I = 1: the estimate n samples after the restart sample.
double firstOrderRise(int n) { return kExternalForce_n * (1.0 - std::pow(1.0 - 1.0 * kSample_s, n)); }

void expectEstimate(const std::optional<geometry_msgs::WrenchStamped>& e, const Wrench& expected, double tol,
                    const std::string& what) {
  ASSERT_TRUE(e.has_value()) << what << ": no wrench_estimate";
  const Wrench w = toWrench(e->wrench);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(w[i], expected[i], tol) << what << ", axis " << i;
}

TEST(WrenchEstimatorWiring, AnswersEverySampleWithItsStampAndStaysAtZeroInHover) {
  g_h->applied_now_ = g_h->hover_;
  const int sent_before = g_h->odometry_sent_, received_before = g_h->estimate_count_;
  for (int k = 0; k < 50; ++k) {
    const std::int64_t t_ns = g_h->next_ns_;
    const auto e = k == 0 ? g_h->restart() : g_h->step();
    ASSERT_TRUE(e.has_value()) << "no estimate for sample " << k;
    EXPECT_EQ(e->header.stamp, stampOf(t_ns));
    EXPECT_EQ(e->header.frame_id, "base_link");
    expectEstimate(e, Wrench::Zero(), 1e-6, "hover sample " + std::to_string(k));
  }
  // Exactly one answer per sample (no duplicates arrive late).
  ros::WallDuration(0.2).sleep();
  ros::spinOnce();
  EXPECT_EQ(g_h->estimate_count_ - received_before, g_h->odometry_sent_ - sent_before);
  EXPECT_EQ(g_h->freshDiagnostic("missing_applied"), 0) << "a wrench_applied did not reach the estimator in time";
  // no ~configuration given: the paper's K_I, and the diagnostics say which
  EXPECT_EQ(g_h->diagnosticText("configuration"), "paper");
  EXPECT_EQ(g_h->diagnosticText("gain_per_s"), "[1, 1, 1, 1, 1, 1]");
}

TEST(WrenchEstimatorWiring, FindsAConstantExternalForceAsTheFirstOrderRiseOfEq3) {
  g_h->applied_now_ = pushedHover();
  expectEstimate(g_h->restart(), Wrench::Zero(), 1e-9, "restart sample");
  std::optional<geometry_msgs::WrenchStamped> e;
  for (int n = 1; n <= 250; ++n) {
    e = g_h->step();
    ASSERT_TRUE(e.has_value()) << "no estimate " << n << " samples after the restart";
  }
  const double expected_x = firstOrderRise(250);  // 5 (1 - 0.996^250) = 3.16 N after 1 s at K_I = 1
  const Wrench w = toWrench(e->wrench);
  EXPECT_NEAR(w[0], expected_x, 0.02 * expected_x);
  for (int i = 1; i < 6; ++i) EXPECT_NEAR(w[i], 0.0, 1e-6) << "axis " << i;
  expectEstimate(e, g_h->core_->estimate_B(), 1e-9, "vs the core");
}

TEST(WrenchEstimatorWiring, DropsNanAndMisframedOdometryAndContinuesUnchanged) {
  g_h->applied_now_ = pushedHover();
  ASSERT_TRUE(g_h->restart().has_value());
  for (int n = 1; n <= 50; ++n) ASSERT_TRUE(g_h->step().has_value());
  const long invalid_before = g_h->freshDiagnostic("odometry_invalid");
  const long frame_before = std::stol(g_h->diagnosticText("odometry_frame"));
  ASSERT_GE(invalid_before, 0) << "no diagnostics from the estimator";
  ASSERT_GE(frame_before, 0);

  // Two bad messages carrying the next sample's stamp: neither may be answered nor touch the observer.
  const int received_before = g_h->estimate_count_;
  Twist nan_twist = Twist::Zero();
  nan_twist[4] = std::numeric_limits<double>::quiet_NaN();
  g_h->publishOdometry(g_h->next_ns_, nan_twist, Quaternion::Identity(), "base_link");
  g_h->publishOdometry(g_h->next_ns_, Twist::Zero(), Quaternion::Identity(), "tool");
  EXPECT_FALSE(g_h->waitFor([&] { return g_h->estimate_count_ > received_before; }, 0.5))
      << "a NaN or mis-framed odometry message was answered";
  EXPECT_EQ(g_h->freshDiagnostic("odometry_invalid"), invalid_before + 1);
  EXPECT_EQ(std::stol(g_h->diagnosticText("odometry_frame")), frame_before + 1);

  // The same stamp, valid: the rise continues as if nothing had come in between.
  const auto e = g_h->step();
  expectEstimate(e, g_h->core_->estimate_B(), 1e-9, "after the dropped messages, vs the core");
  ASSERT_TRUE(e.has_value());
  EXPECT_NEAR(e->wrench.force.x, firstOrderRise(51), 1e-6);
}

TEST(WrenchEstimatorWiring, ResetServiceZeroesTheEstimateOnTheNextSample) {
  g_h->applied_now_ = pushedHover();
  ASSERT_TRUE(g_h->restart().has_value());
  std::optional<geometry_msgs::WrenchStamped> e;
  for (int n = 1; n <= 50; ++n) e = g_h->step();
  ASSERT_TRUE(e.has_value());
  ASSERT_GT(e->wrench.force.x, 0.5) << "nothing to reset";

  std_srvs::Trigger srv;
  ASSERT_TRUE(ros::service::call("wrench_estimator/reset", srv));
  EXPECT_TRUE(srv.response.success);
  g_h->core_->reset();
  expectEstimate(g_h->step(), Wrench::Zero(), 1e-12, "first sample after ~reset");
  // ... and it integrates again from there.
  e = g_h->step();
  expectEstimate(e, g_h->core_->estimate_B(), 1e-9, "second sample after ~reset, vs the core");
  ASSERT_TRUE(e.has_value());
  EXPECT_NEAR(e->wrench.force.x, firstOrderRise(1), 1e-9);
}

TEST(WrenchEstimatorWiring, TimeGoingBackwardsRestartsTheObserver) {
  g_h->applied_now_ = pushedHover();
  ASSERT_TRUE(g_h->restart().has_value());
  std::optional<geometry_msgs::WrenchStamped> e;
  for (int n = 1; n <= 50; ++n) e = g_h->step();
  ASSERT_TRUE(e.has_value());
  ASSERT_GT(e->wrench.force.x, 0.5);
  const long resets_before = g_h->freshDiagnostic("time_resets");
  ASSERT_GE(resets_before, 0);
  // Counted from here: a sample before the jump may have gone on without its wrench_applied (an instrumented
  // build's timing, make test-asan); what this test asserts is that the jump itself loses none.
  const long missing_before = g_h->freshDiagnostic("missing_applied");
  ASSERT_GE(missing_before, 0);

  g_h->jump(-1'000'000'000);  // a bag loop: the next stamp and the clock 1 s before the last ones
  const std::int64_t t_ns = g_h->next_ns_;
  g_h->clock_->set(t_ns, /*back=*/true);
  // The new timeline's first wrench_applied arrives before its first odometry (separate connections: either order
  // happens; make test-asan's timing gave this one): the odometry's start-over must not clear it.
  g_h->applied_lead_s_ = 0.3;
  e = g_h->step();
  g_h->applied_lead_s_ = 0.0;
  expectEstimate(e, Wrench::Zero(), 1e-12, "first sample after time went backwards");
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->header.stamp, stampOf(t_ns));
  EXPECT_EQ(g_h->freshDiagnostic("time_resets"), resets_before + 1);
  e = g_h->step();
  expectEstimate(e, g_h->core_->estimate_B(), 1e-9, "second sample after the jump back, vs the core");
  EXPECT_EQ(g_h->freshDiagnostic("missing_applied"), missing_before);
}

// Odometry and wrench_applied arrive on separate connections: odometry k can come before the wrench_applied k-1
// it pairs with. It waits for it by stamp, so the estimate equals in-order delivery. Online it waits one sample:
// the next odometry sends it on without its wrench (a restart), and so does a newer wrench_applied (the one it
// waited for was lost). Deeper reordering (a bag at rate 5) is test/test_record_replay.py's, with ~replay.
TEST(WrenchEstimatorWiring, OdometryAheadOfItsWrenchWaitsForItByStamp) {
  g_h->applied_now_ = pushedHover();
  ASSERT_TRUE(g_h->restart().has_value());
  for (int n = 1; n <= 20; ++n) ASSERT_TRUE(g_h->step().has_value());
  const long missing_before = g_h->freshDiagnostic("missing_applied");
  const long held_before = std::stol(g_h->diagnosticText("held_for_applied"));
  ASSERT_GE(missing_before, 0);

  // Sample t1 pairs with t0's wrench (sent), t2 with t1's: odometry t1 and t2 first, then the wrench of t1.
  const std::int64_t t0 = g_h->last_ns_, t1 = g_h->next_ns_, t2 = t1 + kSample_ns;
  g_h->clock_->set(t2);
  g_h->core_->update(stampOf(t1).toSec(), Quaternion::Identity(), Twist::Zero(), g_h->applied_sent_.at(t0));
  const Wrench expected_1 = g_h->core_->estimate_B();
  g_h->core_->update(stampOf(t2).toSec(), Quaternion::Identity(), Twist::Zero(), g_h->applied_now_);
  const Wrench expected_2 = g_h->core_->estimate_B();
  g_h->publishOdometry(t1, Twist::Zero(), Quaternion::Identity(), "base_link");
  ASSERT_TRUE(g_h->waitFor([&] { return g_h->estimates_.count(t1) > 0; }, 3.0)) << "t1 had its wrench";
  g_h->publishOdometry(t2, Twist::Zero(), Quaternion::Identity(), "base_link");
  ros::WallDuration(0.2).sleep();
  ros::spinOnce();
  EXPECT_EQ(g_h->estimates_.count(t2), 0u) << "t2 went on without its wrench_applied";
  g_h->publishApplied(t1, g_h->applied_now_);
  g_h->publishApplied(t2, g_h->applied_now_);
  ASSERT_TRUE(g_h->waitFor([&] { return g_h->estimates_.count(t2) > 0; }, 3.0));
  expectEstimate(g_h->estimates_.at(t1), expected_1, 1e-9, "t1 vs in order");
  expectEstimate(g_h->estimates_.at(t2), expected_2, 1e-9, "t2, which waited, vs in order");
  g_h->odometry_sent_ += 2;
  g_h->last_ns_ = t2;
  g_h->next_ns_ = t2 + kSample_ns;
  EXPECT_EQ(g_h->freshDiagnostic("missing_applied"), missing_before);
  EXPECT_EQ(std::stol(g_h->diagnosticText("held_for_applied")), held_before + 1);

  // A wrench lost: the next sample's own wrench (newer) arrives first, so that sample goes on at once, restarted.
  g_h->skip_applied_ = true;
  ASSERT_TRUE(g_h->step().has_value());
  g_h->core_->reset();
  expectEstimate(g_h->step(), Wrench::Zero(), 1e-12, "the sample whose wrench was lost: a restart");
  expectEstimate(g_h->step(), g_h->core_->estimate_B(), 1e-9, "after the restart, vs the core");
  EXPECT_EQ(g_h->freshDiagnostic("missing_applied"), missing_before + 1);
}

}  // namespace
}  // namespace omav_inspection

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "rostest_wrench_estimator");
  ros::NodeHandle nh;
  omav_inspection::g_h = std::make_unique<omav_inspection::EstimatorHarness>();
  if (!omav_inspection::g_h->connect()) {
    ADD_FAILURE() << "wrench_estimator nodelet did not come up";
    return 1;
  }
  const int result = RUN_ALL_TESTS();
  omav_inspection::g_h.reset();
  return result;
}
