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
//   [0, 7] s   this node is also a slow surface estimator (a surface/estimate per ToF cloud) and a slow planner
//              (a planner/progress per odometry sample), each answering late at times and falling silent once
//              (SlowAnswerer); the plant must hold what it publishes until the answers it waits for are out
//              (~lockstep_surface_wait_s, ~lockstep_planner_wait_s) and go on once, late, after each silence
//              (SurfaceEstimatesAndPlannerAreAwaited)
//   15 s       the controller stops answering (guard)
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/WrenchStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/Header.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "omav_inspection/ApplyDisturbance.h"
#include "omav_inspection/SurfaceEstimate.h"
#include "omav_inspection/common/vehicle_model.h"

namespace omav_inspection {
namespace {

constexpr double kSample_s = 0.004;      // [s] 250 Hz odometry
constexpr double kStampTol_s = 1e-6;     // [s]
constexpr double kLatency_s = 0.010;     // [s] config/plant.yaml odometry.external.latency_s: a sample stamped t
                                         // goes out when /clock shows t + 10 ms
constexpr double kSimLimit_s = 15.0;     // [s] the controller stops answering after this
constexpr double kWallTimeout_s = 60.0;  // [s] per wait; the whole test has 120 s
constexpr double kStall_s = 1.5;  // [s] wall: a silent answerer speaks again once the clock stood still this long

// A slow nodelet beside the chain, played by this node: it answers each of its inputs (a ToF cloud; an odometry
// sample) with a message stamped like it, `fast_s` of wall time later, every `slow_every`-th `slow_s` later, in
// order. From its first input after `silent_from_s` it falls silent until the clock has stood still kStall_s (the
// plant waiting for it), then answers what comes after. The plant must hold everything it publishes `wait_s` or
// more after an input until that input's answer (or a later one) is out; it goes on once, late, after the silence.
class SlowAnswerer {
 public:
  SlowAnswerer(double wait_s, double fast_s, double slow_s, int slow_every, double silent_from_s)
      : wait_s_(wait_s), fast_s_(fast_s), slow_s_(slow_s), slow_every_(slow_every), silent_from_s_(silent_from_s) {}

  // An input stamped t_s, published when the clock showed t_s + latency_s. Under the caller's mutex, as all below.
  // Returns true for the first input after the silence, which the caller answers at once: the plant waits for
  // nothing more from a nodelet that stalled until it answers again (one timeout per stall), so an answer to a
  // later input that came after that input's wait was due would be the answerer's race, not the plant's fault.
  bool input(double t_s, double latency_s) {
    Input in;
    in.t = t_s;
    in.published = t_s + latency_s;
    if (spoke_again_) {
      spoke_again_ = false;
      in.answered = true;
      in.due = ros::WallTime::now();
      inputs_.push_back(in);
      return true;
    }
    const bool slow = static_cast<int>(inputs_.size() % slow_every_) == slow_every_ - 1;
    in.due = ros::WallTime::now() + ros::WallDuration(slow ? slow_s_ : fast_s_);
    if (!inputs_.empty()) in.due = std::max(in.due, inputs_.back().due);  // in order, as one thread
    if (t_s > silent_from_s_ && !was_silent_) silent_ = was_silent_ = true;
    in.unanswered = silent_;
    inputs_.push_back(in);
    return false;
  }
  // The plant published something at clock time `now_s`: every input published wait_s before must be answered.
  void published(double now_s) {
    double covered_s = -1.0;  // an answer covers its input and every earlier one
    for (auto it = inputs_.rbegin(); it != inputs_.rend(); ++it)
      if (it->answered) {
        covered_s = it->t;
        break;
      }
    for (const Input& in : inputs_)
      if (now_s >= in.published + wait_s_ - kStampTol_s && in.t > covered_s && !in.unanswered) {
        if (early_++ == 0) first_early_s_ = now_s;
        return;
      }
  }
  // The stamps whose answer is due now (marked answered: the plant can go on only after it arrives).
  std::vector<ros::Time> due(const ros::WallTime& last_clock_wall) {
    const ros::WallTime now = ros::WallTime::now();
    if (silent_ && now - last_clock_wall > ros::WallDuration(kStall_s)) silent_ = false, spoke_again_ = true;
    std::vector<ros::Time> out;
    for (Input& in : inputs_)
      if (!in.answered && !in.unanswered && in.due <= now) {
        in.answered = true;
        out.emplace_back(in.t);
      }
    return out;
  }

  std::size_t inputs() const { return inputs_.size(); }
  long unanswered() const {
    return std::count_if(inputs_.begin(), inputs_.end(), [](const Input& in) { return in.unanswered; });
  }
  bool silent() const { return silent_; }
  int early() const { return early_; }  // things the plant published before an answer it had to wait for
  double firstEarly_s() const { return first_early_s_; }

 private:
  struct Input {
    double t = 0.0, published = 0.0;  // [s] its stamp; the clock when the plant published it
    ros::WallTime due;                // when its answer goes out
    bool answered = false, unanswered = false;
  };
  double wait_s_, fast_s_, slow_s_;
  int slow_every_;
  double silent_from_s_;
  std::vector<Input> inputs_;
  bool silent_ = false, was_silent_ = false, spoke_again_ = false;
  int early_ = 0;
  double first_early_s_ = -1.0;
};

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
    estimate_pub_ = nh_.advertise<SurfaceEstimate>("surface/estimate", 100);
    progress_pub_ = nh_.advertise<std_msgs::Header>("planner/progress", 1000);
    cloud_sub_ = nh_.subscribe("tof/points", 100, &ClosedLoop::onCloud, this, fast);
    // The plant starts once odometry has min_odometry_subscribers (2: the allocator and this node): subscribe
    // only when the allocator hears this node's commands and the plant hears its answers and sends it clouds,
    // or the first sample's answers could be lost (or awaited without a cloud having arrived).
    const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(20.0);
    while (ros::ok() && ros::WallTime::now() < until &&
           (wrench_pub_.getNumSubscribers() == 0 || estimate_pub_.getNumSubscribers() == 0 ||
            progress_pub_.getNumSubscribers() == 0 || cloud_sub_.getNumPublishers() == 0))
      ros::WallDuration(0.01).sleep();
    ros::WallDuration(0.2).sleep();  // a connection counted on one side may still be finishing on the other
    odometry_sub_ = nh_.subscribe("odometry", 100, &ClosedLoop::onOdometry, this, fast);
    truth_sub_ = nh_.subscribe("ground_truth/odometry", 10000, &ClosedLoop::onTruth, this, fast);
    disturbance_sub_ = nh_.subscribe("ground_truth/disturbance", 10000, &ClosedLoop::onDisturbance, this, fast);
    clock_sub_ = nh_.subscribe("/clock", 10000, &ClosedLoop::onClock, this, fast);
    diagnostics_sub_ = nh_.subscribe("/diagnostics", 100, &ClosedLoop::onDiagnostics, this);
    estimator_ = std::thread([this] { answer(); });
    spinner_.start();
  }
  ~ClosedLoop() {
    running_ = false;
    estimator_.join();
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
  long surface_estimates_late_ = -1, planner_late_ = -1;                  // latest plant diagnostics
  // The surface estimator (~lockstep_surface_wait_s 0.04 s; every 10th cloud 150 ms late; silent from 2 s) and the
  // planner (~lockstep_planner_wait_s 0.03 s; every 50th sample 100 ms late: about its 5 Hz update; silent
  // from 3 s). Without the plant's waits the chain runs far more than 0.04 s of sim time in 100 ms.
  SlowAnswerer surface_{0.04, 0.002, 0.15, 10, 2.0};
  SlowAnswerer planner_{0.03, 0.0005, 0.10, 50, 3.0};
  ros::WallTime last_clock_wall_;

 private:
  void onOdometry(const nav_msgs::Odometry::ConstPtr& m) {
    const double t = m->header.stamp.toSec();
    std::lock_guard<std::mutex> lock(mutex_);
    surface_.published(t + kLatency_s);
    planner_.published(t + kLatency_s);
    if (planner_.input(t, kLatency_s)) {
      std_msgs::Header h;
      h.stamp = m->header.stamp;
      progress_pub_.publish(h);
    }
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

  void onCloud(const sensor_msgs::PointCloud2::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    // A cloud goes out tof.latency_s after its stamp (its exposure); the plant's wait counts from the stamp.
    if (surface_.input(m->header.stamp.toSec(), 0.0)) {
      SurfaceEstimate e;  // nothing found
      e.header.stamp = m->header.stamp;
      e.header.frame_id = "tool";
      estimate_pub_.publish(e);
    }
  }

  // The slow surface estimator and planner: their answers once their time has come.
  void answer() {
    while (running_) {
      ros::WallDuration(0.0005).sleep();
      std::vector<ros::Time> estimates, progress;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        estimates = surface_.due(last_clock_wall_);
        progress = planner_.due(last_clock_wall_);
      }
      for (const ros::Time& t : estimates) {
        SurfaceEstimate e;  // nothing found
        e.header.stamp = t;
        e.header.frame_id = "tool";
        estimate_pub_.publish(e);
      }
      for (const ros::Time& t : progress) {
        std_msgs::Header h;
        h.stamp = t;
        progress_pub_.publish(h);
      }
    }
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
    last_clock_wall_ = ros::WallTime::now();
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
        if (kv.key == "surface_estimates_late") surface_estimates_late_ = std::stol(kv.value);
        if (kv.key == "planner_late") planner_late_ = std::stol(kv.value);
      }
    }
  }

  ros::NodeHandle nh_;
  ros::AsyncSpinner spinner_{1};
  ros::Publisher wrench_pub_, estimate_pub_, progress_pub_;
  ros::Subscriber odometry_sub_, truth_sub_, disturbance_sub_, clock_sub_, diagnostics_sub_, cloud_sub_;
  std::atomic<bool> running_{true};
  std::thread estimator_;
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

TEST(PlantClosedLoop, SurfaceEstimatesAndPlannerAreAwaited) {
  ASSERT_TRUE(g_loop->waitForSimTime(7.0));
  long samples_at_check = 0;
  {
    std::lock_guard<std::mutex> lock(g_loop->mutex());
    const std::pair<const char*, const SlowAnswerer*> answerers[] = {{"surface estimator", &g_loop->surface_},
                                                                     {"planner", &g_loop->planner_}};
    for (const auto& [name, a] : answerers) {
      EXPECT_GE(a->unanswered(), 1) << name << ": inputs during its silence";
      EXPECT_FALSE(a->silent()) << "the plant never stood still for the silent " << name;
      EXPECT_EQ(a->early(), 0) << "the plant published before the " << name << "'s answer it had to wait for, first at "
                               << a->firstEarly_s() << " s";
      std::printf("[beside] %s: %zu inputs, %ld unanswered, %d published early\n", name, a->inputs(), a->unanswered(),
                  a->early());
    }
    EXPECT_GT(g_loop->surface_.inputs(), 250u) << "ToF clouds over 7 s (45 Hz)";
    samples_at_check = static_cast<long>(g_loop->odometry_stamps_.size());
  }
  ASSERT_TRUE(g_loop->waitFor([&] { return g_loop->plant_samples_ >= samples_at_check; }));
  std::lock_guard<std::mutex> lock(g_loop->mutex());
  EXPECT_EQ(g_loop->surface_estimates_late_, 1) << "the surface estimator's silence, counted once by the plant";
  EXPECT_EQ(g_loop->planner_late_, 1) << "the planner's silence, counted once by the plant";
  EXPECT_EQ(g_loop->missed_steps_, 0);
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
