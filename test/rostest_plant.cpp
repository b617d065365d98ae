// SPDX-License-Identifier: BSD-3-Clause
// Closed loop through the plant and allocator nodelets in lockstep. This node is the missing controller: on
// every `odometry` sample it answers with a command/wrench stamped like the sample, in base_link.
//
// The controller is the open-loop hover wrench [0, 0, m g, 0, 0, 0] from vehicle.yaml plus a weak PID on the
// measured (noisy) odometry. The plant keeps its default model errors (+3 % mass, -3 % thrust, COM offset):
// open loop the vehicle sinks, and a plain PD with Kp 30 N/m sags ~6 % m g / Kp ~ 9 cm, so the position
// loop has a slow integral term (Ki 20 N/(m s)); attitude is a PD to level, yaw 0. Weak on purpose: a push
// must visibly move the vehicle.
//
// Sim timeline (one run shared by the tests, <= 15 s of sim time):
//   [0, 5] s   hover; HoverHoldsAltitude checks ground-truth z over [3, 5] s
//   5 s        apply_disturbance 10 N along +y (world) at the tool tip, starting 0.3 s later, ramp 0.2 s,
//              hold 1 s; DisturbancePushesAlongPlusY checks the ground-truth y during the push
//   7 s        ClockAdvancesInLockstep checks odometry stamps, /clock and the plant's missed_steps
//   15 s       the controller stops answering (guard)
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/WrenchStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "omav_inspection/ApplyDisturbance.h"
#include "omav_inspection/common/vehicle_model.h"

namespace omav_inspection {
namespace {

constexpr double kSample_s = 0.004;      // [s] 250 Hz odometry
constexpr double kStampTol_s = 1e-6;     // [s]
constexpr double kLatency_s = 0.010;     // [s] config/plant.yaml odometry.external.latency_s: a sample stamped t
                                         // goes out when /clock shows t + 10 ms
constexpr double kSimLimit_s = 15.0;     // [s] the controller stops answering after this
constexpr double kWallTimeout_s = 60.0;  // [s] per wait; the whole test has 120 s

struct TruthSample {
  double t;
  Vector3 position_W;
};

struct DisturbanceSample {
  double t;
  double force_n;  // [N] magnitude at O_b
};

// Hover feed-forward + PID on position (world) + PD on attitude. Wrench in base_link.
struct HoverPid {
  double mass_kg = 0.0, gravity_m_s2 = 0.0;
  Vector3 reference_W = Vector3(0.0, 0.0, 1.0);  // [m] the free_flight start
  double kp = 30.0, kd = 15.0, ki = 20.0;        // [N/m], [N s/m], [N/(m s)]
  double kp_att = 5.0, kd_att = 1.0;             // [N m/rad], [N m s/rad]
  Vector3 integral_W = Vector3::Zero();          // [m s]

  Wrench operator()(const Vector3& p_W, const Quaternion& q_WB, const Vector3& v_B, const Vector3& omega_B,
                    double dt_s) {
    const Matrix3 R_WB = q_WB.toRotationMatrix();
    const Vector3 error_W = reference_W - p_W;
    integral_W += error_W * dt_s;
    const Vector3 force_W =
        Vector3(0.0, 0.0, mass_kg * gravity_m_s2) + kp * error_W - kd * (R_WB * v_B) + ki * integral_W;
    Wrench w_B;
    w_B.head<3>() = R_WB.transpose() * force_W;
    w_B.tail<3>() = kp_att * rotationLog(R_WB.transpose()) - kd_att * omega_B;
    return w_B;
  }
};

// The controller and the recorder. One spinner thread runs every callback in order; the tests read under
// the mutex.
class ClosedLoop {
 public:
  explicit ClosedLoop(const VehicleModel& vehicle) {
    controller_.mass_kg = vehicle.mass_kg;
    controller_.gravity_m_s2 = vehicle.gravity_m_s2;
    const auto fast = ros::TransportHints().tcpNoDelay();
    wrench_pub_ = nh_.advertise<geometry_msgs::WrenchStamped>("command/wrench", 10);
    // The plant starts once odometry has min_odometry_subscribers (2: the allocator and this node): subscribe
    // only when the allocator hears this node's commands, or the first sample's answer could be lost.
    const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(20.0);
    while (ros::ok() && wrench_pub_.getNumSubscribers() == 0 && ros::WallTime::now() < until)
      ros::WallDuration(0.01).sleep();
    ros::WallDuration(0.2).sleep();  // a connection counted on one side may still be finishing on the other
    odometry_sub_ = nh_.subscribe("odometry", 100, &ClosedLoop::onOdometry, this, fast);
    truth_sub_ = nh_.subscribe("ground_truth/odometry", 10000, &ClosedLoop::onTruth, this, fast);
    disturbance_sub_ = nh_.subscribe("ground_truth/disturbance", 10000, &ClosedLoop::onDisturbance, this, fast);
    clock_sub_ = nh_.subscribe("/clock", 10000, &ClosedLoop::onClock, this, fast);
    diagnostics_sub_ = nh_.subscribe("/diagnostics", 100, &ClosedLoop::onDiagnostics, this);
    spinner_.start();
  }

  template <typename Pred>
  bool waitFor(Pred pred, double timeout_s = kWallTimeout_s) {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout_s);
    while (ros::ok() && ros::WallTime::now() < end) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (pred()) return true;
      }
      ros::WallDuration(0.005).sleep();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    return pred();
  }
  bool waitForSimTime(double t_s) {
    return waitFor([&] { return !odometry_stamps_.empty() && odometry_stamps_.back() >= t_s - kStampTol_s; });
  }

  // Everything below: read under mutex() (or inside a waitFor predicate).
  std::mutex& mutex() { return mutex_; }
  std::vector<double> odometry_stamps_;  // [s] every odometry message, startup re-publications included
  std::vector<TruthSample> truth_;
  std::vector<DisturbanceSample> disturbance_;
  double last_answered_s_ = 0.0;   // [s] stamp of the last command/wrench sent
  double max_clock_lead_s_ = 0.0;  // [s] max over /clock of (clock - last answered stamp)
  double last_clock_s_ = 0.0;
  ros::WallTime first_wall_, last_wall_;  // wall time of the first and the latest odometry message
  int clock_count_ = 0, clock_backwards_ = 0;
  long missed_steps_ = -1, dropped_actuators_ = -1, plant_samples_ = -1;  // latest plant diagnostics

 private:
  void onOdometry(const nav_msgs::Odometry::ConstPtr& m) {
    const double t = m->header.stamp.toSec();
    std::lock_guard<std::mutex> lock(mutex_);
    const double dt = odometry_stamps_.empty() ? 0.0 : std::max(0.0, t - odometry_stamps_.back());
    odometry_stamps_.push_back(t);
    last_wall_ = ros::WallTime::now();
    if (odometry_stamps_.size() == 1) first_wall_ = last_wall_;
    if (t > kSimLimit_s) return;
    const auto& p = m->pose.pose.position;
    const auto& q = m->pose.pose.orientation;
    const auto& v = m->twist.twist.linear;
    const auto& w = m->twist.twist.angular;
    const Wrench w_B = controller_(Vector3(p.x, p.y, p.z), Quaternion(q.w, q.x, q.y, q.z).normalized(),
                                   Vector3(v.x, v.y, v.z), Vector3(w.x, w.y, w.z), dt);
    geometry_msgs::WrenchStamped out;
    out.header.stamp = m->header.stamp;
    out.header.frame_id = "base_link";
    out.wrench.force.x = w_B[0];
    out.wrench.force.y = w_B[1];
    out.wrench.force.z = w_B[2];
    out.wrench.torque.x = w_B[3];
    out.wrench.torque.y = w_B[4];
    out.wrench.torque.z = w_B[5];
    last_answered_s_ = t;  // before publishing: the plant may step as soon as the answer is out
    wrench_pub_.publish(out);
  }

  void onTruth(const nav_msgs::Odometry::ConstPtr& m) {
    const auto& p = m->pose.pose.position;
    std::lock_guard<std::mutex> lock(mutex_);
    truth_.push_back({m->header.stamp.toSec(), Vector3(p.x, p.y, p.z)});
  }

  void onDisturbance(const geometry_msgs::WrenchStamped::ConstPtr& m) {
    const auto& f = m->wrench.force;
    std::lock_guard<std::mutex> lock(mutex_);
    disturbance_.push_back({m->header.stamp.toSec(), Vector3(f.x, f.y, f.z).norm()});
  }

  // The plant may publish the clock of sample k+1 only after our answer for sample k.
  void onClock(const rosgraph_msgs::Clock::ConstPtr& m) {
    const double t = m->clock.toSec();
    std::lock_guard<std::mutex> lock(mutex_);
    if (clock_count_ > 0 && t < last_clock_s_) ++clock_backwards_;
    max_clock_lead_s_ = std::max(max_clock_lead_s_, t - last_answered_s_);
    last_clock_s_ = t;
    ++clock_count_;
  }

  void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& s : m->status) {
      if (s.name.find("plant") == std::string::npos) continue;
      for (const auto& kv : s.values) {
        if (kv.key == "missed_steps") missed_steps_ = std::stol(kv.value);
        if (kv.key == "dropped_actuators") dropped_actuators_ = std::stol(kv.value);
        if (kv.key == "samples") plant_samples_ = std::stol(kv.value);
      }
    }
  }

  ros::NodeHandle nh_;
  ros::AsyncSpinner spinner_{1};
  ros::Publisher wrench_pub_;
  ros::Subscriber odometry_sub_, truth_sub_, disturbance_sub_, clock_sub_, diagnostics_sub_;
  std::mutex mutex_;
  HoverPid controller_;
};

std::unique_ptr<ClosedLoop> g_loop;  // created in main(): the plant waits for it from its first sample

TEST(PlantClosedLoop, HoverHoldsAltitude) {
  ASSERT_TRUE(g_loop->waitForSimTime(5.0)) << "the lockstep loop did not reach t = 5 s";
  std::lock_guard<std::mutex> lock(g_loop->mutex());
  double max_error_m = 0.0;
  int n = 0;
  for (const TruthSample& s : g_loop->truth_) {
    if (s.t < 3.0 || s.t > 5.0) continue;
    max_error_m = std::max(max_error_m, std::abs(s.position_W.z() - 1.0));
    ++n;
  }
  EXPECT_GE(n, 450) << "ground-truth samples over [3, 5] s";
  EXPECT_LT(max_error_m, 0.05) << "max |z - 1| over [3, 5] s";
  RecordProperty("hover_max_z_error_mm", std::to_string(1000.0 * max_error_m));
  std::printf("[hover] max |z - 1| over [3, 5] s = %.2f mm (%d samples)\n", 1000.0 * max_error_m, n);
}

TEST(PlantClosedLoop, DisturbancePushesAlongPlusY) {
  constexpr double kRamp_s = 0.2, kHold_s = 1.0;
  ASSERT_TRUE(g_loop->waitForSimTime(5.0));
  ros::NodeHandle nh;
  ros::ServiceClient client = nh.serviceClient<ApplyDisturbance>("apply_disturbance");
  ASSERT_TRUE(client.waitForExistence(ros::Duration(10.0)));
  ApplyDisturbance srv;
  srv.request.force.y = 10.0;
  srv.request.at_tool_tip = true;
  srv.request.frame = "world";
  srv.request.ramp_s = kRamp_s;
  srv.request.duration_s = kHold_s;
  srv.request.start_delay_s = 0.3;
  ASSERT_TRUE(client.call(srv));
  ASSERT_TRUE(srv.response.success) << srv.response.message;

  // Onset = first sample after the call with a non-zero disturbance (the profile starts from 0).
  double onset_s = -1.0;
  ASSERT_TRUE(g_loop->waitFor([&] {
    for (const DisturbanceSample& d : g_loop->disturbance_)
      if (d.t > 5.0 && d.force_n > 1e-6) {
        onset_s = d.t;
        return true;
      }
    return false;
  })) << "no disturbance appeared on ground_truth/disturbance";
  const double end_s = onset_s + 2.0 * kRamp_s + kHold_s;
  ASSERT_TRUE(g_loop->waitForSimTime(end_s + 0.1));

  std::lock_guard<std::mutex> lock(g_loop->mutex());
  Vector3 before_W = Vector3::Zero();
  int n_before = 0;
  Vector3 peak_W(0.0, -1e9, 0.0);
  for (const TruthSample& s : g_loop->truth_) {
    if (s.t >= onset_s - 0.25 && s.t < onset_s) {
      before_W += s.position_W;
      ++n_before;
    }
    if (s.t >= onset_s && s.t <= end_s && s.position_W.y() > peak_W.y()) peak_W = s.position_W;
  }
  ASSERT_GT(n_before, 50);
  before_W /= n_before;
  double peak_force_n = 0.0, after_force_n = 0.0;
  for (const DisturbanceSample& d : g_loop->disturbance_) {
    if (d.t >= onset_s && d.t <= end_s) peak_force_n = std::max(peak_force_n, d.force_n);
    if (d.t > end_s + 0.01) after_force_n = std::max(after_force_n, d.force_n);
  }
  const Vector3 push_W = peak_W - before_W;
  EXPECT_NEAR(peak_force_n, 10.0, 0.1) << "the applied disturbance at full scale";
  EXPECT_LT(after_force_n, 1e-6) << "the disturbance did not end";
  EXPECT_GT(push_W.y(), 0.01) << "y before " << before_W.y() << " m, peak during the push " << peak_W.y() << " m";
  EXPECT_LT(std::abs(push_W.x()), push_W.y()) << "the push moved the vehicle mostly along x";
  RecordProperty("push_dy_mm", std::to_string(1000.0 * push_W.y()));
  std::printf("[push] onset t = %.3f s, peak |F| = %.2f N, dy = %.1f mm, dx = %.1f mm, dz = %.1f mm\n", onset_s,
              peak_force_n, 1000.0 * push_W.y(), 1000.0 * push_W.x(), 1000.0 * push_W.z());
}

TEST(PlantClosedLoop, ClockAdvancesInLockstep) {
  constexpr double kCheckUntil_s = 7.0;  // [s] after the push (ends ~6.8 s)
  ASSERT_TRUE(g_loop->waitForSimTime(kCheckUntil_s));
  long samples_at_check = 0;
  {
    std::lock_guard<std::mutex> lock(g_loop->mutex());
    const std::vector<double>& stamps = g_loop->odometry_stamps_;
    ASSERT_GE(stamps.size(), 2u);
    EXPECT_NEAR(stamps.front(), kSample_s, kStampTol_s) << "the first sample is at one period";
    // The plant waits for the chain before its first sample and publishes every sample once: each stamp is
    // exactly one period after the previous one, none repeats.
    size_t k = 1;
    while (k < stamps.size() && std::abs(stamps[k] - stamps.front()) < kStampTol_s) ++k;
    const size_t startup_repeats = k - 1;
    EXPECT_EQ(startup_repeats, 0u) << "the first sample was published more than once";
    int bad_steps = 0;
    double worst_s = 0.0;
    for (; k < stamps.size(); ++k) {
      const double error_s = std::abs(stamps[k] - stamps[k - 1] - kSample_s);
      if (error_s <= kStampTol_s) continue;
      ++bad_steps;
      worst_s = std::max(worst_s, error_s);
    }
    EXPECT_EQ(bad_steps, 0) << "odometry stamps not one period apart; worst error " << worst_s << " s";
    // Lockstep with the odometry latency: the clock of the next sample's delivery is at most one period plus the
    // latency past the last answered stamp, and the latency is really there (at least L).
    EXPECT_LE(g_loop->max_clock_lead_s_, kSample_s + kLatency_s + kStampTol_s)
        << "/clock ran ahead of the last answered sample";
    EXPECT_GE(g_loop->max_clock_lead_s_, kLatency_s - kStampTol_s) << "odometry arrived without its latency";
    EXPECT_EQ(g_loop->clock_backwards_, 0);
    EXPECT_GT(g_loop->clock_count_, static_cast<int>(0.9 * kCheckUntil_s / kSample_s));
    samples_at_check = std::lround((stamps.back() - stamps.front()) / kSample_s);
    std::printf(
        "[lockstep] %zu odometry messages (%zu startup repeats), %d off-period steps, max /clock lead %.6f s, "
        "real-time factor %.1f\n",
        stamps.size(), startup_repeats, bad_steps, g_loop->max_clock_lead_s_,
        (stamps.back() - stamps.front()) / (g_loop->last_wall_ - g_loop->first_wall_).toSec());
  }
  // A diagnostics report that covers the checked samples (the updater runs on sim time: it needs the loop alive).
  ASSERT_TRUE(g_loop->waitFor([&] { return g_loop->plant_samples_ >= samples_at_check; }))
      << "no plant diagnostics covering " << samples_at_check << " samples (last: " << g_loop->plant_samples_ << ")";
  std::lock_guard<std::mutex> lock(g_loop->mutex());
  EXPECT_EQ(g_loop->missed_steps_, 0);
  EXPECT_EQ(g_loop->dropped_actuators_, 0);
  std::printf("[lockstep] diagnostics: samples %ld, missed_steps %ld\n", g_loop->plant_samples_, g_loop->missed_steps_);
}

}  // namespace
}  // namespace omav_inspection

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "rostest_plant");
  std::string path;
  if (!ros::NodeHandle("~").getParam("vehicle_config", path)) {
    std::fprintf(stderr, "rostest_plant: ~vehicle_config is missing\n");
    return 1;
  }
  omav_inspection::g_loop = std::make_unique<omav_inspection::ClosedLoop>(omav_inspection::loadVehicleModel(path));
  const int result = RUN_ALL_TESTS();
  omav_inspection::g_loop.reset();
  return result;
}
