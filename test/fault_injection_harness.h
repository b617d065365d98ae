// SPDX-License-Identifier: BSD-3-Clause
// The fault-injection suite's harness (test/fault_injection.cpp and test/fault_injection_tof.cpp are its cases):
// this node plays the plant and checks every message the stack publishes; the fixture FaultInjection gives each
// case take-off, normal flight and diagnostics waits. See test/fault_injection.cpp for the whole suite.
#pragma once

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
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/point_cloud2_iterator.h>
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
#include "omav_inspection/SetRotorFailed.h"
#include "omav_inspection/SurfaceEstimate.h"
#include "ros_test_helpers.h"
#include "tof_test_cloud.h"

namespace omav_inspection {
namespace fault_test {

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

inline std::string g_fault;  // ~fault

inline ros::Time stampOf(std::int64_t ns) {
  ros::Time t;
  t.fromNSec(static_cast<std::uint64_t>(ns));
  return t;
}
inline std::int64_t nsOf(const ros::Time& t) { return static_cast<std::int64_t>(t.toNSec()); }
inline double secondsOf(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }
inline std::string timeText(std::int64_t ns) {
  std::ostringstream s;
  s.precision(12);
  s << secondsOf(ns) << " s";
  return s.str();
}

template <typename Pred>
inline bool waitFor(Pred pred, double timeout_s) {
  return test::waitFor(pred, timeout_s, kPoll_s);
}
inline void spinFor(double wall_s) {
  waitFor([] { return false; }, wall_s);
}

// ---- what the files say (read here with yaml-cpp: the expected limits come from the files) ----

// config/vehicle.yaml: mass, geometry, rotor and tilt limits.
struct VehicleFile {
  double mass_kg = 0.0, gravity_m_s2 = 0.0, arm_length_m = 0.0, first_azimuth_rad = 0.0, k_f = 0.0, k_d = 0.0;
  std::array<double, 2> spin{{0.0, 0.0}};  // rotor_spin_direction of rotors 0 and 1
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
    v.k_d = g["drag_coefficient_nm_s2"].as<double>();
    for (std::size_t r = 0; r < 2; ++r) v.spin[r] = g["rotor_spin_direction"][r].as<double>();
    v.speed_min_rad_s = g["rotor_speed_min_rad_s"].as<double>();
    v.speed_max_rad_s = g["rotor_speed_max_rad_s"].as<double>();
    v.tilt_min_rad = y["tilt"]["min_deg"].as<double>() * kDeg;
    v.tilt_max_rad = y["tilt"]["max_deg"].as<double>() * kDeg;
    return v;
  }
};

inline std::optional<double> findNumber(const YAML::Node& node, const std::string& key) {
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
// axial offsets lie along d_g and add nothing) and each rotor's drag torque -s_r k_d w_r^2 d_g (equal
// counter-rotating speeds cancel; a rotor stopped leaves its partner's).
struct BodyWrench {
  Vec3 force = Vec3::Zero(), torque = Vec3::Zero();
  double vertical() const { return force.z(); }  // sum_g thrust_g cos(tilt_g)
};

inline BodyWrench wrenchOf(const Actuators& m, const VehicleFile& v) {
  BodyWrench w;
  if (m.angles.size() != 6 || m.angular_velocities.size() != 12) return w;
  for (int g = 0; g < 6; ++g) {
    const double gamma = v.first_azimuth_rad + g * (M_PI / 3.0);
    const Vec3 e_r(std::cos(gamma), std::sin(gamma), 0.0);
    const Vec3 e_t = Vec3::UnitZ().cross(e_r);
    const double w0 = m.angular_velocities[2 * g], w1 = m.angular_velocities[2 * g + 1];
    const double thrust = v.k_f * (w0 * w0 + w1 * w1);
    const double a = m.angles[g];
    const Vec3 d = std::cos(a) * Vec3::UnitZ() + std::sin(a) * e_t;
    const Vec3 f = thrust * d;
    w.force += f;
    w.torque += (v.arm_length_m * e_r).cross(f) - v.k_d * (v.spin[0] * w0 * w0 + v.spin[1] * w1 * w1) * d;
  }
  return w;
}

inline std::string describe(const Actuators& m) {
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

enum class Nodelet { kController = 0, kEstimator = 1, kAllocator = 2, kSurface = 3 };
// The flight nodelets, between odometry and the actuators (the surface estimator only reads the camera).
constexpr std::array<Nodelet, 3> kNodelets{{Nodelet::kController, Nodelet::kEstimator, Nodelet::kAllocator}};
constexpr std::array<Nodelet, 4> kAllNodelets{
    {Nodelet::kController, Nodelet::kEstimator, Nodelet::kAllocator, Nodelet::kSurface}};
inline const char* nameOf(Nodelet n) {
  switch (n) {
    case Nodelet::kController:
      return "impedance_controller";
    case Nodelet::kEstimator:
      return "wrench_estimator";
    case Nodelet::kAllocator:
      return "allocator";
    case Nodelet::kSurface:
      return "surface_estimator";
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
  // A value as reported; "" when the key is missing.
  std::string text(const std::string& key) const {
    for (const auto& [k, v] : values)
      if (k == key) return v;
    return "";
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
      else if (s.name.find("surface_estimator") != std::string::npos)
        index = static_cast<int>(Nodelet::kSurface);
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
  std::array<std::vector<Status>, 4> history_;
};

// /diagnostics_agg (launch/diagnostics.launch, config/diagnostics_aggregator.yaml): each group's level as the
// aggregator published it, with the message's stamp (sim time), in order of arrival.
class AggregateReader {
 public:
  explicit AggregateReader(ros::NodeHandle& nh)
      : sub_(nh.subscribe("/diagnostics_agg", 1000, &AggregateReader::onAggregate, this)) {}

  std::size_t messages() const { return messages_; }
  // (stamp [ns], level) of the status named `path` ("/Control"), empty if never published
  const std::vector<std::pair<std::int64_t, int>>& levels(const std::string& path) const {
    static const std::vector<std::pair<std::int64_t, int>> kNone;
    const auto it = levels_.find(path);
    return it == levels_.end() ? kNone : it->second;
  }
  std::string names() const {
    std::string out;
    for (const auto& [name, history] : levels_) out += (out.empty() ? "" : ", ") + name;
    return out;
  }

 private:
  void onAggregate(const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
    ++messages_;
    for (const auto& s : m->status) levels_[s.name].emplace_back(nsOf(m->header.stamp), s.level);
  }

  ros::Subscriber sub_;
  std::size_t messages_ = 0;
  std::map<std::string, std::vector<std::pair<std::int64_t, int>>> levels_;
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
  // A rotor declared failed: every command stamped after from_ns gives it exactly 0 (below the idle speed, which
  // is a violation for any other rotor); until restoreRotor(until_ns), after which it is within limits again.
  void stopRotor(int rotor, std::int64_t from_ns) {
    stopped_[rotor] = {from_ns, std::numeric_limits<std::int64_t>::max()};
  }
  void restoreRotor(int rotor, std::int64_t until_ns) { stopped_[rotor].second = until_ns; }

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
        const auto stop = stopped_.find(static_cast<int>(i));
        const bool stopped = stop != stopped_.end() && t > stop->second.first && t <= stop->second.second;
        if (!std::isfinite(w))
          why = "speed " + std::to_string(i) + " not finite";
        else if (stopped && w != 0.0)
          why = "speed " + std::to_string(i) + " of a rotor declared failed is not 0";
        else if (stopped)
          continue;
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
  std::map<std::int64_t, Actuators> by_stamp_;                    // this timeline's answers
  std::map<int, std::pair<std::int64_t, std::int64_t>> stopped_;  // rotor -> (after, until] stamps it must be 0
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

inline std::string describe(const StampedWrench& w) {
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

// ---- every surface/estimate checked: finite, a unit normal, a reason; the valid ones counted ----

class SurfaceMonitor {
 public:
  explicit SurfaceMonitor(ros::NodeHandle& nh)
      : sub_(nh.subscribe("surface/estimate", 1000, &SurfaceMonitor::onEstimate, this)) {}

  const std::vector<SurfaceEstimate>& all() const { return all_; }
  std::size_t count() const { return all_.size(); }
  std::size_t violations() const { return violations_; }
  const std::string& firstViolation() const { return first_violation_; }
  std::size_t publishers() const { return sub_.getNumPublishers(); }

 private:
  void onEstimate(const SurfaceEstimate::ConstPtr& m) {
    const Vec3 c(m->contact_point.x, m->contact_point.y, m->contact_point.z);
    const Vec3 mean(m->mean_point.x, m->mean_point.y, m->mean_point.z);
    const Vec3 n(m->normal.x, m->normal.y, m->normal.z);
    std::string bad;
    if (!c.allFinite() || !mean.allFinite() || !n.allFinite() || !std::isfinite(m->distance) ||
        !std::isfinite(m->residual_rms) || !std::isfinite(m->radius))
      bad = "a non-finite field";
    else if (m->valid && (std::abs(n.norm() - 1.0) > 1e-6 || m->reason != "ok"))
      bad = "valid without a unit normal and reason ok";
    else if (!m->valid && (m->reason.empty() || m->reason == "ok"))
      bad = "invalid without a reason";
    else if (m->header.frame_id != "tool")
      bad = "frame '" + m->header.frame_id + "'";
    if (!bad.empty()) {
      if (violations_ == 0) {
        std::ostringstream s;
        s << bad << " in the surface/estimate stamped " << timeText(nsOf(m->header.stamp)) << " (valid "
          << int(m->valid) << ", reason '" << m->reason << "', d " << m->distance << ", n [" << n.transpose() << "])";
        first_violation_ = s.str();
      }
      ++violations_;
    }
    all_.push_back(*m);
  }

  ros::Subscriber sub_;
  std::vector<SurfaceEstimate> all_;
  std::size_t violations_ = 0;
  std::string first_violation_;
};

// A tof/points cloud as the camera driver sends it (organised, x y z float32, frame `tof`), stamped t; depth(u, v)
// gives z along each pixel's ray of a pinhole with the camera's fields of view (62 x 45 deg, perception.yaml), NaN
// for no return. width x height other than 224 x 171 make a wrongly sized one.
inline sensor_msgs::PointCloud2 tofCloud(std::int64_t t_ns, int width, int height,
                                         const std::function<double(int, int)>& depth) {
  return test::pinholeCloud(stampOf(t_ns), "tof", width, height, depth);
}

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
        surfaces(nh_),
        diagnostics(nh_),
        aggregated(nh_) {
    ros::NodeHandle("~").param<std::string>("manager", manager, "fault_manager");
    clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
    odometry_pub_ = nh_.advertise<nav_msgs::Odometry>("odometry", 100);
    wrench_pub_ = nh_.advertise<geometry_msgs::WrenchStamped>("command/wrench", 10);
    estimate_pub_ = nh_.advertise<geometry_msgs::WrenchStamped>("wrench_estimate", 10);
    pose_pub_ = nh_.advertise<geometry_msgs::PoseStamped>("command/pose", 10);
    trajectory_pub_ = nh_.advertise<trajectory_msgs::MultiDOFJointTrajectory>("command/trajectory", 10);
    cloud_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("tof/points", 2);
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
                 trajectory_pub_.getNumSubscribers() >= 1 && cloud_pub_.getNumSubscribers() >= 1 &&
                 surfaces.publishers() >= 1 && actuatorPublishers() >= 1;
        },
        20.0);
    if (!up) {
      *why = "topics not connected: odometry " + std::to_string(odometry_pub_.getNumSubscribers()) +
             " subscribers, command/wrench " + std::to_string(wrench_pub_.getNumSubscribers()) + ", wrench_estimate " +
             std::to_string(estimate_pub_.getNumSubscribers()) + ", command/pose " +
             std::to_string(pose_pub_.getNumSubscribers()) + ", command/trajectory " +
             std::to_string(trajectory_pub_.getNumSubscribers()) + ", tof/points " +
             std::to_string(cloud_pub_.getNumSubscribers()) + "; surface/estimate publishers " +
             std::to_string(surfaces.publishers()) + ", command/actuators publishers " +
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
  void publishCloud(const sensor_msgs::PointCloud2& c) { cloud_pub_.publish(c); }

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
  SurfaceMonitor surfaces;
  DiagnosticsReader diagnostics;
  AggregateReader aggregated;  // only a launch with the aggregator fills it (~check_aggregated)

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

  ros::Publisher clock_pub_, odometry_pub_, wrench_pub_, estimate_pub_, pose_pub_, trajectory_pub_, cloud_pub_;
  ros::Subscriber config_sub_;
  std::optional<dynamic_reconfigure::Config> config_;
  std::int64_t now_ns_ = kStart_ns;
  bool answered_last_ = true;
  // [s] wall time the full lockstep waits may lose on samples that get no answer: a chain that loses many keeps
  // the test within its time limit (later waits are short; answers are judged when they came, however late).
  double wait_budget_s_ = 15.0;
};

// ---- the TESTs: one per fault, selected by ~fault ----

inline std::set<std::string>& faultRegistry() {
  static std::set<std::string> names;
  return names;
}
inline bool registerFault(const char* name) { return faultRegistry().insert(name).second; }

// TEST_F(FaultInjection, <name>), and <name> known to FaultSelection.IsKnown.
#define FAULT_TEST(name)                                                      \
  [[maybe_unused]] const bool fault_registered_##name = registerFault(#name); \
  TEST_F(FaultInjection, name)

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
    EXPECT_EQ(h_->surfaces.violations(), 0u)
        << h_->surfaces.violations() << " of " << h_->surfaces.count()
        << " surface/estimate messages bad; the first: " << h_->surfaces.firstViolation();
    std::size_t failsafe = 0;
    for (const auto& c : h_->commands.all()) failsafe += h_->isFailsafe(c) ? 1 : 0;
    std::cout << "[fault " << g_fault << "] sim " << timeText(h_->now() - kStart_ns) << "; " << h_->actuators.count()
              << " command/actuators, " << h_->commands.count() << " command/wrench (" << failsafe << " failsafe), "
              << h_->estimates.count() << " wrench_estimate\n";
    for (const Nodelet n : kAllNodelets)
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

}  // namespace fault_test
}  // namespace omav_inspection
