// SPDX-License-Identifier: BSD-3-Clause
// Fault-injection suite: the onboard stack (launch/stack.launch: frames, wrench estimator, impedance controller,
// allocator) in one nodelet manager on sim time, one fault per process. test/fault_injection.test.in is
// instantiated once per fault by test/CMakeLists.txt and names the fault in the private parameter ~fault; this
// node runs the TEST of that name (and FaultSelection.IsKnown, which fails for a name no TEST has).
//
// This node plays the plant, in lockstep at 250 Hz of sim time: it owns /clock (from 100 s) and per sample
// publishes /clock t, a level hover at p = (0, 0, 1) with zero (body-frame) twist stamped t, and waits up to
// 1 s of wall time for the command/actuators stamped t (advancing anyway when none comes). Faults are injected
// on the stack's inputs (odometry, command/wrench, command/trajectory, command/pose, wrench_estimate), by
// changing what the plant publishes (no odometry, frozen or lagging stamps, the clock jumping back, a flood),
// by unloading a nodelet through the manager, by dynamic_reconfigure, or by launching with a bad vehicle file.
//
// Every case checks every command/actuators message (6 finite angles within the tilt limits, 12 finite speeds
// within the rotor speed limits of config/vehicle.yaml, read here; stamps strictly increasing), every
// command/wrench and wrench_estimate the stack publishes (finite), and, where the flight goes on, that it comes
// back to normal: each fresh sample answered by a command that is not the failsafe one, controller diagnostics
// not ERROR. The physics of a check (vertical force sum_g thrust_g cos(tilt_g), roll torque) is computed here
// from the vehicle file, not by the stack's allocator or forward model. Diagnostics keys follow the stack's
// counter scheme `<input>_<what>`; a missing key reads as -1 and a failed check prints the whole status.
// No assertion depends on wall time except generous waits for messages.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <dynamic_reconfigure/Config.h>
#include <dynamic_reconfigure/Reconfigure.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/WrenchStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <nodelet/NodeletUnload.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <trajectory_msgs/MultiDOFJointTrajectory.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "omav_inspection/Actuators.h"
#include "ros_test_helpers.h"

namespace omav_inspection {
namespace {

using Vec3 = Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;

constexpr std::int64_t kStart_ns = 100'000'000'000;  // [ns] first /clock: 100 s
constexpr std::int64_t kSample_ns = 4'000'000;       // [ns] 250 Hz
constexpr std::int64_t kMs_ns = 1'000'000;           // [ns]
constexpr std::int64_t kS_ns = 1'000'000'000;        // [ns]
constexpr double kAnswerWait_s = 1.0;                // [s] wall: lockstep wait for the actuators of a sample
constexpr double kDegradedWait_s = 0.02;  // [s] wall: the same after an unanswered sample (bounds a dead chain)
constexpr double kIdleWait_s = 0.003;     // [s] wall: a sample no answer is expected for
constexpr double kPoll_s = 0.0002;        // [s] wall: spin period while waiting
const double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string g_fault;  // ~fault

ros::Time stampOf(std::int64_t ns) {
  ros::Time t;
  t.fromNSec(static_cast<std::uint64_t>(ns));
  return t;
}
std::int64_t nsOf(const ros::Time& t) { return static_cast<std::int64_t>(t.toNSec()); }
double secondsOf(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }
std::string timeText(std::int64_t ns) {
  std::ostringstream s;
  s.precision(12);
  s << secondsOf(ns) << " s";
  return s.str();
}

template <typename Pred>
bool waitFor(Pred pred, double timeout_s) {
  return test::waitFor(pred, timeout_s, kPoll_s);
}
void spinFor(double wall_s) {
  waitFor([] { return false; }, wall_s);
}

// ---- what the files say (read here with yaml-cpp: the expected limits come from the files) ----

// config/vehicle.yaml: mass, geometry, rotor and tilt limits.
struct VehicleFile {
  double mass_kg = 0.0, gravity_m_s2 = 0.0, arm_length_m = 0.0, first_azimuth_rad = 0.0, k_f = 0.0;
  double speed_min_rad_s = 0.0, speed_max_rad_s = 0.0, tilt_min_rad = 0.0, tilt_max_rad = 0.0;
  double mg() const { return mass_kg * gravity_m_s2; }

  static VehicleFile load(const std::string& path) {
    const YAML::Node y = YAML::LoadFile(path);
    constexpr double kDeg = M_PI / 180.0;
    VehicleFile v;
    v.mass_kg = y["body"]["mass_kg"].as<double>();
    v.gravity_m_s2 = y["body"]["gravity_m_s2"].as<double>();
    const YAML::Node g = y["rotor_groups"];
    v.arm_length_m = g["arm_length_m"].as<double>();
    v.first_azimuth_rad = g["first_group_azimuth_deg"].as<double>() * kDeg;
    v.k_f = g["thrust_coefficient_n_s2"].as<double>();
    v.speed_min_rad_s = g["rotor_speed_min_rad_s"].as<double>();
    v.speed_max_rad_s = g["rotor_speed_max_rad_s"].as<double>();
    v.tilt_min_rad = y["tilt"]["min_deg"].as<double>() * kDeg;
    v.tilt_max_rad = y["tilt"]["max_deg"].as<double>() * kDeg;
    return v;
  }
};

std::optional<double> findNumber(const YAML::Node& node, const std::string& key) {
  if (!node.IsMap()) return std::nullopt;
  for (const auto& kv : node) {
    if (kv.first.as<std::string>() == key && kv.second.IsScalar()) return kv.second.as<double>();
    if (const auto found = findNumber(kv.second, key)) return found;
  }
  return std::nullopt;
}

// config/controller.yaml: the failsafe and the reference timeout.
struct ControllerFile {
  double odometry_timeout_s = 0.0, thrust_fraction = 0.0;
  int recovery_samples = 0;
  double reference_timeout_s = 0.5;  // [s] the contract's value when the file does not (yet) name it

  static ControllerFile load(const std::string& path) {
    const YAML::Node y = YAML::LoadFile(path);
    ControllerFile c;
    c.odometry_timeout_s = y["failsafe"]["odometry_timeout_s"].as<double>();
    c.thrust_fraction = y["failsafe"]["thrust_fraction"].as<double>();
    c.recovery_samples = y["failsafe"]["recovery_samples"].as<int>();
    if (const auto t = findNumber(y, "reference_timeout_s")) c.reference_timeout_s = *t;
    return c;
  }
};

// ---- independent physics of an actuator command (vehicle_model.h conventions, computed here) ----
// Group g at azimuth gamma_g = first + 60 g deg, p_g = L e_r,g; thrust 2 k_f w^2 (k_f (w0^2 + w1^2)) along
// d_g = cos(alpha) z_b + sin(alpha) e_t,g with e_t,g = z_b x e_r,g. Torque about O_b: sum p_g x f_g (the rotors'
// axial offsets lie along d_g and add nothing; equal counter-rotating speeds cancel the drag torques).
struct BodyWrench {
  Vec3 force = Vec3::Zero(), torque = Vec3::Zero();
  double vertical() const { return force.z(); }  // sum_g thrust_g cos(tilt_g)
};

BodyWrench wrenchOf(const Actuators& m, const VehicleFile& v) {
  BodyWrench w;
  if (m.angles.size() != 6 || m.angular_velocities.size() != 12) return w;
  for (int g = 0; g < 6; ++g) {
    const double gamma = v.first_azimuth_rad + g * (M_PI / 3.0);
    const Vec3 e_r(std::cos(gamma), std::sin(gamma), 0.0);
    const Vec3 e_t = Vec3::UnitZ().cross(e_r);
    const double w0 = m.angular_velocities[2 * g], w1 = m.angular_velocities[2 * g + 1];
    const double thrust = v.k_f * (w0 * w0 + w1 * w1);
    const double a = m.angles[g];
    const Vec3 f = thrust * (std::cos(a) * Vec3::UnitZ() + std::sin(a) * e_t);
    w.force += f;
    w.torque += (v.arm_length_m * e_r).cross(f);
  }
  return w;
}

std::string describe(const Actuators& m) {
  std::ostringstream s;
  s.precision(10);
  s << "actuators stamped " << timeText(nsOf(m.header.stamp)) << ": angles [";
  for (std::size_t i = 0; i < m.angles.size(); ++i) s << (i ? ", " : "") << m.angles[i];
  s << "], speeds [";
  for (std::size_t i = 0; i < m.angular_velocities.size(); ++i) s << (i ? ", " : "") << m.angular_velocities[i];
  s << "]";
  return s.str();
}

// ---- diagnostics: the latest status per flight nodelet, and every one received ----

enum class Nodelet { kController = 0, kEstimator = 1, kAllocator = 2 };
constexpr std::array<Nodelet, 3> kNodelets{{Nodelet::kController, Nodelet::kEstimator, Nodelet::kAllocator}};
const char* nameOf(Nodelet n) {
  switch (n) {
    case Nodelet::kController:
      return "impedance_controller";
    case Nodelet::kEstimator:
      return "wrench_estimator";
    case Nodelet::kAllocator:
      return "allocator";
  }
  return "?";
}

constexpr int kOk = diagnostic_msgs::DiagnosticStatus::OK;
constexpr int kWarn = diagnostic_msgs::DiagnosticStatus::WARN;
constexpr int kError = diagnostic_msgs::DiagnosticStatus::ERROR;

struct Status {
  bool valid = false;  // false: no report received
  int level = -1;
  std::string name, message;
  std::vector<std::pair<std::string, std::string>> values;
  std::int64_t stamp_ns = 0;  // header stamp of its DiagnosticArray (the nodelet's sim time)

  // A counter; -1 when the key is missing or not a number.
  long count(const std::string& key) const {
    for (const auto& [k, v] : values) {
      if (k != key) continue;
      char* end = nullptr;
      const double d = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || !std::isfinite(d)) return -1;
      return static_cast<long>(d);
    }
    return -1;
  }
  std::string describe() const {
    if (!valid) return "(no status received)";
    std::ostringstream s;
    static const char* kLevels[] = {"OK", "WARN", "ERROR", "STALE"};
    s << "'" << name << "' at " << timeText(stamp_ns) << " ["
      << (level >= 0 && level <= 3 ? kLevels[level] : std::to_string(level).c_str()) << "] \"" << message << "\" {";
    for (std::size_t i = 0; i < values.size(); ++i) s << (i ? ", " : "") << values[i].first << ": " << values[i].second;
    s << "}";
    return s.str();
  }
};

class DiagnosticsReader {
 public:
  explicit DiagnosticsReader(ros::NodeHandle& nh)
      : sub_(nh.subscribe("/diagnostics", 1000, &DiagnosticsReader::onDiagnostics, this)) {}

  const std::vector<Status>& history(Nodelet n) const { return history_[static_cast<int>(n)]; }
  Status latest(Nodelet n) const { return history(n).empty() ? Status() : history(n).back(); }

 private:
  void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
    for (const auto& s : m->status) {
      int index = -1;
      if (s.name.find("impedance_controller") != std::string::npos)
        index = static_cast<int>(Nodelet::kController);
      else if (s.name.find("wrench_estimator") != std::string::npos)
        index = static_cast<int>(Nodelet::kEstimator);
      else if (s.name.find("allocation") != std::string::npos)
        index = static_cast<int>(Nodelet::kAllocator);
      if (index < 0) continue;
      Status st;
      st.valid = true;
      st.level = s.level;
      st.name = s.name;
      st.message = s.message;
      for (const auto& kv : s.values) st.values.emplace_back(kv.key, kv.value);
      st.stamp_ns = nsOf(m->header.stamp);
      history_[index].push_back(std::move(st));
    }
  }

  ros::Subscriber sub_;
  std::array<std::vector<Status>, 3> history_;
};

// ---- every command/actuators message checked: sizes, finite, limits, stamps strictly increasing ----

class ActuatorMonitor {
 public:
  ActuatorMonitor(ros::NodeHandle& nh, const VehicleFile& v)
      : vehicle_(v),
        sub_(nh.subscribe("command/actuators", 1000, &ActuatorMonitor::onActuators, this,
                          ros::TransportHints().tcpNoDelay())) {}

  // The clock jumped back on purpose: the next stamp may be anything; strictly increasing again after it.
  void newTimeline() {
    new_timeline_ = true;
    by_stamp_.clear();
  }
  bool answered(std::int64_t t_ns) const { return by_stamp_.count(t_ns) > 0; }
  const Actuators* at(std::int64_t t_ns) const {
    const auto it = by_stamp_.find(t_ns);
    return it == by_stamp_.end() ? nullptr : &it->second;
  }
  const std::vector<Actuators>& all() const { return all_; }
  std::size_t count() const { return all_.size(); }
  std::size_t violations() const { return violations_; }
  const std::string& firstViolation() const { return first_violation_; }
  std::size_t publishers() const { return sub_.getNumPublishers(); }

 private:
  void onActuators(const Actuators::ConstPtr& m) {
    const std::int64_t t = nsOf(m->header.stamp);
    std::string why;
    if (m->angles.size() != 6 || m->angular_velocities.size() != 12) {
      why = "wrong sizes (" + std::to_string(m->angles.size()) + " angles, " +
            std::to_string(m->angular_velocities.size()) + " speeds)";
    } else {
      for (std::size_t g = 0; g < 6 && why.empty(); ++g) {
        const double a = m->angles[g];
        if (!std::isfinite(a))
          why = "angle " + std::to_string(g) + " not finite";
        else if (a < vehicle_.tilt_min_rad - 1e-9 || a > vehicle_.tilt_max_rad + 1e-9)
          why = "angle " + std::to_string(g) + " outside the tilt limits";
      }
      for (std::size_t i = 0; i < 12 && why.empty(); ++i) {
        const double w = m->angular_velocities[i];
        if (!std::isfinite(w))
          why = "speed " + std::to_string(i) + " not finite";
        else if (w < vehicle_.speed_min_rad_s - 1e-6 || w > vehicle_.speed_max_rad_s + 1e-6)
          why = "speed " + std::to_string(i) + " outside [" + std::to_string(vehicle_.speed_min_rad_s) + ", " +
                std::to_string(vehicle_.speed_max_rad_s) + "] rad/s";
      }
    }
    if (why.empty() && !new_timeline_ && have_last_ && t <= last_ns_)
      why = "stamp not after the previous one (" + timeText(last_ns_) + ")";
    if (!why.empty()) {
      if (violations_ == 0) first_violation_ = why + ": " + describe(*m);
      ++violations_;
    }
    new_timeline_ = false;
    have_last_ = true;
    last_ns_ = t;
    all_.push_back(*m);
    by_stamp_.emplace(t, *m);  // the first answer for a stamp
  }

  VehicleFile vehicle_;
  ros::Subscriber sub_;
  std::vector<Actuators> all_;
  std::map<std::int64_t, Actuators> by_stamp_;  // this timeline's answers
  bool new_timeline_ = false, have_last_ = false;
  std::int64_t last_ns_ = 0;
  std::size_t violations_ = 0;
  std::string first_violation_;
};

// ---- command/wrench and wrench_estimate as the stack publishes them (this node's own injections excluded) ----

struct StampedWrench {
  std::int64_t stamp_ns = 0;
  Vec3 force = Vec3::Zero(), torque = Vec3::Zero();
  std::string frame;
  std::size_t index = 0;  // receive order
  bool finite() const { return force.allFinite() && torque.allFinite(); }
};

std::string describe(const StampedWrench& w) {
  std::ostringstream s;
  s.precision(10);
  s << "[" << w.force.transpose() << " | " << w.torque.transpose() << "] in '" << w.frame << "' stamped "
    << timeText(w.stamp_ns);
  return s.str();
}

class WrenchMonitor {
 public:
  WrenchMonitor(ros::NodeHandle& nh, const std::string& topic, const std::string& what)
      : what_(what),
        sub_(nh.subscribe(topic, 1000, &WrenchMonitor::onWrench, this, ros::TransportHints().tcpNoDelay())) {}

  void newTimeline() { by_stamp_.clear(); }
  const std::vector<StampedWrench>& all() const { return all_; }
  std::size_t count() const { return all_.size(); }
  std::vector<StampedWrench> at(std::int64_t t_ns) const {
    const auto it = by_stamp_.find(t_ns);
    return it == by_stamp_.end() ? std::vector<StampedWrench>() : it->second;
  }
  std::size_t violations() const { return violations_; }
  const std::string& firstViolation() const { return first_violation_; }
  const std::string& what() const { return what_; }

 private:
  void onWrench(const ros::MessageEvent<geometry_msgs::WrenchStamped const>& event) {
    if (event.getPublisherName() == ros::this_node::getName()) return;  // an injected one
    const auto& m = *event.getMessage();
    StampedWrench w;
    w.stamp_ns = nsOf(m.header.stamp);
    w.force = Vec3(m.wrench.force.x, m.wrench.force.y, m.wrench.force.z);
    w.torque = Vec3(m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z);
    w.frame = m.header.frame_id;
    w.index = all_.size();
    if (!w.finite()) {
      if (violations_ == 0) first_violation_ = "non-finite " + what_ + " " + describe(w);
      ++violations_;
    }
    all_.push_back(w);
    by_stamp_[w.stamp_ns].push_back(w);
  }

  std::string what_;
  ros::Subscriber sub_;
  std::vector<StampedWrench> all_;
  std::map<std::int64_t, std::vector<StampedWrench>> by_stamp_;
  std::size_t violations_ = 0;
  std::string first_violation_;
};

// ---- the fake plant and the operator: what this node publishes ----

using OdometryEdit = std::function<void(nav_msgs::Odometry&)>;

class Harness {
 public:
  Harness()
      : vehicle(VehicleFile::load(param("vehicle_config"))),
        controller(ControllerFile::load(param("controller_config"))),
        actuators(nh_, vehicle),
        commands(nh_, "command/wrench", "command/wrench"),
        estimates(nh_, "wrench_estimate", "wrench_estimate"),
        diagnostics(nh_) {
    ros::NodeHandle("~").param<std::string>("manager", manager, "fault_manager");
    clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
    odometry_pub_ = nh_.advertise<nav_msgs::Odometry>("odometry", 100);
    wrench_pub_ = nh_.advertise<geometry_msgs::WrenchStamped>("command/wrench", 10);
    estimate_pub_ = nh_.advertise<geometry_msgs::WrenchStamped>("wrench_estimate", 10);
    pose_pub_ = nh_.advertise<geometry_msgs::PoseStamped>("command/pose", 10);
    trajectory_pub_ = nh_.advertise<trajectory_msgs::MultiDOFJointTrajectory>("command/trajectory", 10);
    config_sub_ = nh_.subscribe("impedance_controller/parameter_updates", 10, &Harness::onConfig, this);
  }

  static std::string param(const std::string& name) {
    std::string value;
    if (!ros::NodeHandle("~").getParam(name, value)) throw std::invalid_argument("~" + name + " is required");
    return value;
  }

  // The whole stack is up: its services, its publishers, and this node's publishers connected to it.
  bool connect(std::string* why) {
    publishClock();
    for (const char* service :
         {"impedance_controller/set_parameters", "impedance_controller/set_preset", "wrench_estimator/reset"})
      if (!ros::service::waitForService(service, ros::Duration(20.0))) {
        *why = std::string("service ") + service + " did not come up";
        return false;
      }
    // This node subscribes to command/wrench and wrench_estimate itself: that link counts on its publishers.
    const bool up = waitFor(
        [&] {
          return odometry_pub_.getNumSubscribers() >= 1 && wrench_pub_.getNumSubscribers() >= 2 &&
                 estimate_pub_.getNumSubscribers() >= 2 && pose_pub_.getNumSubscribers() >= 1 &&
                 trajectory_pub_.getNumSubscribers() >= 1 && actuatorPublishers() >= 1;
        },
        20.0);
    if (!up) {
      *why = "topics not connected: odometry " + std::to_string(odometry_pub_.getNumSubscribers()) +
             " subscribers, command/wrench " + std::to_string(wrench_pub_.getNumSubscribers()) + ", wrench_estimate " +
             std::to_string(estimate_pub_.getNumSubscribers()) + ", command/pose " +
             std::to_string(pose_pub_.getNumSubscribers()) + ", command/trajectory " +
             std::to_string(trajectory_pub_.getNumSubscribers()) + "; command/actuators publishers " +
             std::to_string(actuatorPublishers());
      return false;
    }
    spinFor(0.3);  // a connection counted on one side may still be finishing on the other
    publishClock();
    return true;
  }
  std::size_t actuatorPublishers() const { return actuators.publishers(); }  // only the allocator publishes them

  // ---- the plant ----
  std::int64_t now() const { return now_ns_; }
  void publishClock() {
    rosgraph_msgs::Clock c;
    c.clock = stampOf(now_ns_);
    clock_pub_.publish(c);
  }
  nav_msgs::Odometry odometry(std::int64_t stamp_ns) const {
    nav_msgs::Odometry m;
    m.header.stamp = stampOf(stamp_ns);
    m.header.frame_id = "world";
    m.child_frame_id = "base_link";
    m.pose.pose.position.x = 0.0;
    m.pose.pose.position.y = 0.0;
    m.pose.pose.position.z = 1.0;
    m.pose.pose.orientation.w = 1.0;
    return m;  // zero twist (body frame)
  }
  // One lockstep sample: /clock + 4 ms, odometry stamped with it (as `edit` changes it), then up to wait_s of
  // wall time for the actuators of its stamp, after a command that is not the failsafe one (much less after an
  // unanswered sample, until one is answered: a failsafe episode does not cost a second per sample).
  // Returns the sample's stamp.
  std::int64_t step(const OdometryEdit& edit = {}, double wait_s = kAnswerWait_s) {
    now_ns_ += kSample_ns;
    publishClock();
    nav_msgs::Odometry m = odometry(now_ns_);
    if (edit) edit(m);
    odometry_pub_.publish(m);
    const std::int64_t t = nsOf(m.header.stamp);
    const bool full = answered_last_ && wait_budget_s_ > 0.0;
    const ros::WallTime start = ros::WallTime::now();
    answered_last_ = waitFor([&] { return answeredNormally(t); }, full ? wait_s : kDegradedWait_s);
    if (full && !answered_last_) wait_budget_s_ -= (ros::WallTime::now() - start).toSec();
    return t;
  }
  // A sample no answer is expected for (a fault): a short spin instead of the lockstep wait.
  std::int64_t stepIdle(const OdometryEdit& edit = {}, double wall_s = kIdleWait_s) {
    now_ns_ += kSample_ns;
    publishClock();
    nav_msgs::Odometry m = odometry(now_ns_);
    if (edit) edit(m);
    odometry_pub_.publish(m);
    spinFor(wall_s);
    return nsOf(m.header.stamp);
  }
  // Sim time goes on without odometry.
  void tick() {
    now_ns_ += kSample_ns;
    publishClock();
    spinFor(0.001);
  }
  // The clock itself jumps back (a bag loop); the next sample continues from there.
  void jumpBack(std::int64_t dt_ns) {
    now_ns_ -= dt_ns;
    actuators.newTimeline();
    commands.newTimeline();
    estimates.newTimeline();
  }
  void publishOdometry(const nav_msgs::Odometry& m) { odometry_pub_.publish(m); }

  // ---- the other inputs ----
  void publishWrench(const Vec6& w, std::int64_t stamp_ns, const std::string& frame = "base_link") {
    estimateOrWrench(wrench_pub_, w, stamp_ns, frame);
  }
  void publishEstimate(const Vec6& w, std::int64_t stamp_ns, const std::string& frame = "base_link") {
    estimateOrWrench(estimate_pub_, w, stamp_ns, frame);
  }
  void publishPose(const Vec3& p, const std::string& frame = "world") {
    geometry_msgs::PoseStamped m;
    m.header.stamp = stampOf(now_ns_);
    m.header.frame_id = frame;
    m.pose.position.x = p.x();
    m.pose.position.y = p.y();
    m.pose.position.z = p.z();
    m.pose.orientation.w = 1.0;
    pose_pub_.publish(m);
  }
  void publishTrajectory(const Vec3& p, const Vec3& v, const Vec3& a) {
    trajectory_msgs::MultiDOFJointTrajectory m;
    m.header.stamp = stampOf(now_ns_);
    m.header.frame_id = "world";
    m.joint_names.push_back("base_link");
    trajectory_msgs::MultiDOFJointTrajectoryPoint pt;
    geometry_msgs::Transform tf;
    tf.translation.x = p.x();
    tf.translation.y = p.y();
    tf.translation.z = p.z();
    tf.rotation.w = 1.0;
    pt.transforms.push_back(tf);
    geometry_msgs::Twist twist, acceleration;
    twist.linear.x = v.x();
    twist.linear.y = v.y();
    twist.linear.z = v.z();
    acceleration.linear.x = a.x();
    acceleration.linear.y = a.y();
    acceleration.linear.z = a.z();
    pt.velocities.push_back(twist);
    pt.accelerations.push_back(acceleration);
    pt.time_from_start = ros::Duration(0.0);
    m.points.push_back(pt);
    trajectory_pub_.publish(m);
  }

  // ---- judging ----
  Vec6 hover() const {
    Vec6 w = Vec6::Zero();
    w[2] = vehicle.mg();
    return w;
  }
  double failsafeFz() const { return controller.thrust_fraction * vehicle.mg(); }
  // The failsafe command at a level attitude: thrust_fraction m g along z_b, no torque.
  bool isFailsafe(const StampedWrench& c) const {
    return (c.force - Vec3(0.0, 0.0, failsafeFz())).norm() < 1e-6 && c.torque.norm() < 1e-9;
  }
  // Sample t answered normally: its actuators came, after a command stamped t that is not the failsafe one.
  bool answeredNormally(std::int64_t t_ns) const {
    if (!actuators.answered(t_ns)) return false;
    for (const auto& c : commands.at(t_ns))
      if (c.finite() && !isFailsafe(c)) return true;
    return false;
  }

  std::optional<dynamic_reconfigure::Config> config() const { return config_; }

  ros::NodeHandle nh_;  // first: the monitors subscribe with it
  VehicleFile vehicle;
  ControllerFile controller;
  std::string manager;
  ActuatorMonitor actuators;
  WrenchMonitor commands, estimates;
  DiagnosticsReader diagnostics;

 private:
  void estimateOrWrench(ros::Publisher& pub, const Vec6& w, std::int64_t stamp_ns, const std::string& frame) {
    geometry_msgs::WrenchStamped m;
    m.header.stamp = stampOf(stamp_ns);
    m.header.frame_id = frame;
    m.wrench.force.x = w[0];
    m.wrench.force.y = w[1];
    m.wrench.force.z = w[2];
    m.wrench.torque.x = w[3];
    m.wrench.torque.y = w[4];
    m.wrench.torque.z = w[5];
    pub.publish(m);
  }
  void onConfig(const dynamic_reconfigure::Config::ConstPtr& c) { config_ = *c; }

  ros::Publisher clock_pub_, odometry_pub_, wrench_pub_, estimate_pub_, pose_pub_, trajectory_pub_;
  ros::Subscriber config_sub_;
  std::optional<dynamic_reconfigure::Config> config_;
  std::int64_t now_ns_ = kStart_ns;
  bool answered_last_ = true;
  // [s] wall time the full lockstep waits may lose on samples that get no answer: a chain that loses many keeps
  // the test within its time limit (later waits are short; answers are judged when they came, however late).
  double wait_budget_s_ = 15.0;
};

// ---- the TESTs: one per fault, selected by ~fault ----

std::set<std::string>& faultRegistry() {
  static std::set<std::string> names;
  return names;
}
bool registerFault(const char* name) { return faultRegistry().insert(name).second; }

// TEST_F(FaultInjection, <name>), and <name> known to FaultSelection.IsKnown.
#define FAULT_TEST(name)                                                      \
  [[maybe_unused]] const bool fault_registered_##name = registerFault(#name); \
  TEST_F(FaultInjection, name)

TEST(FaultSelection, IsKnown) {
  std::string known;
  for (const auto& n : faultRegistry()) known += " " + n;
  EXPECT_EQ(faultRegistry().count(g_fault), 1u) << "~fault '" << g_fault << "' is not a fault of this suite:" << known;
}

using StepFn = std::function<void()>;
using StatusPred = std::function<bool(const Status&)>;

class FaultInjection : public ::testing::Test {
 protected:
  void SetUp() override { h_ = std::make_unique<Harness>(); }

  // Every case: every actuators message valid, every command and estimate finite. A summary for the report.
  void TearDown() override {
    EXPECT_EQ(h_->actuators.violations(), 0u)
        << h_->actuators.violations() << " of " << h_->actuators.count()
        << " command/actuators messages invalid; the first: " << h_->actuators.firstViolation();
    for (const WrenchMonitor* m : {&h_->commands, &h_->estimates})
      EXPECT_EQ(m->violations(), 0u) << m->violations() << " of " << m->count() << " " << m->what()
                                     << " messages not finite; the first: " << m->firstViolation();
    std::size_t failsafe = 0;
    for (const auto& c : h_->commands.all()) failsafe += h_->isFailsafe(c) ? 1 : 0;
    std::cout << "[fault " << g_fault << "] sim " << timeText(h_->now() - kStart_ns) << "; " << h_->actuators.count()
              << " command/actuators, " << h_->commands.count() << " command/wrench (" << failsafe << " failsafe), "
              << h_->estimates.count() << " wrench_estimate\n";
    for (const Nodelet n : kNodelets)
      std::cout << "[fault " << g_fault << "] " << nameOf(n) << ": " << h_->diagnostics.latest(n).describe() << "\n";
    h_.reset();
  }

  // The stack up and 0.5 s of hover, every sample answered.
  void takeOff() {
    std::string why;
    ASSERT_TRUE(h_->connect(&why)) << why;
    std::vector<std::int64_t> stamps;
    for (int k = 0; k < 125; ++k) stamps.push_back(h_->step());
    spinFor(0.05);
    std::size_t missed = 0;
    for (std::size_t k = 25; k < stamps.size(); ++k) missed += h_->answeredNormally(stamps[k]) ? 0 : 1;
    const std::string controller = h_->diagnostics.latest(Nodelet::kController).describe();
    // Fatal only when the chain does not fly at all; a few lost samples are reported and the fault still runs.
    ASSERT_LT(missed, 50u) << "hover before the fault: " << missed << " of the last 100 samples not answered; "
                           << nameOf(Nodelet::kController) << ": " << controller;
    EXPECT_EQ(missed, 0u) << "hover before the fault: " << missed << " of the last 100 samples not answered; "
                          << nameOf(Nodelet::kController) << ": " << controller;
  }

  void fly(double sim_s) {
    const std::int64_t end = h_->now() + static_cast<std::int64_t>(sim_s * 1e9);
    while (h_->now() < end && ros::ok()) h_->step();
  }

  // Keeps the plant going with `step` (a normal sample by default) until a report of n received from now on
  // satisfies pred, for at most max_sim_s of sim time. *last: the report that did, else the latest one.
  bool awaitStatus(Nodelet n, const StatusPred& pred, double max_sim_s, Status* last = nullptr,
                   const StepFn& step = {}) {
    const std::size_t from = h_->diagnostics.history(n).size();
    const std::int64_t end = h_->now() + static_cast<std::int64_t>(max_sim_s * 1e9);
    for (;;) {
      const auto& history = h_->diagnostics.history(n);
      for (std::size_t i = from; i < history.size(); ++i)
        if (pred(history[i])) {
          if (last) *last = history[i];
          return true;
        }
      if (h_->now() >= end || !ros::ok()) break;
      if (step)
        step();
      else
        h_->step();
    }
    spinFor(0.05);
    const auto& history = h_->diagnostics.history(n);
    for (std::size_t i = from; i < history.size(); ++i)
      if (pred(history[i])) {
        if (last) *last = history[i];
        return true;
      }
    if (last) *last = h_->diagnostics.latest(n);
    return false;
  }

  void expectCountAtLeast(Nodelet n, const std::string& key, long min, double max_sim_s = 0.5,
                          const StepFn& step = {}) {
    Status last;
    EXPECT_TRUE(awaitStatus(
        n, [&](const Status& s) { return s.count(key) >= min; }, max_sim_s, &last, step))
        << nameOf(n) << ": " << key << " >= " << min << " not reported within " << max_sim_s
        << " s of sim time; its status: " << last.describe();
  }

  // A report of n made after everything sent so far was handled (two new ones: the first may be in flight).
  Status settledStatus(Nodelet n, const StepFn& step = {}) {
    const std::size_t from = h_->diagnostics.history(n).size();
    Status last;
    awaitStatus(
        n, [&](const Status&) { return h_->diagnostics.history(n).size() >= from + 2; }, 0.5, &last, step);
    return h_->diagnostics.latest(n);
  }

  // `samples` normal samples, each answered normally; then a controller report that is not ERROR.
  void expectNormalFlight(int samples, const std::string& what) {
    std::vector<std::int64_t> stamps;
    for (int k = 0; k < samples; ++k) stamps.push_back(h_->step());
    spinFor(0.05);
    std::vector<std::int64_t> missed;
    for (const auto t : stamps)
      if (!h_->answeredNormally(t)) missed.push_back(t);
    EXPECT_TRUE(missed.empty()) << what << ": " << missed.size() << " of " << samples
                                << " normal samples not answered normally, the first stamped "
                                << timeText(missed.empty() ? 0 : missed.front()) << " (actuators "
                                << (missed.empty() ? false : h_->actuators.answered(missed.front())) << ", commands "
                                << (missed.empty() ? 0 : h_->commands.at(missed.front()).size())
                                << "); the controller: " << h_->diagnostics.latest(Nodelet::kController).describe();
    Status last;
    EXPECT_TRUE(awaitStatus(
        Nodelet::kController, [](const Status& s) { return s.level != kError; }, 0.5, &last))
        << what << ": the controller reports ERROR: " << last.describe();
  }

  // Normal samples after an episode without usable odometry: the 1-based index of the first one answered
  // normally (0: none of max_samples).
  int resume(int max_samples = 30) {
    std::vector<std::int64_t> stamps;
    for (int k = 0; k < max_samples; ++k) {
      stamps.push_back(h_->step({}, 0.3));
      if (h_->answeredNormally(stamps.back())) break;
    }
    spinFor(0.05);
    for (std::size_t k = 0; k < stamps.size(); ++k)
      if (h_->answeredNormally(stamps[k])) return static_cast<int>(k) + 1;
    return 0;
  }

  // The first ERROR report of the controller stamped after t_ns (invalid Status if none).
  Status firstErrorAfter(std::int64_t t_ns) const {
    for (const auto& s : h_->diagnostics.history(Nodelet::kController))
      if (s.stamp_ns > t_ns && s.level == kError) return s;
    return Status();
  }

  // The controller's commands received from index `from` to `to` (exclusive): failsafe ones, normal ones,
  // and normal ones after the first failsafe one.
  struct Episode {
    std::size_t failsafe = 0, normal = 0, normal_after_failsafe = 0;
    std::optional<StampedWrench> first_failsafe, first_normal_after;
  };
  Episode episode(std::size_t from, std::size_t to) const {
    Episode e;
    const auto& all = h_->commands.all();
    for (std::size_t i = from; i < std::min(to, all.size()); ++i) {
      if (h_->isFailsafe(all[i])) {
        ++e.failsafe;
        if (!e.first_failsafe) e.first_failsafe = all[i];
      } else {
        ++e.normal;
        if (e.first_failsafe) {
          ++e.normal_after_failsafe;
          if (!e.first_normal_after) e.first_normal_after = all[i];
        }
      }
    }
    return e;
  }

  // The failsafe episode of [from, to): it engaged (failsafe commands went out), and once engaged only failsafe
  // commands went out (no flapping).
  void expectEngagedAndStayed(std::size_t from, std::size_t to, const std::string& what) {
    const Episode e = episode(from, to);
    EXPECT_GE(e.failsafe, 1u) << what << ": no failsafe command (" << e.normal << " normal ones)";
    EXPECT_EQ(e.normal_after_failsafe, 0u)
        << what << ": " << e.normal_after_failsafe << " normal commands after the failsafe engaged (" << e.failsafe
        << " failsafe ones); the first: " << (e.first_normal_after ? describe(*e.first_normal_after) : std::string());
  }

  void expectEngagements(long expected, const std::string& what) {
    const Status s = settledStatus(Nodelet::kController);
    EXPECT_EQ(s.count("failsafe_engagements"), expected) << what << ": " << s.describe();
  }

  void expectNoErrorReport(std::int64_t since_ns, const std::string& what) {
    for (const auto& s : h_->diagnostics.history(Nodelet::kController))
      if (s.stamp_ns > since_ns && s.level == kError) {
        ADD_FAILURE() << what << ": the controller reported ERROR: " << s.describe();
        return;
      }
  }

  // After the normal answer of sample t, a wrench from "outside" stamped t + 1 ms; its actuators.
  const Actuators* injectWrenchAfter(std::int64_t t, const Vec6& w) {
    h_->publishWrench(w, t + kMs_ns);
    waitFor([&] { return h_->actuators.answered(t + kMs_ns); }, 3.0);
    return h_->actuators.at(t + kMs_ns);
  }

  // Normal samples until at least one is answered (the lockstep sample before an injection).
  std::int64_t answeredSample() {
    std::int64_t t = h_->step();
    for (int k = 0; k < 10 && !h_->answeredNormally(t); ++k) t = h_->step();
    return t;
  }

  std::unique_ptr<Harness> h_;
};

// 1. A wrench of 1.7e308 in every component, in place of the controller's command of one sample.
FAULT_TEST(huge_wrench) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  Vec6 huge;
  huge.setConstant(1.7e308);
  h_->tick();  // the sample's clock, no odometry: the injected wrench is its only command
  const std::int64_t t = h_->now();
  h_->publishWrench(huge, t);
  waitFor([&] { return h_->actuators.answered(t); }, 3.0);
  EXPECT_TRUE(h_->actuators.answered(t)) << "no actuators for the huge wrench (the allocator must scale it back)";
  expectCountAtLeast(Nodelet::kAllocator, "request_limited", 1);
  expectNormalFlight(50, "after the huge wrench");
}

// 2. A wrench with NaN in place of the controller's command of one sample.
FAULT_TEST(nan_wrench) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  Vec6 bad = h_->hover();
  bad[0] = kNaN;
  h_->tick();
  const std::int64_t t = h_->now();
  h_->publishWrench(bad, t);
  spinFor(0.3);
  EXPECT_FALSE(h_->actuators.answered(t)) << "a NaN wrench produced actuators: " << describe(*h_->actuators.at(t));
  expectCountAtLeast(Nodelet::kAllocator, "wrench_invalid", 1);
  expectNormalFlight(50, "after the NaN wrench");
}

// 3. One odometry sample with a linear twist of 1e307 m/s, another with an angular rate of 1e200 rad/s.
FAULT_TEST(huge_twist) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  const std::int64_t t1 = h_->stepIdle([](nav_msgs::Odometry& m) { m.twist.twist.linear.x = 1e307; }, 0.1);
  h_->step();
  h_->step();
  const std::int64_t t2 = h_->stepIdle([](nav_msgs::Odometry& m) { m.twist.twist.angular.x = 1e200; }, 0.1);
  EXPECT_TRUE(h_->commands.at(t1).empty()) << "the 1e307 m/s sample produced a command";
  EXPECT_TRUE(h_->commands.at(t2).empty()) << "the 1e200 rad/s sample produced a command";
  expectCountAtLeast(Nodelet::kEstimator, "odometry_invalid", 2);
  expectCountAtLeast(Nodelet::kController, "odometry_invalid", 2);
  fly(1.5);
  std::size_t checked = 0, over = 0;
  std::optional<StampedWrench> first_over;
  for (const auto& e : h_->estimates.all()) {
    if (e.stamp_ns < t2 + kS_ns) continue;
    ++checked;
    if (!(e.force.norm() < 5.0)) {
      ++over;
      if (!first_over) first_over = e;
    }
  }
  EXPECT_GE(checked, 50u) << "too few wrench_estimate messages one second after the fault";
  EXPECT_EQ(over, 0u) << over << " of " << checked << " estimates 1 s after the fault with |force| >= 5 N; the first "
                      << (first_over ? describe(*first_over) : std::string());
  expectNormalFlight(25, "after the huge twists");
}

// 4. One odometry sample with a twist of 1e30 m/s: dropped, and the estimate is not poisoned for the next 2 s.
FAULT_TEST(poison_twist) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  const std::int64_t t = h_->stepIdle([](nav_msgs::Odometry& m) { m.twist.twist.linear.x = 1e30; }, 0.1);
  EXPECT_TRUE(h_->commands.at(t).empty()) << "the 1e30 m/s sample produced a command";
  fly(2.1);
  expectCountAtLeast(Nodelet::kEstimator, "odometry_invalid", 1);
  expectCountAtLeast(Nodelet::kController, "odometry_invalid", 1);
  std::size_t checked = 0, over = 0;
  std::optional<StampedWrench> first_over;
  for (const auto& e : h_->estimates.all()) {
    if (e.stamp_ns <= t || e.stamp_ns > t + 2 * kS_ns) continue;
    ++checked;
    if (!(e.force.norm() < 5.0)) {
      ++over;
      if (!first_over) first_over = e;
    }
  }
  EXPECT_GE(checked, 250u) << "too few wrench_estimate messages in the 2 s after the fault";
  EXPECT_EQ(over, 0u) << over << " of " << checked << " estimates in the 2 s after the fault with |force| >= 5 N; "
                      << "the first " << (first_over ? describe(*first_over) : std::string());
  expectNormalFlight(25, "after the poisoned twist");
}

// The vertical force of every actuators message stamped after t_ns lies within rel * m g of m g.
void expectVerticalNearWeight(const Harness& h, std::int64_t t_ns, double rel, const std::string& what) {
  std::size_t checked = 0, off = 0;
  std::string first;
  for (const auto& a : h.actuators.all()) {
    if (nsOf(a.header.stamp) <= t_ns) continue;
    ++checked;
    const double fz = wrenchOf(a, h.vehicle).vertical();
    if (!(std::abs(fz - h.vehicle.mg()) <= rel * h.vehicle.mg())) {
      if (off == 0) first = "vertical force " + std::to_string(fz) + " N for " + describe(a);
      ++off;
    }
  }
  EXPECT_GE(checked, 25u) << what << ": too few actuators messages";
  EXPECT_EQ(off, 0u) << what << ": " << off << " of " << checked
                     << " actuators messages with a vertical force off m g = " << h.vehicle.mg() << " N by more than "
                     << 100.0 * rel << " %; the first: " << first;
}

// 5. A trajectory with v = 1e300 m/s, then one with a = 1e308 m/s^2: refused, the previous reference kept.
FAULT_TEST(absurd_trajectory) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  const std::int64_t t0 = h_->now();
  h_->publishTrajectory(Vec3(0.0, 0.0, 1.0), Vec3(1e300, 0.0, 0.0), Vec3::Zero());
  for (int k = 0; k < 10; ++k) h_->step();
  h_->publishTrajectory(Vec3(0.0, 0.0, 1.0), Vec3::Zero(), Vec3(1e308, 0.0, 0.0));
  expectCountAtLeast(Nodelet::kController, "reference_invalid", 2);
  fly(0.3);
  expectNormalFlight(50, "hover after the absurd trajectories");
  expectVerticalNearWeight(*h_, t0, 0.10, "hover after the absurd trajectories");
}

// 6. Fz = 1e160 N right after a normal answer: every rotor at its maximum speed, the groups upright.
FAULT_TEST(huge_fz) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  const std::int64_t t = answeredSample();
  ASSERT_TRUE(h_->answeredNormally(t));
  Vec6 w = Vec6::Zero();
  w[2] = 1e160;
  const Actuators* a = injectWrenchAfter(t, w);
  ASSERT_NE(a, nullptr) << "no actuators for Fz = 1e160 N";
  ASSERT_EQ(a->angular_velocities.size(), 12u);
  ASSERT_EQ(a->angles.size(), 6u);
  for (int i = 0; i < 12; ++i)
    EXPECT_NEAR(a->angular_velocities[i], h_->vehicle.speed_max_rad_s, 1.0) << "rotor " << i << ": " << describe(*a);
  for (int g = 0; g < 6; ++g) EXPECT_LT(std::abs(a->angles[g]), 0.05) << "group " << g << ": " << describe(*a);
  expectNormalFlight(50, "after Fz = 1e160 N");
}

// 7. A pose reference 1e154 m away: outside the 1000 m envelope, refused; the hover kept.
FAULT_TEST(far_reference) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  const std::int64_t t0 = h_->now();
  const std::size_t from = h_->commands.count();
  h_->publishPose(Vec3(1e154, 0.0, 1.0));
  expectCountAtLeast(Nodelet::kController, "reference_invalid", 1);
  expectNormalFlight(50, "hover after the far reference");
  expectVerticalNearWeight(*h_, t0, 0.10, "hover after the far reference");
  double worst = 0.0;
  for (std::size_t i = from; i < h_->commands.count(); ++i)
    worst = std::max(worst, h_->commands.all()[i].force.head<2>().norm());
  EXPECT_LT(worst, 1.0) << "horizontal command force up to " << worst << " N after the refused reference";
}

// 8. A pose reference 999 m away (inside the envelope): the controller saturates, the allocator holds the weight
//    share of each command first (its Fz at level attitude, at most m g). This plant does not move, so the
//    momentum observer reads the unanswered sideways thrust as an external force and the controller's Fz
//    drifts by a few % of m g: the check is against each command's own weight share.
FAULT_TEST(jump_1km) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  const std::int64_t t0 = h_->now();
  const std::size_t from = h_->commands.count();
  h_->publishPose(Vec3(999.0, 0.0, 1.0));
  fly(1.0);
  expectNormalFlight(25, "flight toward the far reference");
  double max_fx = 0.0;
  for (std::size_t i = from; i < h_->commands.count(); ++i) max_fx = std::max(max_fx, h_->commands.all()[i].force.x());
  EXPECT_GT(max_fx, 10.0) << "the controller did not pull toward the reference 999 m away";
  std::size_t checked = 0, below = 0;
  double min_fz = std::numeric_limits<double>::infinity();
  std::string first;
  // The weight share is what the command asks along world up (level here: its Fz), at most m g: the
  // actuators must give at least that, whatever the saturation does to the rest.
  for (const auto& a : h_->actuators.all()) {
    if (nsOf(a.header.stamp) <= t0) continue;
    const auto commands = h_->commands.at(nsOf(a.header.stamp));
    if (commands.empty()) continue;
    ++checked;
    const double required = std::min(commands.back().force.z(), h_->vehicle.mg());
    const double fz = wrenchOf(a, h_->vehicle).vertical();
    min_fz = std::min(min_fz, fz);
    if (!(fz >= required - 1e-6) || !(required >= 0.9 * h_->vehicle.mg())) {
      if (below == 0)
        first = "vertical force " + std::to_string(fz) + " N for a command of Fz " + std::to_string(required) +
                " N: " + describe(a);
      ++below;
    }
  }
  std::cout << "[fault jump_1km] commanded Fx up to " << max_fx << " N; vertical force at least " << min_fz
            << " N (m g = " << h_->vehicle.mg() << " N)\n";
  EXPECT_GE(checked, 200u);
  EXPECT_EQ(below, 0u) << below << " of " << checked
                       << " actuators messages after the jump below the weight share min(Fz, m g = " << h_->vehicle.mg()
                       << " N) of their command (or a command below 0.9 m g); the first: " << first;
}

// 9. [0, 0, m g, 20 N m, 0, 0] right after a normal answer (beyond the roll authority): weight first, and a
//    positive roll torque.
FAULT_TEST(roll_20nm) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  const std::int64_t t = answeredSample();
  ASSERT_TRUE(h_->answeredNormally(t));
  const BodyWrench hover = wrenchOf(*h_->actuators.at(t), h_->vehicle);
  Vec6 w = h_->hover();
  w[3] = 20.0;
  const Actuators* a = injectWrenchAfter(t, w);
  ASSERT_NE(a, nullptr) << "no actuators for the 20 N m roll request";
  const BodyWrench b = wrenchOf(*a, h_->vehicle);
  EXPECT_GE(b.vertical(), 0.99 * h_->vehicle.mg()) << "weight not held first: " << describe(*a);
  EXPECT_GT(b.torque.x(), 0.5) << "no positive roll torque (hover gives " << hover.torque.x()
                               << " N m): " << describe(*a);
  std::cout << "[fault roll_20nm] achieved force " << b.force.transpose() << " N, torque " << b.torque.transpose()
            << " N m\n";
  expectNormalFlight(50, "after the roll request");
}

// 10. Odometry stops for 0.5 s: the failsafe engages once within 0.15 s, level descent; released by 5 fresh
//     samples, no flapping.
FAULT_TEST(odometry_dropout) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  const std::int64_t t_last = answeredSample();
  const std::size_t from = h_->commands.count();
  for (int k = 0; k < 125; ++k) h_->tick();
  spinFor(0.05);
  const std::size_t to = h_->commands.count();
  const Status error = firstErrorAfter(t_last);
  EXPECT_TRUE(error.valid) << "no ERROR report during the dropout; the controller: "
                           << h_->diagnostics.latest(Nodelet::kController).describe();
  if (error.valid) {
    EXPECT_LE(error.stamp_ns - t_last, 150 * kMs_ns)
        << "ERROR only " << timeText(error.stamp_ns - t_last) << " after the last sample: " << error.describe();
    EXPECT_EQ(error.count("failsafe_engagements"), 1) << error.describe();
  }
  expectEngagedAndStayed(from, to, "dropout");
  const Episode e = episode(from, to);
  EXPECT_EQ(e.normal, 0u) << "normal commands without odometry";
  // The failsafe must reach the motors, not only command/wrench: every failsafe command was allocated, and
  // its actuators give 0.9 m g of vertical force (level, tilts settled after a few samples).
  std::size_t allocated = 0, failsafe = 0;
  double last_vertical = 0.0;
  for (std::size_t i = from; i < to; ++i) {
    const StampedWrench& c = h_->commands.all()[i];
    if (!h_->isFailsafe(c)) continue;
    ++failsafe;
    const Actuators* a = h_->actuators.at(c.stamp_ns);
    if (a == nullptr) continue;
    ++allocated;
    last_vertical = wrenchOf(*a, h_->vehicle).vertical();
  }
  EXPECT_GT(failsafe, 10u);
  EXPECT_EQ(allocated, failsafe) << "failsafe commands that never reached command/actuators";
  EXPECT_NEAR(last_vertical, 0.9 * h_->vehicle.mg(), 0.01 * h_->vehicle.mg()) << "the last failsafe's vertical force";
  const int first = resume();
  EXPECT_EQ(first, h_->controller.recovery_samples)
      << "the first fresh sample answered normally after the dropout (0: none of 30)";
  expectNormalFlight(25, "after the dropout");
  expectEngagements(1, "after the dropout");
}

// 11. 20 NaN odometry samples, then 0.3 s without odometry, then normal ones.
FAULT_TEST(nan_burst_then_dropout) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  const std::size_t from = h_->commands.count();
  for (int k = 0; k < 20; ++k) h_->stepIdle([](nav_msgs::Odometry& m) { m.pose.pose.position.x = kNaN; }, 0.005);
  for (int k = 0; k < 75; ++k) h_->tick();
  spinFor(0.05);
  expectEngagedAndStayed(from, h_->commands.count(), "NaN burst and dropout");
  const int first = resume();
  EXPECT_EQ(first, h_->controller.recovery_samples) << "the first fresh sample answered normally (0: none of 30)";
  expectCountAtLeast(Nodelet::kController, "odometry_invalid", 10);
  expectCountAtLeast(Nodelet::kEstimator, "odometry_invalid", 10);
  expectNormalFlight(25, "after the NaN burst");
  expectEngagements(1, "after the NaN burst");
}

// 12. The wrench estimator unloaded while odometry goes on: the failsafe engages once and stays engaged.
FAULT_TEST(estimator_dead) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  nodelet::NodeletUnload srv;
  srv.request.name = "/wrench_estimator";
  const std::string service = "/" + h_->manager + "/unload_nodelet";
  ASSERT_TRUE(ros::service::call(service, srv)) << service << " failed";
  ASSERT_TRUE(srv.response.success) << service << " refused to unload /wrench_estimator";
  const std::int64_t t_unload = h_->now();
  const std::size_t from = h_->commands.count();
  const StepFn fresh = [&] { h_->stepIdle(); };
  Status error;
  EXPECT_TRUE(awaitStatus(
      Nodelet::kController, [](const Status& s) { return s.level == kError; }, 0.5, &error, fresh))
      << "no ERROR after the estimator died: " << error.describe();
  for (int k = 0; k < 250; ++k) h_->stepIdle();  // 1 s of fresh odometry without an estimator
  spinFor(0.05);
  expectEngagedAndStayed(from, h_->commands.count(), "estimator dead");
  const Status end = settledStatus(Nodelet::kController, fresh);
  EXPECT_EQ(end.level, kError) << "not ERROR any more although the estimator is gone: " << end.describe();
  EXPECT_EQ(end.count("failsafe_engagements"), 1) << end.describe();
  bool seen_error = false;
  for (const auto& s : h_->diagnostics.history(Nodelet::kController)) {
    if (s.stamp_ns <= t_unload) continue;
    if (s.level == kError) seen_error = true;
    if (seen_error && s.level != kError) {
      ADD_FAILURE() << "the controller left ERROR while the estimator is gone: " << s.describe();
      break;
    }
  }
}

// 13. A trajectory streamed at 50 Hz (0.5 m/s along x), then stopped: a reference timeout, WARN.
FAULT_TEST(stale_reference) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  const std::int64_t t_start = h_->now();
  for (int k = 0; k < 250; ++k) {
    if (k % 5 == 0) {
      const double s = secondsOf(h_->now() + kSample_ns - t_start);  // stamped with the coming sample's clock
      h_->step([&](nav_msgs::Odometry&) {
        h_->publishTrajectory(Vec3(0.5 * s, 0.0, 1.0), Vec3(0.5, 0.0, 0.0), Vec3::Zero());
      });
    } else {
      h_->step();
    }
  }
  const Status before = settledStatus(Nodelet::kController);
  EXPECT_EQ(before.count("reference_timeouts"), 0) << "while the reference streams: " << before.describe();
  const std::int64_t t_stop = h_->now();
  const double limit_s = h_->controller.reference_timeout_s + 0.1;
  Status timeout;
  EXPECT_TRUE(awaitStatus(
      Nodelet::kController, [](const Status& s) { return s.count("reference_timeouts") >= 1; }, limit_s + 0.2,
      &timeout))
      << "no reference timeout reported: " << timeout.describe();
  if (timeout.valid && timeout.count("reference_timeouts") >= 1) {
    EXPECT_LE(timeout.stamp_ns - t_stop, static_cast<std::int64_t>(limit_s * 1e9))
        << "reference timeout reported " << timeText(timeout.stamp_ns - t_stop) << " after the last point";
    EXPECT_EQ(timeout.level, kWarn) << "the reference timeout is a WARN: " << timeout.describe();
  }
  expectNoErrorReport(t_start, "stale reference");
  std::vector<std::int64_t> stamps;
  const std::int64_t end = t_stop + static_cast<std::int64_t>(1e9 * (limit_s + 0.3));
  while (h_->now() < end) stamps.push_back(h_->step());
  std::size_t missed = 0;
  for (const auto t : stamps) missed += h_->answeredNormally(t) ? 0 : 1;
  EXPECT_EQ(missed, 0u) << missed << " samples not answered normally after the reference stopped; the controller: "
                        << h_->diagnostics.latest(Nodelet::kController).describe();
}

// 14. Inputs in the wrong frame: odometry in "map", an estimate in "tool", a wrench in "world", a pose in
//     "base_link": each counted, none produces a command.
FAULT_TEST(wrong_frame) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  const std::int64_t t_map = h_->stepIdle([](nav_msgs::Odometry& m) { m.header.frame_id = "map"; }, 0.2);
  EXPECT_FALSE(h_->actuators.answered(t_map)) << "odometry in 'map' produced actuators";
  EXPECT_TRUE(h_->commands.at(t_map).empty()) << "odometry in 'map' produced a command";

  const std::int64_t t = answeredSample();
  ASSERT_TRUE(h_->answeredNormally(t));
  const std::size_t commands_at_t = h_->commands.at(t).size();
  h_->publishEstimate(Vec6::Zero(), t, "tool");
  spinFor(0.2);
  EXPECT_EQ(h_->commands.at(t).size(), commands_at_t) << "an estimate in 'tool' produced a command";

  h_->publishWrench(h_->hover(), t + kMs_ns, "world");
  spinFor(0.2);
  EXPECT_FALSE(h_->actuators.answered(t + kMs_ns)) << "a wrench in 'world' produced actuators";

  const std::size_t from = h_->commands.count();
  h_->publishPose(Vec3(5.0, 0.0, 1.0), "base_link");
  fly(0.3);
  double worst = 0.0;
  for (std::size_t i = from; i < h_->commands.count(); ++i)
    worst = std::max(worst, h_->commands.all()[i].force.head<2>().norm());
  EXPECT_LT(worst, 1.0) << "a pose in 'base_link' was taken as the reference: horizontal command " << worst << " N";

  expectCountAtLeast(Nodelet::kEstimator, "odometry_frame", 1);
  expectCountAtLeast(Nodelet::kController, "odometry_frame", 1);
  expectCountAtLeast(Nodelet::kController, "estimate_frame", 1);
  expectCountAtLeast(Nodelet::kController, "reference_frame", 1);
  expectCountAtLeast(Nodelet::kAllocator, "wrench_frame", 1);
  expectNormalFlight(25, "after the mis-framed inputs");
}

// 15. After 2 s the clock and the stamps jump back by 1.5 s (a bag loop): every nodelet restarts, the flight
//     resumes within 0.1 s in the new timeline.
FAULT_TEST(time_backwards) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  while (h_->now() < kStart_ns + 2 * kS_ns) h_->step();
  ASSERT_TRUE(h_->answeredNormally(h_->now()));
  std::array<std::size_t, 3> from{};
  for (const Nodelet n : kNodelets) from[static_cast<int>(n)] = h_->diagnostics.history(n).size();
  h_->jumpBack(1500 * kMs_ns);
  const std::int64_t t_jump = h_->now();
  std::vector<std::int64_t> stamps;
  for (int k = 0; k < 125; ++k) stamps.push_back(h_->step());
  spinFor(0.05);
  std::size_t first = 0;
  while (first < stamps.size() && !h_->answeredNormally(stamps[first])) ++first;
  ASSERT_LT(first, stamps.size()) << "no sample answered normally in the 0.5 s after the jump";
  EXPECT_LE(stamps[first] - t_jump, 100 * kMs_ns)
      << "the first normal answer after the jump came " << timeText(stamps[first] - t_jump) << " after it";
  std::size_t missed = 0;
  for (std::size_t k = first; k < stamps.size(); ++k) missed += h_->answeredNormally(stamps[k]) ? 0 : 1;
  EXPECT_EQ(missed, 0u) << missed << " samples after the first answer in the new timeline not answered normally; "
                        << "the controller: " << h_->diagnostics.latest(Nodelet::kController).describe();
  // The nodelets' diagnostics timers may wait for the old timeline's next report time (up to 1.5 s).
  for (const Nodelet n : kNodelets) {
    const auto reported = [&] {
      const auto& history = h_->diagnostics.history(n);
      for (std::size_t i = from[static_cast<int>(n)]; i < history.size(); ++i)
        if (history[i].count("time_resets") >= 1) return true;
      return false;
    };
    const std::int64_t end = h_->now() + 2500 * kMs_ns;
    while (!reported() && h_->now() < end) h_->step();
    EXPECT_TRUE(reported()) << nameOf(n) << ": time_resets >= 1 not reported; " << h_->diagnostics.latest(n).describe();
  }
  expectNormalFlight(25, "in the new timeline");
}

// 16. One odometry sample stamped 1 s ahead of the clock: counted, and it does not block the following samples.
FAULT_TEST(odometry_future) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  const std::int64_t t0 = h_->now();
  const std::int64_t t = answeredSample();
  h_->publishOdometry(h_->odometry(t + kS_ns));
  spinFor(0.1);
  EXPECT_FALSE(h_->actuators.answered(t + kS_ns)) << "the future sample was answered";
  expectNormalFlight(100, "after the future sample");
  expectCountAtLeast(Nodelet::kEstimator, "odometry_future", 1);
  expectCountAtLeast(Nodelet::kController, "odometry_future", 1);
  expectEngagements(0, "after the future sample");
  expectNoErrorReport(t0, "future sample");
}

// 17. Odometry keeps coming at 250 Hz but with one frozen stamp for 0.5 s.
FAULT_TEST(frozen_stamps) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  const std::int64_t t_frozen = answeredSample();
  const std::size_t from = h_->commands.count();
  for (int k = 0; k < 125; ++k) h_->stepIdle([&](nav_msgs::Odometry& m) { m.header.stamp = stampOf(t_frozen); });
  spinFor(0.05);
  expectEngagedAndStayed(from, h_->commands.count(), "frozen stamps");
  const Episode e = episode(from, h_->commands.count());
  EXPECT_EQ(e.normal, 0u) << "normal commands for the repeated stamp " << timeText(t_frozen);
  expectCountAtLeast(Nodelet::kController, "odometry_repeated", 60);
  expectCountAtLeast(Nodelet::kEstimator, "odometry_repeated", 60);
  // The harness's own steps after the frozen ones may already count toward recovery (the exact count of
  // recovery_samples is odometry_dropout's): released within 30 fresh samples.
  const int first = resume();
  EXPECT_GT(first, 0) << "no fresh sample of 30 answered normally: the failsafe never released";
  expectNormalFlight(25, "after the frozen stamps");
  expectEngagements(1, "after the frozen stamps");
}

// 18. Odometry stamps lag the clock by 0.2 s for 0.5 s.
FAULT_TEST(stamp_lag) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  answeredSample();
  const std::size_t from = h_->commands.count();
  for (int k = 0; k < 125; ++k)
    h_->stepIdle([&](nav_msgs::Odometry& m) { m.header.stamp = stampOf(h_->now() - 200 * kMs_ns); });
  spinFor(0.05);
  expectEngagedAndStayed(from, h_->commands.count(), "lagging stamps");
  expectCountAtLeast(Nodelet::kController, "odometry_late", 25);
  expectCountAtLeast(Nodelet::kEstimator, "odometry_late", 25);
  const int first = resume();  // as for frozen stamps: released within 30 fresh samples
  EXPECT_GT(first, 0) << "no fresh sample of 30 answered normally: the failsafe never released";
  expectNormalFlight(25, "after the lagging stamps");
  expectEngagements(1, "after the lagging stamps");
}

// 19. 5 kHz of valid, fresh odometry for 0.5 s: no failsafe, and the chain answers each normal sample after it.
FAULT_TEST(odometry_flood) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  const std::int64_t t0 = h_->now();
  const std::size_t from = h_->commands.count();
  for (int k = 0; k < 125; ++k) {
    const std::int64_t previous = h_->now();
    h_->stepIdle(
        [&](nav_msgs::Odometry& m) {
          for (int i = 1; i < 20; ++i) h_->publishOdometry(h_->odometry(previous + i * 200'000));
          m.header.stamp = stampOf(previous + kSample_ns);  // the 20th, at the clock
        },
        0.004);
  }
  const std::int64_t t = h_->step();
  waitFor([&] { return h_->answeredNormally(t); }, 1.0);
  EXPECT_TRUE(h_->answeredNormally(t))
      << "the first normal sample after the flood not answered within 1 s of wall time";
  expectNormalFlight(50, "after the flood");
  const Episode e = episode(from, h_->commands.count());
  EXPECT_EQ(e.failsafe, 0u) << "failsafe commands during or after the flood";
  expectEngagements(0, "after the flood");
  expectNoErrorReport(t0, "flood");
}

// 20. The stack launched with a vehicle file whose rotor_spin_direction is [1e30, -1]: every flight nodelet
//     refuses it (ERROR, "refused"), nothing reaches the actuators.
FAULT_TEST(invalid_params_at_load) {
  h_->publishClock();
  const auto all_reported = [&] {
    for (const Nodelet n : kNodelets)
      if (h_->diagnostics.history(n).size() < 2) return false;
    return true;
  };
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(30.0);
  while (!all_reported() && ros::WallTime::now() < give_up && ros::ok()) h_->stepIdle({}, 0.01);
  while (h_->now() < kStart_ns + 2 * kS_ns && ros::ok()) h_->stepIdle();
  spinFor(0.2);
  for (const Nodelet n : kNodelets) {
    const Status s = h_->diagnostics.latest(n);
    EXPECT_TRUE(s.valid) << nameOf(n) << ": no diagnostics";
    EXPECT_EQ(s.level, kError) << nameOf(n) << ": " << s.describe();
    EXPECT_NE(s.message.find("refused"), std::string::npos) << nameOf(n) << ": " << s.describe();
  }
  EXPECT_EQ(h_->actuators.count(), 0u) << "command/actuators from a stack that refused its vehicle: "
                                       << describe(h_->actuators.all().front());
  EXPECT_EQ(h_->commands.count(), 0u) << "command/wrench from a stack that refused its vehicle";
}

// 21. dynamic_reconfigure with a negative stiffness and an unknown frame: refused, old values in the reply, the
//     hover command unchanged.
FAULT_TEST(invalid_reconfigure) {
  ASSERT_NO_FATAL_FAILURE(takeOff());
  ASSERT_TRUE(waitFor([&] { return h_->config().has_value(); }, 5.0)) << "no impedance_controller/parameter_updates";
  const dynamic_reconfigure::Config old = *h_->config();
  const auto doubleOf = [](const dynamic_reconfigure::Config& c, const std::string& name) -> std::optional<double> {
    for (const auto& d : c.doubles)
      if (d.name == name) return d.value;
    return std::nullopt;
  };
  const auto stringOf = [](const dynamic_reconfigure::Config& c,
                           const std::string& name) -> std::optional<std::string> {
    for (const auto& s : c.strs)
      if (s.name == name) return s.value;
    return std::nullopt;
  };
  ASSERT_TRUE(doubleOf(old, "stiffness_translational_n_m").has_value());
  ASSERT_TRUE(stringOf(old, "frame").has_value());
  std::cout << "[fault invalid_reconfigure] in force: stiffness " << *doubleOf(old, "stiffness_translational_n_m")
            << " N/m, frame '" << *stringOf(old, "frame") << "'\n";

  const auto mean_vertical = [&](int samples, double* command_fz) {
    double fz = 0.0, cmd = 0.0;
    int n = 0;
    for (int k = 0; k < samples; ++k) {
      const std::int64_t t = h_->step();
      const Actuators* a = h_->actuators.at(t);
      const auto c = h_->commands.at(t);
      if (a == nullptr || c.empty()) continue;
      fz += wrenchOf(*a, h_->vehicle).vertical();
      cmd += c.front().force.z();
      ++n;
    }
    *command_fz = n > 0 ? cmd / n : kNaN;
    return n > 0 ? fz / n : kNaN;
  };
  double command_before = 0.0;
  const double before = mean_vertical(25, &command_before);

  const auto call = [&](const dynamic_reconfigure::Config& request, const std::string& what) {
    dynamic_reconfigure::Reconfigure srv;
    srv.request.config = request;
    ASSERT_TRUE(ros::service::call("impedance_controller/set_parameters", srv)) << what << ": call failed";
    EXPECT_EQ(doubleOf(srv.response.config, "stiffness_translational_n_m"),
              doubleOf(old, "stiffness_translational_n_m"))
        << what << ": the reply does not carry the stiffness in force";
    EXPECT_EQ(stringOf(srv.response.config, "frame"), stringOf(old, "frame"))
        << what << ": the reply does not carry the frame in force";
  };
  dynamic_reconfigure::Config stiffness, frame, both;
  dynamic_reconfigure::DoubleParameter k;
  k.name = "stiffness_translational_n_m";
  k.value = -5.0;
  dynamic_reconfigure::StrParameter s;
  s.name = "frame";
  s.value = "sideways";
  stiffness.doubles.push_back(k);
  frame.strs.push_back(s);
  both.doubles.push_back(k);
  both.strs.push_back(s);
  call(stiffness, "stiffness -5 N/m");
  call(frame, "frame 'sideways'");
  call(both, "stiffness -5 N/m and frame 'sideways'");

  double command_after = 0.0;
  const double after = mean_vertical(25, &command_after);
  EXPECT_NEAR(after, before, 0.01 * h_->vehicle.mg()) << "vertical force of the actuators before and after";
  EXPECT_NEAR(command_after, command_before, 0.01 * h_->vehicle.mg()) << "commanded Fz before and after";
  expectNormalFlight(25, "after the refused reconfigure");
}

}  // namespace
}  // namespace omav_inspection

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "fault_injection");
  ros::NodeHandle nh;
  ros::NodeHandle("~").getParam("fault", omav_inspection::g_fault);
  ::testing::GTEST_FLAG(filter) = "FaultSelection.IsKnown:FaultInjection." + omav_inspection::g_fault;
  return RUN_ALL_TESTS();
}
