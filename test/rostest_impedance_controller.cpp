// SPDX-License-Identifier: BSD-3-Clause
// Wiring of the impedance controller nodelet, on sim time driven by this node's own /clock. The test node
// plays the plant (odometry), the wrench estimator (wrench_estimate, same stamp) and the operator
// (command/pose, latched). It checks:
//   - hover at the reference -> [0 0 m g 0 0 0]; 0.1 m off along x_W -> -K~_t 0.1 = -7.2 N;
//   - a NaN estimate and a NaN odometry are dropped (no command, one count each in diagnostics);
//   - odometry stale for 0.3 s -> the failsafe wrench (0.9 m g along the last attitude's world z), ERROR;
//     during recovery each fresh sample gets the failsafe command, the failsafe.recovery_samples-th the normal one;
//   - ~set_preset refuses a preset for another arm and keeps the old one; accepts one for this arm;
//   - dynamic_reconfigure refuses a stiffness of 0 (reply and command keep 72 N/m), accepts 100 N/m;
//   - a multi-point command/trajectory is sampled at each odometry stamp (odometry on it: the force is m a_ref),
//     held at its last knot after its end (trajectory_ended counted once); a bad one is dropped and counted.
// The TESTs share one nodelet and one clock and run in the order written; each sets up what it relies on.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <dynamic_reconfigure/Config.h>
#include <dynamic_reconfigure/Reconfigure.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/WrenchStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <trajectory_msgs/MultiDOFJointTrajectory.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "../nodelets/ros_conversions.h"  // toWrench / toMsg, as the nodelets convert
#include "omav_inspection/SetPreset.h"
#include "omav_inspection/WrenchBias.h"
#include "omav_inspection/common/failsafe.h"
#include "omav_inspection/common/types.h"
#include "omav_inspection/common/vehicle_model.h"
#include "ros_test_helpers.h"

namespace omav_inspection {
namespace {

constexpr std::int64_t kStart_ns = 100'000'000'000;  // [ns] first /clock: 100 s
constexpr std::int64_t kSample_ns = 4'000'000;       // [ns] 250 Hz
constexpr double kStiffness_n_m = 72.0;              // [N/m] K~_t of config/controller.yaml
const Vector3 kReference_W(0.0, 0.0, 1.0);           // [m] command/pose, level, zero yaw

ros::Time stampOf(std::int64_t ns) {
  ros::Time t;
  t.fromNSec(static_cast<std::uint64_t>(ns));
  return t;
}

struct Diagnostics {
  int level = -1;
  std::map<std::string, std::string> values;
  long count(const std::string& key) const {
    const auto it = values.find(key);
    return it == values.end() ? -1 : std::stol(it->second);
  }
  std::string text(const std::string& key) const {
    const auto it = values.find(key);
    return it == values.end() ? "" : it->second;
  }
};

class ControllerHarness {
 public:
  ControllerHarness() {
    std::string vehicle_path;
    if (!ros::NodeHandle("~").getParam("vehicle_config", vehicle_path))
      throw std::invalid_argument("~vehicle_config is required");
    vehicle_ = loadVehicleModel(vehicle_path);
    ros::NodeHandle("~").getParam("controller_config", controller_path_);
    mg_ = vehicle_.mass_kg * vehicle_.gravity_m_s2;
    clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
    odometry_pub_ = nh_.advertise<nav_msgs::Odometry>("odometry", 10);
    estimate_pub_ = nh_.advertise<geometry_msgs::WrenchStamped>("wrench_estimate", 10);
    pose_pub_ = nh_.advertise<geometry_msgs::PoseStamped>("command/pose", 1, /*latch=*/true);
    command_sub_ = nh_.subscribe("command/wrench", 100, &ControllerHarness::onCommand, this);
    diag_sub_ = nh_.subscribe("/diagnostics", 100, &ControllerHarness::onDiagnostics, this);
  }

  bool connect() {
    publishClock(now_ns_);
    geometry_msgs::PoseStamped pose;
    pose.header.frame_id = "world";
    pose.pose.position.x = kReference_W.x();
    pose.pose.position.y = kReference_W.y();
    pose.pose.position.z = kReference_W.z();
    pose.pose.orientation.w = 1.0;
    pose_pub_.publish(pose);
    const bool up = waitFor(
        [&] {
          return odometry_pub_.getNumSubscribers() > 0 && estimate_pub_.getNumSubscribers() > 0 &&
                 pose_pub_.getNumSubscribers() > 0 && command_sub_.getNumPublishers() > 0;
        },
        20.0);
    ros::WallDuration(0.3).sleep();  // a connection counted on one side may still be finishing on the other
    publishClock(now_ns_);
    return up && ros::service::waitForService("impedance_controller/set_preset", ros::Duration(10.0)) &&
           ros::service::waitForService("impedance_controller/set_parameters", ros::Duration(10.0));
  }

  template <typename Pred>
  bool waitFor(Pred pred, double timeout_s) {
    return test::waitFor(pred, timeout_s);
  }

  // One sample 4 ms after the last: /clock (unless told not to), odometry and estimate with that stamp; the
  // command stamped with it. The estimate travels on its own connection and may overtake the odometry (it
  // is then unmatched and dropped by design): if no command comes, it is sent once more.
  std::optional<geometry_msgs::WrenchStamped> step(const Vector3& p_W = kReference_W,
                                                   const Quaternion& q_WB = Quaternion::Identity(),
                                                   const Wrench& estimate_B = Wrench::Zero(),
                                                   bool publish_clock = true) {
    now_ns_ += kSample_ns;
    const std::int64_t t_ns = now_ns_;
    if (publish_clock) publishClock(t_ns);
    commands_.erase(t_ns);
    publishOdometry(t_ns, p_W, q_WB);
    publishEstimate(t_ns, estimate_B);
    if (!waitFor([&] { return commands_.count(t_ns) > 0; }, 0.5)) {
      publishEstimate(t_ns, estimate_B);
      if (!waitFor([&] { return commands_.count(t_ns) > 0; }, 3.0)) return std::nullopt;
    }
    return commands_.at(t_ns);
  }

  void advanceClock(std::int64_t dt_ns) {
    now_ns_ += dt_ns;
    publishClock(now_ns_);
  }

  void publishClock(std::int64_t t_ns) {
    rosgraph_msgs::Clock c;
    c.clock = stampOf(t_ns);
    clock_pub_.publish(c);
  }

  void publishOdometry(std::int64_t t_ns, const Vector3& p_W, const Quaternion& q_WB) {
    OdometryState state;
    state.p_W = p_W;
    state.q_WB = q_WB;
    odometry_pub_.publish(toMsg(state, stampOf(t_ns)));
  }

  void publishEstimate(std::int64_t t_ns, const Wrench& w) {
    geometry_msgs::WrenchStamped m;
    m.header.stamp = stampOf(t_ns);
    m.header.frame_id = "base_link";
    m.wrench = toMsg(w);
    estimate_pub_.publish(m);
  }

  // Keeps sim time going with normal samples at the reference until a new snapshot satisfies pred (the first
  // new one may have been in flight, so at least two are seen).
  template <typename Pred>
  bool waitForDiagnostics(Pred pred, double timeout_s = 5.0) {
    const int count = diag_count_;
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout_s);
    while (ros::ok() && ros::WallTime::now() < end) {
      if (!step().has_value()) return false;
      if (diag_count_ >= count + 2 && pred(diag_)) return true;
    }
    return false;
  }
  Diagnostics freshDiagnostics() {
    waitForDiagnostics([](const Diagnostics&) { return true; });
    return diag_;
  }

  void onCommand(const geometry_msgs::WrenchStamped::ConstPtr& m) {
    commands_[static_cast<std::int64_t>(m->header.stamp.toNSec())] = *m;
  }

  void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
    for (const auto& s : m->status) {
      if (s.name.find("impedance_controller") == std::string::npos) continue;
      diag_.level = s.level;
      diag_.values.clear();
      for (const auto& kv : s.values) diag_.values[kv.key] = kv.value;
      ++diag_count_;
    }
  }

  Wrench hover() const {
    Wrench w = Wrench::Zero();
    w[2] = mg_;
    return w;
  }

  ros::NodeHandle nh_;
  VehicleModel vehicle_;
  std::string controller_path_;
  double mg_ = 0.0;
  ros::Publisher clock_pub_, odometry_pub_, estimate_pub_, pose_pub_;
  ros::Subscriber command_sub_, diag_sub_;
  std::map<std::int64_t, geometry_msgs::WrenchStamped> commands_;  // by stamp [ns]
  Diagnostics diag_;
  int diag_count_ = 0;
  std::int64_t now_ns_ = kStart_ns;  // sim time of the last /clock (and of the last sample)
};

std::unique_ptr<ControllerHarness> g_h;

void expectWrench(const std::optional<geometry_msgs::WrenchStamped>& cmd, const Wrench& expected, double tol,
                  const std::string& what) {
  ASSERT_TRUE(cmd.has_value()) << what << ": no command/wrench";
  EXPECT_EQ(cmd->header.frame_id, "base_link") << what;
  const Wrench w = toWrench(cmd->wrench);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(w[i], expected[i], tol) << what << ", axis " << i;
}

bool setPreset(const std::string& name, SetPreset::Response* res) {
  SetPreset srv;
  srv.request.name = name;
  const bool ok = ros::service::call("impedance_controller/set_preset", srv);
  *res = srv.response;
  return ok;
}

bool reconfigure(const std::string& name, double value, dynamic_reconfigure::Config* reply) {
  dynamic_reconfigure::Reconfigure srv;
  dynamic_reconfigure::DoubleParameter p;
  p.name = name;
  p.value = value;
  srv.request.config.doubles.push_back(p);
  const bool ok = ros::service::call("impedance_controller/set_parameters", srv);
  *reply = srv.response.config;
  return ok;
}

std::optional<double> findDouble(const dynamic_reconfigure::Config& c, const std::string& name) {
  for (const auto& d : c.doubles)
    if (d.name == name) return d.value;
  return std::nullopt;
}

// 0.1 m off along x_W, level: -K~ x_err on top of hover (zero velocity and estimate: no damping, no inertia term).
Wrench offsetCommand(double stiffness_n_m) {
  Wrench w = g_h->hover();
  w[0] = -stiffness_n_m * 0.1;
  return w;
}
const Vector3 kOffset_W = kReference_W + Vector3(0.1, 0.0, 0.0);

TEST(ImpedanceControllerWiring, HoversAtTheReferenceAndPullsBackAnOffset) {
  const std::int64_t t_ns = g_h->now_ns_ + kSample_ns;
  const auto cmd = g_h->step();
  expectWrench(cmd, g_h->hover(), 1e-9, "at the reference");
  ASSERT_TRUE(cmd.has_value());
  EXPECT_EQ(cmd->header.stamp, stampOf(t_ns));
  expectWrench(g_h->step(kOffset_W), offsetCommand(kStiffness_n_m), 1e-6, "0.1 m along x_W");
}

// command/wrench_bias: one not in base_link and one beyond max_bias_force_n are refused and counted; an accepted
// one is cancelled from its apply_from sample on. rope_pull_5 is body-frame m* = 5: by hand, an estimate b of
// -2 N along z_b is all external before (hover + (1/5 - 1) b = +1.6 N), the model's own from apply_from
// (hover - b = +2.0 N), and with no estimate afterwards hover - M~^-1 b = +0.4 N.
TEST(ImpedanceControllerWiring, AWrenchBiasIsCheckedThenCancelledFromItsSample) {
  ros::Publisher pub = g_h->nh_.advertise<omav_inspection::WrenchBias>("command/wrench_bias", 10);
  ASSERT_TRUE(g_h->waitFor([&] { return pub.getNumSubscribers() > 0; }, 10.0));
  ros::WallDuration(0.3).sleep();
  const auto bias = [&](const char* frame, const Wrench& w, std::int64_t stamp_ns, std::int64_t from_ns) {
    omav_inspection::WrenchBias m;
    m.header.stamp = stampOf(stamp_ns);
    m.header.frame_id = frame;
    m.apply_from = stampOf(from_ns);
    m.bias = toMsg(w);
    pub.publish(m);
  };
  const Diagnostics before = g_h->freshDiagnostics();
  Wrench b = Wrench::Zero();
  b[2] = -2.0;
  Wrench big = Wrench::Zero();
  big[2] = -20.0;
  bias("world", b, g_h->now_ns_, g_h->now_ns_);
  bias("base_link", big, g_h->now_ns_, g_h->now_ns_);
  EXPECT_TRUE(g_h->waitForDiagnostics([&](const Diagnostics& d) {
    return d.count("bias_frame") >= before.count("bias_frame") + 1 &&
           d.count("bias_invalid") >= before.count("bias_invalid") + 1;
  })) << "the refusals are counted";
  Wrench external = g_h->hover(), cancelled = g_h->hover(), after = g_h->hover();
  external[2] += 1.6, cancelled[2] += 2.0, after[2] += 0.4;
  expectWrench(g_h->step(kReference_W, Quaternion::Identity(), b), external, 1e-6, "refused biases: all external");

  bias("base_link", b, g_h->now_ns_, g_h->now_ns_ + 2 * kSample_ns);
  ros::WallDuration(0.3).sleep();  // delivered before its sample: the test drives the clock
  expectWrench(g_h->step(kReference_W, Quaternion::Identity(), b), external, 1e-6, "before apply_from");
  expectWrench(g_h->step(kReference_W, Quaternion::Identity(), b), cancelled, 1e-6, "from apply_from");
  expectWrench(g_h->step(), after, 1e-6, "no estimate, the bias cancelled");
  EXPECT_TRUE(g_h->waitForDiagnostics([](const Diagnostics& d) { return d.count("biases_applied") >= 1; }));

  bias("base_link", Wrench::Zero(), g_h->now_ns_, g_h->now_ns_ + kSample_ns);  // back to the paper's law
  ros::WallDuration(0.3).sleep();
  g_h->step();
  expectWrench(g_h->step(), g_h->hover(), 1e-9, "the zero bias");
}

TEST(ImpedanceControllerWiring, DropsANanEstimateAndANanOdometry) {
  const Diagnostics before = g_h->freshDiagnostics();
  const long estimates_before = before.count("estimate_invalid"), odometry_before = before.count("odometry_invalid");
  ASSERT_GE(estimates_before, 0) << "no diagnostics from the controller";
  ASSERT_GE(odometry_before, 0);

  // Valid odometry, NaN estimate.
  g_h->now_ns_ += kSample_ns;
  const std::int64_t t1 = g_h->now_ns_;
  g_h->publishClock(t1);
  g_h->publishOdometry(t1, kReference_W, Quaternion::Identity());
  Wrench nan_estimate = Wrench::Zero();
  nan_estimate[4] = std::numeric_limits<double>::quiet_NaN();
  g_h->publishEstimate(t1, nan_estimate);
  // NaN odometry, valid estimate.
  g_h->now_ns_ += kSample_ns;
  const std::int64_t t2 = g_h->now_ns_;
  g_h->publishClock(t2);
  g_h->publishOdometry(t2, Vector3(std::numeric_limits<double>::quiet_NaN(), 0.0, 1.0), Quaternion::Identity());
  g_h->publishEstimate(t2, Wrench::Zero());
  EXPECT_FALSE(g_h->waitFor([&] { return g_h->commands_.count(t1) + g_h->commands_.count(t2) > 0; }, 0.5))
      << "a NaN input produced a command";

  EXPECT_TRUE(g_h->waitForDiagnostics([&](const Diagnostics& d) {
    return d.count("estimate_invalid") >= estimates_before + 1 && d.count("odometry_invalid") >= odometry_before + 1;
  }));
  const Diagnostics after = g_h->freshDiagnostics();
  EXPECT_EQ(after.count("estimate_invalid"), estimates_before + 1);
  EXPECT_EQ(after.count("odometry_invalid"), odometry_before + 1);
  EXPECT_EQ(g_h->commands_.count(t1) + g_h->commands_.count(t2), 0u);
  expectWrench(g_h->step(), g_h->hover(), 1e-9, "after the dropped inputs");
}

TEST(ImpedanceControllerWiring, StaleOdometryCommandsTheFailsafeDescentUntilOdometryReturns) {
  const double roll = 0.2;  // [rad] the last attitude before odometry stops
  ASSERT_TRUE(g_h->step(kReference_W, Quaternion(Eigen::AngleAxisd(roll, Vector3::UnitX()))).has_value());
  const std::int64_t last_ns = g_h->now_ns_;

  g_h->advanceClock(300'000'000);  // 0.3 s of sim time without odometry (timeout 0.1 s)
  auto failsafe = [&]() -> std::optional<geometry_msgs::WrenchStamped> {
    const auto it = g_h->commands_.upper_bound(last_ns + 100'000'000);
    if (it == g_h->commands_.end()) return std::nullopt;
    return it->second;
  };
  ASSERT_TRUE(g_h->waitFor([&] { return failsafe().has_value(); }, 5.0)) << "no failsafe command";
  // 0.9 m g along world z seen from the rolled body: R_x(roll)^T e_z = (0, sin roll, cos roll); no torque.
  Wrench expected = Wrench::Zero();
  expected[1] = 0.9 * g_h->mg_ * std::sin(roll);
  expected[2] = 0.9 * g_h->mg_ * std::cos(roll);
  expectWrench(failsafe(), expected, 1e-9, "failsafe");

  // Diagnostics report ERROR while time goes on without odometry.
  bool error_seen = false;
  const int diag_count = g_h->diag_count_;
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(5.0);
  while (!error_seen && ros::ok() && ros::WallTime::now() < end) {
    g_h->advanceClock(10'000'000);
    g_h->waitFor([] { return false; }, 0.005);
    error_seen = g_h->diag_count_ >= diag_count + 2 && g_h->diag_.level == diagnostic_msgs::DiagnosticStatus::ERROR &&
                 g_h->diag_.count("failsafe_commands") > 0;
  }
  EXPECT_TRUE(error_seen) << "level " << g_h->diag_.level << ", failsafe_commands "
                          << g_h->diag_.count("failsafe_commands");

  // Odometry + estimate return, with the clock (the timer is silent while odometry is fresh): each of the
  // first recovery_samples - 1 fresh samples is answered with the failsafe command, stamped like it; the
  // next one gets the normal command and releases it.
  const int recovery =
      omav_inspection::failsafeParamsFromYaml(YAML::LoadFile(g_h->controller_path_), g_h->controller_path_)
          .recovery_samples;
  ASSERT_GT(recovery, 1);
  Wrench level_failsafe = Wrench::Zero();
  level_failsafe[2] = 0.9 * g_h->mg_;
  for (int k = 1; k < recovery; ++k)
    expectWrench(g_h->step(kReference_W, Quaternion::Identity(), Wrench::Zero()), level_failsafe, 1e-9,
                 "fresh sample during recovery");
  expectWrench(g_h->step(kReference_W, Quaternion::Identity(), Wrench::Zero()), g_h->hover(), 1e-9, "odometry back");
  EXPECT_TRUE(g_h->waitForDiagnostics(
      [](const Diagnostics& d) { return d.level != diagnostic_msgs::DiagnosticStatus::ERROR; }));
}

TEST(ImpedanceControllerWiring, SetPresetRefusesAPresetForAnotherArmAndKeepsTheOldOne) {
  // With an estimate of 1 N along x_b the body-frame multiplier shows: (1 / m*_x - 1) * 1 N.
  Wrench estimate = Wrench::Zero();
  estimate[0] = 1.0;
  Wrench expected = g_h->hover();
  expected[0] = 1.0 / 5.0 - 1.0;  // rope_pull_5: m*_x = 5
  expectWrench(g_h->step(kReference_W, Quaternion::Identity(), estimate), expected, 1e-9, "rope_pull_5");

  SetPreset::Response res;
  ASSERT_TRUE(setPreset("tof_servoing", &res));
  EXPECT_FALSE(res.success);
  EXPECT_NE(res.message.find("30"), std::string::npos) << res.message;
  EXPECT_NE(res.message.find("90"), std::string::npos) << res.message;
  EXPECT_TRUE(g_h->waitForDiagnostics([](const Diagnostics& d) { return d.text("preset") == "rope_pull_5"; }))
      << "preset " << g_h->diag_.text("preset");
  expectWrench(g_h->step(kReference_W, Quaternion::Identity(), estimate), expected, 1e-9, "after the refusal");

  ASSERT_TRUE(setPreset("rope_pull_1", &res));
  EXPECT_TRUE(res.success) << res.message;
  EXPECT_TRUE(g_h->waitForDiagnostics([](const Diagnostics& d) { return d.text("preset") == "rope_pull_1"; }))
      << "preset " << g_h->diag_.text("preset");
  expected[0] = 1.0 / 0.25 - 1.0;  // rope_pull_1: m*_x = 0.25
  expectWrench(g_h->step(kReference_W, Quaternion::Identity(), estimate), expected, 1e-9, "rope_pull_1");
}

TEST(ImpedanceControllerWiring, ReconfigureRefusesAZeroStiffnessAndAcceptsAPositiveOne) {
  dynamic_reconfigure::Config reply;
  ASSERT_TRUE(reconfigure("stiffness_translational_n_m", 0.0, &reply));
  EXPECT_EQ(findDouble(reply, "stiffness_translational_n_m"), std::optional<double>(kStiffness_n_m));
  expectWrench(g_h->step(kOffset_W), offsetCommand(kStiffness_n_m), 1e-6, "after the refused 0 N/m");

  ASSERT_TRUE(reconfigure("stiffness_translational_n_m", 100.0, &reply));
  EXPECT_EQ(findDouble(reply, "stiffness_translational_n_m"), std::optional<double>(100.0));
  expectWrench(g_h->step(kOffset_W), offsetCommand(100.0), 1e-6, "after the accepted 100 N/m");
}

// A preset switch must reach the dynamic_reconfigure server: otherwise the next accepted reconfigure writes the
// previous preset's multipliers back under the new preset's name (a defect this test found).
TEST(ImpedanceControllerWiring, ReconfigureAfterSetPresetKeepsThatPresetsApparentInertia) {
  Wrench estimate = Wrench::Zero();
  estimate[0] = 1.0;
  // Alternate presets, so that whichever multipliers the server holds, one switch differs from them.
  const std::pair<const char*, double> presets[] = {{"rope_pull_5", 5.0}, {"rope_pull_1", 0.25}, {"rope_pull_5", 5.0}};
  for (const auto& [name, m_x] : presets) {
    SetPreset::Response res;
    dynamic_reconfigure::Config reply;
    ASSERT_TRUE(setPreset(name, &res) && res.success) << res.message;
    ASSERT_TRUE(reconfigure("stiffness_translational_n_m", kStiffness_n_m, &reply));
    EXPECT_EQ(findDouble(reply, "m_x"), std::optional<double>(m_x)) << name;
    Wrench expected = g_h->hover();
    expected[0] = 1.0 / m_x - 1.0;
    expectWrench(g_h->step(kReference_W, Quaternion::Identity(), estimate), expected, 1e-9,
                 std::string(name) + " after an accepted reconfigure");
  }
}

// command/trajectory with knots every 0.1 s on x(tau) = x0 + v0 tau + a tau^2 / 2 from the hold pose (a quadratic:
// the quintic Hermite reproduces it exactly), the first knot 40 ms ahead. Odometry sits on that curve with its
// velocity at every stamp (none of them a knot time but the knots themselves): x_err = v_err = 0, omega = 0, so
// Eq. (6) leaves g + M v_dot_ref = [m a, 0, m g, 0, 0, 0] with the mass of vehicle.yaml; a reference sampled at
// any other time than the stamp leaves K~ x_err + D~ v_err, >= 0.05 N per 4 ms of offset. Before the first knot
// the old set point holds (hover); after the last, its pose at rest (hover there), trajectory_ended once.
TEST(ImpedanceControllerWiring, SamplesAMultiPointTrajectoryAtEachOdometryStamp) {
  const double v0 = 0.2, a = 0.5;                                  // [m/s], [m/s^2] along x_W
  const std::int64_t lead_ns = 40'000'000, knot_ns = 100'000'000;  // first knot 40 ms ahead, then 0.1 s
  const int knots = 6;                                             // 0.5 s of trajectory
  ros::Publisher pub = g_h->nh_.advertise<trajectory_msgs::MultiDOFJointTrajectory>("command/trajectory", 10);
  ASSERT_TRUE(g_h->waitFor([&] { return pub.getNumSubscribers() > 0; }, 10.0));
  ros::WallDuration(0.3).sleep();
  const Diagnostics before = g_h->freshDiagnostics();
  ASSERT_GE(before.count("trajectory_ended"), 0) << "no trajectory_ended in diagnostics";

  const std::int64_t t0_ns = g_h->now_ns_ + lead_ns;  // first knot
  auto x = [&](std::int64_t t_ns) {
    const double tau = std::max(0.0, (t_ns - t0_ns) * 1e-9);
    return std::make_pair(v0 * tau + 0.5 * a * tau * tau, v0 + a * tau);  // x - x0 [m], v [m/s]
  };
  trajectory_msgs::MultiDOFJointTrajectory m;
  m.header.stamp = stampOf(g_h->now_ns_);
  m.header.frame_id = "world";
  for (int k = 0; k < knots; ++k) {
    const std::int64_t t_ns = t0_ns + k * knot_ns;
    trajectory_msgs::MultiDOFJointTrajectoryPoint pt;
    pt.time_from_start.fromNSec(static_cast<std::uint64_t>(t_ns - g_h->now_ns_));
    pt.transforms.resize(1);
    pt.transforms[0].translation.x = kReference_W.x() + x(t_ns).first;
    pt.transforms[0].translation.y = kReference_W.y();
    pt.transforms[0].translation.z = kReference_W.z();
    pt.transforms[0].rotation.w = 1.0;
    pt.velocities.resize(1);
    pt.velocities[0].linear.x = x(t_ns).second;
    pt.accelerations.resize(1);
    pt.accelerations[0].linear.x = a;
    m.points.push_back(pt);
  }
  trajectory_msgs::MultiDOFJointTrajectory bad = m;  // knot 3 not after knot 2: refused as a whole
  bad.points[3].time_from_start = bad.points[2].time_from_start;
  pub.publish(bad);
  pub.publish(m);
  ros::WallDuration(0.3).sleep();  // both delivered before the clock moves on

  // One sample with odometry on the curve (level, v_B = v_W): /clock, odometry, estimate, the command.
  auto stepOnCurve = [&]() -> std::optional<geometry_msgs::WrenchStamped> {
    g_h->now_ns_ += kSample_ns;
    const std::int64_t t_ns = g_h->now_ns_;
    g_h->publishClock(t_ns);
    g_h->commands_.erase(t_ns);
    OdometryState o;
    o.p_W = kReference_W + Vector3(x(t_ns).first, 0.0, 0.0);
    o.v_B[0] = t_ns >= t0_ns ? x(t_ns).second : 0.0;
    g_h->odometry_pub_.publish(toMsg(o, stampOf(t_ns)));
    for (double wait_s : {0.5, 3.0}) {  // the estimate may overtake its odometry (then dropped): send it again
      g_h->publishEstimate(t_ns, Wrench::Zero());
      if (g_h->waitFor([&] { return g_h->commands_.count(t_ns) > 0; }, wait_s)) return g_h->commands_.at(t_ns);
    }
    return std::nullopt;
  };
  Wrench on_curve = g_h->hover();
  on_curve[0] = g_h->vehicle_.mass_kg * a;  // M v_dot_ref, x
  const std::int64_t end_ns = t0_ns + (knots - 1) * knot_ns;
  int between_knots = 0;
  while (g_h->now_ns_ + kSample_ns <= end_ns + 20 * kSample_ns) {
    const std::int64_t t_ns = g_h->now_ns_ + kSample_ns;
    const bool on = t_ns >= t0_ns && t_ns <= end_ns;
    between_knots += on && (t_ns - t0_ns) % knot_ns != 0;
    const std::string what = "t - t0 = " + std::to_string((t_ns - t0_ns) * 1e-9) + " s";
    if (t_ns > end_ns) {  // held at the last knot at rest: the vehicle there, at rest
      expectWrench(g_h->step(kReference_W + Vector3(x(end_ns).first, 0.0, 0.0)), g_h->hover(), 1e-6, what);
    } else {
      expectWrench(stepOnCurve(), on ? on_curve : g_h->hover(), 1e-6, what);
    }
    if (::testing::Test::HasFailure()) break;
  }
  EXPECT_GE(between_knots, 100);

  EXPECT_TRUE(g_h->waitForDiagnostics([&](const Diagnostics& d) {
    return d.count("trajectory_ended") == before.count("trajectory_ended") + 1;
  })) << "trajectory_ended "
      << g_h->diag_.count("trajectory_ended");
  const Diagnostics after = g_h->freshDiagnostics();  // once per trajectory, not once per held sample
  EXPECT_EQ(after.count("trajectory_ended"), before.count("trajectory_ended") + 1);
  EXPECT_EQ(after.count("reference_invalid"), before.count("reference_invalid") + 1);
  EXPECT_EQ(after.count("reference_fresh"), before.count("reference_fresh") + 1);
}

}  // namespace
}  // namespace omav_inspection

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "rostest_impedance_controller");
  ros::NodeHandle nh;
  omav_inspection::g_h = std::make_unique<omav_inspection::ControllerHarness>();
  if (!omav_inspection::g_h->connect()) {
    ADD_FAILURE() << "impedance_controller nodelet did not come up";
    return 1;
  }
  const int result = RUN_ALL_TESTS();
  omav_inspection::g_h.reset();
  return result;
}
