// SPDX-License-Identifier: BSD-3-Clause
// Wiring of the surface planner nodelet (rostest_surface_planner.test). This node owns /clock and plays the
// odometry: a level hover at (0, 0, 1) m, 250 Hz from t = 100.004 s (sample 0). It checks:
//  - the planner runs on every 50th odometry sample (0, 50, 100, ... at 100.004 + 0.2 k s) from the first one
//    at or after ~mission_start_s = 100.5 s (sample 150, t_k = 100.604 s), and each command/trajectory starts
//    at t_k + 0.1 s (~start_delay_s), in `world`, 61 points 20 ms apart (1.2 s, controller.yaml); the grid is on
//    the stamps: with sample 250 missing, that update comes with sample 251 and the next one still with 300;
//  - the first one starts at the odometry pose at rest; each next one starts where the previous one is at that
//    time (continuous), and without a surface the approach flies toward its commanded pose (+x);
//  - diagnostics: step `approach`, `waiting_for_surface` counted; a mis-framed odometry counted, not used;
//  - contact_state: a wrench estimate pushing 3 N against z_t (= x_b at phi_t = 90 deg) is contact after
//    contact.on_samples (5) estimates, a pull is not;
//  - the planner given a 0.9 m deep contact refuses its parameters at load (ERROR, "refused") and sends nothing;
//  - the planner's fault "estimate lost in contact" (a third planner, surface_planner_lost): in contact with a
//    wall the test's estimates show, the estimates stop; after lost_hold_s it holds, after lost_retreat_s it
//    retreats and the mission is aborted, each counted as lost_in_contact and reported on planner/status;
//  - the planner's action (a fourth planner, surface_planner_action, no ~mission_yaml): a goal beyond the
//    planner's bounds is rejected naming the field, a dwell runs with feedback and succeeds, a second goal while
//    one runs is rejected, a running approach is cancelled (preempted) and the planner holds.
#include <actionlib/client/simple_action_client.h>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/WrenchStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <trajectory_msgs/MultiDOFJointTrajectory.h>

#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "omav_inspection/ContactState.h"
#include "omav_inspection/MissionAction.h"
#include "omav_inspection/PlannerStatus.h"
#include "omav_inspection/SurfaceEstimate.h"
#include "ros_test_helpers.h"

namespace omav_inspection {
namespace {

constexpr std::int64_t kStart_ns = 100'004'000'000;  // [ns] sample 0
constexpr std::int64_t kSample_ns = 4'000'000;       // [ns] 250 Hz
constexpr double kWait_s = 5.0;                      // [s] wall, never asserted on
// [s] wall: the manager loading the nodelets (a clean CI run under load once took more than 5 s), never asserted on
constexpr double kStartWait_s = 30.0;

ros::Time stampOf(std::int64_t ns) {
  ros::Time t;
  t.fromNSec(static_cast<std::uint64_t>(ns));
  return t;
}

class PlannerWiring : public ::testing::Test {
 protected:
  void SetUp() override {
    clock_ = std::make_unique<test::SimClock>(nh_, kStart_ns - kSample_ns);
    odometry_pub_ = nh_.advertise<nav_msgs::Odometry>("odometry", 100);
    wrench_pub_ = nh_.advertise<geometry_msgs::WrenchStamped>("wrench_estimate", 100);
    trajectory_sub_ = nh_.subscribe("command/trajectory", 100, &PlannerWiring::onTrajectory, this);
    refused_sub_ = nh_.subscribe("refused/command/trajectory", 100, &PlannerWiring::onRefused, this);
    contact_sub_ = nh_.subscribe("contact_state", 100, &PlannerWiring::onContact, this);
    diag_sub_ = nh_.subscribe("/diagnostics", 1000, &PlannerWiring::onDiagnostics, this);
    ASSERT_TRUE(test::waitFor(
        [&] { return odometry_pub_.getNumSubscribers() > 0 && wrench_pub_.getNumSubscribers() > 0; }, kStartWait_s))
        << "surface planner nodelet did not come up";
    ros::WallDuration(0.3).sleep();
  }

  // Sample k of the hover, in `frame`; waits until the planner could have answered it (its trajectory, if one is
  // due, arrives before the next sample: checked by the count).
  void odometry(int k, const std::string& frame = "world") {
    const std::int64_t t = kStart_ns + k * kSample_ns;
    clock_->set(t);
    nav_msgs::Odometry m;
    m.header.stamp = stampOf(t);
    m.header.frame_id = frame;
    m.child_frame_id = "base_link";
    m.pose.pose.position.z = 1.0;
    m.pose.pose.orientation.w = 1.0;
    odometry_pub_.publish(m);
  }
  // One wrench estimate; waits for its contact_state (one per estimate: a burst would overrun the queue).
  void wrench(int k, double fx) {
    const std::size_t before = contacts_.size();
    clock_->set(kStart_ns + k * kSample_ns);  // the planner refuses an estimate stamped ahead of its clock
    geometry_msgs::WrenchStamped w;
    w.header.stamp = stampOf(kStart_ns + k * kSample_ns);
    w.header.frame_id = "base_link";
    w.wrench.force.x = fx;
    wrench_pub_.publish(w);
    EXPECT_TRUE(test::waitFor([&] { return contacts_.size() == before + 1; }, kWait_s)) << "no contact_state for " << k;
  }

  void onTrajectory(const trajectory_msgs::MultiDOFJointTrajectory::ConstPtr& m) { trajectories_.push_back(*m); }
  void onRefused(const trajectory_msgs::MultiDOFJointTrajectory::ConstPtr&) { ++refused_trajectories_; }
  void onContact(const omav_inspection::ContactState::ConstPtr& m) { contacts_.push_back(*m); }
  void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
    for (const auto& s : m->status) {
      const bool refused = s.name.find("surface_planner_refused") != std::string::npos;
      const bool lost = s.name.find("surface_planner_lost") != std::string::npos;
      const bool action = s.name.find("surface_planner_action") != std::string::npos;
      if (!refused && !lost && !action && s.name.find("surface_planner") == std::string::npos) continue;
      auto& d = refused ? refused_diag_ : lost ? lost_diag_ : action ? action_diag_ : diag_;
      d.clear();
      d["__message"] = s.message;
      d["__level"] = std::to_string(static_cast<int>(s.level));
      for (const auto& kv : s.values) d[kv.key] = kv.value;
    }
  }
  long counter(const std::string& key) const {
    const auto it = diag_.find(key);
    return it == diag_.end() ? -1 : std::stol(it->second);
  }

  ros::NodeHandle nh_;
  std::unique_ptr<test::SimClock> clock_;
  ros::Publisher odometry_pub_, wrench_pub_;
  ros::Subscriber trajectory_sub_, refused_sub_, contact_sub_, diag_sub_;
  std::vector<trajectory_msgs::MultiDOFJointTrajectory> trajectories_;
  std::vector<omav_inspection::ContactState> contacts_;
  std::map<std::string, std::string> diag_, refused_diag_, lost_diag_, action_diag_;
  int refused_trajectories_ = 0;
};

TEST_F(PlannerWiring, FiveHertzOnTheOdometryClockContinuousAndCounted) {
  // samples 0 .. 400 (1.6 s); a mis-framed sample at k = 7 (counted, and not counted as a sample)
  std::vector<int> answered_at;  // the sample after which each trajectory had arrived
  // sample 250 never arrives (a queue overrun): that update comes with sample 251, the next still with 300
  for (int k = 0; k <= 400; ++k) {
    const std::size_t before = trajectories_.size();
    if (k != 250) odometry(k);
    if (k == 7) odometry(7, "base_link");
    if ((k % 50 == 0 && k >= 150 && k != 250) || k == 251) {
      ASSERT_TRUE(test::waitFor([&] { return trajectories_.size() == before + 1; }, kWait_s))
          << "no trajectory for the update at sample " << k;
      answered_at.push_back(k);
    } else {
      test::waitFor([] { return false; }, 0.0005);
      ASSERT_EQ(trajectories_.size(), before) << "a trajectory after sample " << k << " (not an update)";
    }
  }
  ASSERT_EQ(trajectories_.size(), 6u);  // samples 150, 200, ..., 400
  for (std::size_t i = 0; i < trajectories_.size(); ++i) {
    const auto& t = trajectories_[i];
    const std::int64_t t_k = kStart_ns + answered_at[i] * kSample_ns;
    EXPECT_EQ(t.header.frame_id, "world");
    EXPECT_EQ(static_cast<std::int64_t>(t.header.stamp.toNSec()), t_k + 100'000'000) << i;
    ASSERT_EQ(t.points.size(), 61u) << i;
    for (std::size_t p = 0; p < t.points.size(); ++p)
      ASSERT_NEAR(t.points[p].time_from_start.toSec(), 0.02 * p, 1e-9) << i << " " << p;
  }
  // the first starts at the odometry pose, at rest
  const auto& first = trajectories_.front().points.front();
  EXPECT_NEAR(first.transforms[0].translation.x, 0.0, 1e-9);
  EXPECT_NEAR(first.transforms[0].translation.z, 1.0, 1e-9);
  EXPECT_NEAR(first.velocities[0].linear.x, 0.0, 1e-9);
  EXPECT_EQ(answered_at, (std::vector<int>{150, 200, 251, 300, 350, 400})) << "the grid is on the stamps";
  // each next one starts where the previous one is 0.2 s (10 points) later (around the late one: not on a knot)
  for (std::size_t i = 1; i < trajectories_.size(); ++i) {
    if (answered_at[i] - answered_at[i - 1] != 50) continue;
    const auto& a = trajectories_[i - 1].points[10];
    const auto& b = trajectories_[i].points.front();
    EXPECT_NEAR(b.transforms[0].translation.x, a.transforms[0].translation.x, 1e-9) << i;
    EXPECT_NEAR(b.velocities[0].linear.x, a.velocities[0].linear.x, 1e-9) << i;
    EXPECT_NEAR(b.accelerations[0].linear.x, a.accelerations[0].linear.x, 1e-9) << i;
  }
  // no surface: toward the commanded approach pose (0.5, 0, 1), within the planner's speed limit
  const auto& last = trajectories_.back().points.back();
  EXPECT_GT(last.transforms[0].translation.x, 0.05);
  EXPECT_LE(last.transforms[0].translation.x, 0.5 + 1e-9);
  for (const auto& t : trajectories_)
    for (const auto& p : t.points) EXPECT_LE(std::abs(p.velocities[0].linear.x), 0.3 * 1.001);
  // diagnostics
  ASSERT_TRUE(
      clock_->advanceUntil([&] { return counter("odometry_invalid") == 1 && counter("updates") == 6; }, kWait_s))
      << "odometry_invalid " << counter("odometry_invalid") << ", updates " << counter("updates");
  EXPECT_EQ(diag_["step"], "approach");
  EXPECT_GE(counter("waiting_for_surface"), 6);
  EXPECT_EQ(counter("updates"), 6);
}

TEST_F(PlannerWiring, ContactFromTheWrenchEstimateWithHysteresis) {
  // a pull along +x_b (away from the surface) is never contact; a 3 N push against z_t is, at the 5th estimate
  int k = 1000;
  for (int i = 0; i < 20; ++i, ++k) wrench(k, +3.0);
  ASSERT_TRUE(test::waitFor([&] { return contacts_.size() == 20u; }, kWait_s)) << contacts_.size();
  for (const auto& c : contacts_) EXPECT_FALSE(c.in_contact);
  EXPECT_NEAR(contacts_.back().push_force, -3.0, 1e-9);
  for (int i = 0; i < 5; ++i, ++k) wrench(k, -3.0);
  ASSERT_TRUE(test::waitFor([&] { return contacts_.size() == 25u; }, kWait_s)) << contacts_.size();
  for (int i = 20; i < 24; ++i) EXPECT_FALSE(contacts_[static_cast<std::size_t>(i)].in_contact) << i;
  EXPECT_TRUE(contacts_.back().in_contact);
  EXPECT_EQ(contacts_.back().entries, 1u);
  EXPECT_EQ(contacts_.back().header.frame_id, "tool");
}

TEST_F(PlannerWiring, AnImpossibleMissionIsRefusedAtLoad) {
  ASSERT_TRUE(clock_->advanceUntil([&] { return !refused_diag_.empty(); }, kWait_s)) << "no diagnostics";
  EXPECT_EQ(refused_diag_["__level"], "2");
  EXPECT_NE(refused_diag_["__message"].find("refused"), std::string::npos) << refused_diag_["__message"];
  EXPECT_EQ(refused_trajectories_, 0);
}

// The planner's fault "estimate lost in contact" (Section IV-E safety; controller.yaml lost_hold_s 0.4 s,
// lost_retreat_s 1.0 s). The test plays a level hover at (0, 0, 1) m, a wall 0.5 m ahead of the tip in every 5th
// sample's surface estimate and a 3 N push in every sample's wrench estimate; surface_planner_lost approaches,
// goes into contact and dwells; then the estimates stop.
class PlannerFaults : public PlannerWiring {
 protected:
  void SetUp() override {
    PlannerWiring::SetUp();
    estimate_pub_ = nh_.advertise<omav_inspection::SurfaceEstimate>("surface/estimate", 100);
    status_sub_ = nh_.subscribe("lost/planner/status", 1000, &PlannerFaults::onStatus, this);
    ASSERT_TRUE(test::waitFor([&] { return estimate_pub_.getNumSubscribers() > 0; }, kStartWait_s))
        << "the planners did not subscribe to surface/estimate";
    ros::WallDuration(0.3).sleep();
  }
  void onStatus(const omav_inspection::PlannerStatus::ConstPtr& m) { status_.push_back(*m); }
  // Sample k: odometry, the push, and (if `seen`) every 5th sample the wall; at a planner update, its status.
  void sample(int k, bool seen) {
    const std::size_t before = status_.size();
    const ros::Time t = stampOf(kStart_ns + k * kSample_ns);
    // the push and the wall first, then the odometry sample that may trigger an update (separate topics have
    // no delivery order: sent first, they are there first unless the machine is loaded)
    geometry_msgs::WrenchStamped w;
    w.header.stamp = t;
    w.header.frame_id = "base_link";
    w.wrench.force.x = -3.0;  // pushing 3 N against z_t = x_b
    wrench_pub_.publish(w);
    if (seen && k % 5 == 0) {
      omav_inspection::SurfaceEstimate e;
      e.header.stamp = t;
      e.header.frame_id = "tool";
      e.valid = true;
      e.reason = "ok";
      e.contact_point.z = 0.5;  // [m] along z_t from the tip
      e.mean_point.z = 0.5;
      e.normal.z = -1.0;
      e.distance = 0.5;
      e.points = 2000;
      e.radius = 0.1;
      estimate_pub_.publish(e);
    }
    odometry(k);
    // the planner answers every 50th odometry sample: wait (never asserted), and pace the feed at <= 1 kHz so no
    // input queue (10 deep) overruns unless the machine stalls the manager for 10 ms
    test::waitFor([&] { return status_.size() > before; }, 0.002);
    ros::WallDuration(0.001).sleep();
  }
  std::string step() const { return status_.empty() ? "" : status_.back().step; }

  ros::Publisher estimate_pub_;
  ros::Subscriber status_sub_;
  std::vector<omav_inspection::PlannerStatus> status_;
};

TEST_F(PlannerFaults, EstimateLostInContactHoldsRetreatsAndAborts) {
  int k = 5000;  // after the other tests' samples
  for (; k < 5000 + 250 * 30 && step() != "dwell"; ++k) sample(k, true);
  ASSERT_EQ(step(), "dwell") << "did not reach the dwell in contact: " << step();
  for (int i = 0; i < 250; ++i, ++k) sample(k, true);  // 1 s of dwell in contact with the surface seen
  ASSERT_EQ(step(), "dwell");
  const double lost_at = stampOf(kStart_ns + k * kSample_ns).toSec();
  double held_at = -1.0, retreat_at = -1.0;
  for (int i = 0; i < 250 * 20 && step() != "aborted"; ++i, ++k) {
    sample(k, false);
    const auto& s = status_.back();
    if (held_at < 0.0 && s.last_event.find("holding") != std::string::npos) held_at = s.header.stamp.toSec();
    if (retreat_at < 0.0 && s.step == "retreat") retreat_at = s.header.stamp.toSec();
  }
  // the diagnostics catch up on the sim clock: WARN with the aborted mission
  ASSERT_TRUE(clock_->advanceUntil([&] { return lost_diag_["__level"] == "1"; }, kWait_s))
      << "level " << lost_diag_["__level"] << ": " << lost_diag_["__message"];
  // The last estimate (stamped within an estimate period, 0.02 s, before lost_at) is used until it is older than
  // max_estimate_age_s (0.5 s) at the trajectory's start t_k + start_delay_s (0.1 s): lost from the first update
  // after last + 0.4 s; held lost_hold_s (0.4 s) later, at the first update after last + 0.8 s (updates every
  // 0.2 s), retreating lost_retreat_s (1.0 s) after the loss, i.e. 0.6 s after the hold, on an update. On a
  // loaded machine an estimate can also reach the planner after the odometry sample of its update (seen: the
  // hold 1.04 s after the loss under ctest -j2).
  ASSERT_GT(held_at, 0.0) << "never held";
  ASSERT_GT(retreat_at, 0.0) << "never retreated";
  // Never early (the timers); late by at most two updates: an input queue overrun on a loaded machine (this
  // node publishes faster than the planner may take) drops odometry samples and shifts the planner's every-50th
  // schedule (seen in a clean CI run: the retreat 0.708 s after the hold).
  EXPECT_GE(held_at - lost_at, 0.8 - 0.02 - 1e-6);
  EXPECT_LE(held_at - lost_at, 0.8 + 0.2 + 0.4 + 1e-6);
  EXPECT_GE(retreat_at - held_at, 1.0 - 0.4 - 1e-6);
  EXPECT_LE(retreat_at - held_at, 1.0 - 0.4 + 0.4 + 1e-6);
  EXPECT_TRUE(status_.back().aborted) << "the mission is aborted after the retreat";
  EXPECT_EQ(step(), "aborted");
  EXPECT_GE(std::stol(lost_diag_["lost_in_contact"]), 2);  // hold, then retreat
  EXPECT_NE(lost_diag_["__message"].find("mission aborted"), std::string::npos) << lost_diag_["__message"];
}

class PlannerAction : public PlannerWiring {
 protected:
  using Client = actionlib::SimpleActionClient<omav_inspection::MissionAction>;
  void SetUp() override {
    PlannerWiring::SetUp();
    status_sub_ = nh_.subscribe("action/planner/status", 1000, &PlannerAction::onStatus, this);
    trajectory_sub_ = nh_.subscribe("action/command/trajectory", 1000, &PlannerAction::onActionTrajectory, this);
    client_ = std::make_unique<Client>("surface_planner_action/mission", /*spin_thread=*/true);
    // waitForServer sleeps on ROS time, which this test's clock holds still; the server's status goes out on its
    // ROS-time timer: advance the clock until the client has seen it
    ASSERT_TRUE(clock_->advanceUntil([&] { return client_->isServerConnected(); }, kWait_s))
        << "no mission action server";
  }
  void onStatus(const omav_inspection::PlannerStatus::ConstPtr& m) { status_.push_back(*m); }
  void onActionTrajectory(const trajectory_msgs::MultiDOFJointTrajectory::ConstPtr& m) { sent_.push_back(*m); }
  // n odometry samples from k; at each planner update, wait (never asserted) for its status
  int run(int k, int n) {
    for (int i = 0; i < n; ++i, ++k) {
      const std::size_t before = status_.size();
      odometry(k);
      test::waitFor([&] { return status_.size() > before; }, 0.002);
      ros::WallDuration(0.001).sleep();  // paced, as PlannerFaults::sample
    }
    return k;
  }
  omav_inspection::MissionGoal goal(const std::string& yaml) {
    omav_inspection::MissionGoal g;
    g.mission_yaml = yaml;
    return g;
  }

  ros::Subscriber status_sub_;
  std::vector<omav_inspection::PlannerStatus> status_;
  std::vector<trajectory_msgs::MultiDOFJointTrajectory> sent_;
  std::unique_ptr<Client> client_;
};

TEST_F(PlannerAction, GoalsAreCheckedRunFeedbackAndCancel) {
  int k = 20000;  // after the other tests' samples
  k = run(k, 60);
  EXPECT_TRUE(sent_.empty()) << "a planner without a mission sends nothing";
  // beyond max_depth_m (0.6 m): rejected at once, naming the step and the field
  client_->sendGoal(goal("[{step: contact, depth_m: 0.9}]"));
  ASSERT_TRUE(test::waitFor([&] { return client_->getState().isDone(); }, kWait_s));
  EXPECT_EQ(client_->getState(), actionlib::SimpleClientGoalState::REJECTED);
  EXPECT_EQ(client_->getResult()->final_step, "refused");
  EXPECT_NE(client_->getResult()->message.find("depth_m"), std::string::npos) << client_->getResult()->message;
  // a dwell: accepted, started at the next update, feedback at each, succeeded once it has dwelt
  std::vector<std::string> feedback;
  client_->sendGoal(goal("[{step: dwell, duration_s: 0.6}]"), Client::SimpleDoneCallback(),
                    Client::SimpleActiveCallback(),
                    [&](const omav_inspection::MissionFeedbackConstPtr& f) { feedback.push_back(f->step); });
  for (int i = 0; i < 20 && !client_->getState().isDone(); ++i) k = run(k, 50);
  ASSERT_EQ(client_->getState(), actionlib::SimpleClientGoalState::SUCCEEDED) << client_->getState().toString();
  EXPECT_EQ(client_->getResult()->final_step, "done");
  EXPECT_EQ(client_->getResult()->steps_completed, 1u);
  ASSERT_FALSE(feedback.empty());
  EXPECT_EQ(feedback.front(), "dwell");
  EXPECT_FALSE(sent_.empty()) << "the goal's mission was flown";
  // the planner's input "wrench_estimate" went stale long ago (the last one, from the fault test above, said
  // contact): out of contact, counted, so the dwell was not an estimate lost in contact
  ASSERT_TRUE(clock_->advanceUntil([&] { return action_diag_.count("wrench_stale") > 0; }, kWait_s));
  EXPECT_GT(std::stol(action_diag_["wrench_stale"]), 0);
  EXPECT_EQ(action_diag_["lost_in_contact"], "0");
  // an approach toward (0.3, 0, 1) with no surface in view runs until cancelled; a second goal meanwhile is
  // rejected (a running mission is never replaced in flight)
  client_->sendGoal(goal("[{step: approach, position_m: [0.3, 0.0, 1.0], standoff_m: 0.3}]"));
  k = run(k, 150);
  ASSERT_EQ(client_->getState(), actionlib::SimpleClientGoalState::ACTIVE) << client_->getState().toString();
  Client second("surface_planner_action/mission", true);
  // the server's status goes out on its ROS-time timer: the clock must move for the new client to see it
  for (int i = 0; i < 100 && !second.isServerConnected(); ++i) k = run(k, 5);
  ASSERT_TRUE(second.isServerConnected());
  second.sendGoal(goal("[{step: dwell, duration_s: 1.0}]"));
  ASSERT_TRUE(test::waitFor([&] { return second.getState().isDone(); }, kWait_s));
  EXPECT_EQ(second.getState(), actionlib::SimpleClientGoalState::REJECTED);
  EXPECT_NE(second.getResult()->message.find("a mission is running"), std::string::npos);
  client_->cancelGoal();
  for (int i = 0; i < 5 && !client_->getState().isDone(); ++i) k = run(k, 50);
  ASSERT_EQ(client_->getState(), actionlib::SimpleClientGoalState::PREEMPTED) << client_->getState().toString();
  EXPECT_EQ(client_->getResult()->final_step, "preempted");
  // holding: the trajectories after the cancel end at rest where the reference was
  const std::size_t cancelled = sent_.size();
  k = run(k, 250);
  ASSERT_GT(sent_.size(), cancelled) << "no trajectory after the cancel";  // 5 updates, fewer if samples drop
  const auto& last = sent_.back().points.back();
  ASSERT_FALSE(last.velocities.empty());
  EXPECT_LT(std::abs(last.velocities[0].linear.x), 1e-9);
  EXPECT_LT(last.transforms[0].translation.x, 0.3) << "not flown on to the approach's pose";
}

}  // namespace
}  // namespace omav_inspection

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "rostest_surface_planner");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
