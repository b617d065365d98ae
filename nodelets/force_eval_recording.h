// SPDX-License-Identifier: BSD-3-Clause
// The experiment recorder's part for the force evaluation (Section VI-F, issue 13): what an offline analysis
// (scripts/force_eval.py) needs beside <name>.csv, kept as it arrived:
//  - <name>_force_sensor.csv: every sample of the wall's force sensor (force_sensor/wrench, world axes, 800 Hz);
//  - <name>_onboard.csv: the stack's own odometry pose (onboard estimation: what the vehicle believes), only for a
//    run whose analysis is force_eval (its pose RMSE against the truth in <name>.csv): 250 Hz poses no other run
//    keeps;
//  - `tares:` in <name>.yaml: every command/wrench_bias the planner sent (when, from when, the bias in base_link),
//    so the analysis can evaluate the estimate as the controller uses it, wrench_estimate - bias.
// Callbacks on the recorder's queue (one thread); write() after the run.
#pragma once

#include <geometry_msgs/WrenchStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <yaml-cpp/yaml.h>

#include <array>
#include <fstream>
#include <string>
#include <vector>

#include "omav_inspection/WrenchBias.h"

namespace omav_inspection {

class ForceEvalRecording {
 public:
  // Records up to end_s [s] of sim time; the onboard pose only with_onboard_pose.
  ForceEvalRecording(ros::NodeHandle& nh, double end_s, bool with_onboard_pose) : end_s_(end_s) {
    force_sub_ = nh.subscribe("force_sensor/wrench", 100000, &ForceEvalRecording::onForceSensor, this);
    if (with_onboard_pose) odometry_sub_ = nh.subscribe("odometry", 100000, &ForceEvalRecording::onOdometry, this);
    bias_sub_ = nh.subscribe("command/wrench_bias", 100, &ForceEvalRecording::onBias, this);
  }

  void stop() { stopped_ = true; }

  // Writes the CSV files next to base (<results_dir>/<name>) and the yaml keys into the results' top-level map.
  void write(const std::string& base, YAML::Emitter& out) const {
    if (!force_samples_.empty()) {
      std::ofstream csv(base + "_force_sensor.csv");
      csv << "t,fx,fy,fz\n";
      csv.precision(9);
      for (const Sample<3>& s : force_samples_) csv << s.t_s << ',' << s.v[0] << ',' << s.v[1] << ',' << s.v[2] << '\n';
      out << YAML::Key << "force_sensor_samples" << YAML::Value << force_samples_.size();
    }
    if (!poses_.empty()) {
      std::ofstream pose(base + "_onboard.csv");
      pose << "t,x,y,z,qw,qx,qy,qz\n";
      pose.precision(9);
      for (const Sample<7>& s : poses_) {
        pose << s.t_s;
        for (double v : s.v) pose << ',' << v;
        pose << '\n';
      }
    }
    out << YAML::Key << "tares" << YAML::Value << YAML::BeginSeq;
    for (const Tare& t : tares_) {
      out << YAML::Flow << YAML::BeginMap << YAML::Key << "t_s" << YAML::Value << t.t_s << YAML::Key << "apply_from_s"
          << YAML::Value << t.apply_from_s << YAML::Key << "bias" << YAML::Value << YAML::Flow
          << std::vector<double>(t.bias.begin(), t.bias.end()) << YAML::EndMap;
    }
    out << YAML::EndSeq;
  }

 private:
  template <int N>
  struct Sample {
    double t_s;
    std::array<double, N> v;
  };
  struct Tare {
    double t_s, apply_from_s;
    std::array<double, 6> bias;  // [N; N m] base_link, [fx fy fz tx ty tz]
  };

  bool recording(const ros::Time& stamp) const { return !stopped_ && stamp.toSec() <= end_s_; }
  void onForceSensor(const geometry_msgs::WrenchStamped::ConstPtr& m) {
    if (!recording(m->header.stamp)) return;
    const auto& f = m->wrench.force;
    force_samples_.push_back({m->header.stamp.toSec(), {f.x, f.y, f.z}});
  }
  void onOdometry(const nav_msgs::Odometry::ConstPtr& m) {
    if (!recording(m->header.stamp)) return;
    const auto& p = m->pose.pose.position;
    const auto& q = m->pose.pose.orientation;
    poses_.push_back({m->header.stamp.toSec(), {p.x, p.y, p.z, q.w, q.x, q.y, q.z}});
  }
  void onBias(const WrenchBias::ConstPtr& m) {
    if (!recording(m->header.stamp)) return;
    const auto& f = m->bias.force;
    const auto& t = m->bias.torque;
    tares_.push_back({m->header.stamp.toSec(), m->apply_from.toSec(), {f.x, f.y, f.z, t.x, t.y, t.z}});
  }

  double end_s_;
  bool stopped_ = false;
  ros::Subscriber force_sub_, odometry_sub_, bias_sub_;
  std::vector<Sample<3>> force_samples_;  // [s], [N] world
  std::vector<Sample<7>> poses_;          // [s], [m] world, unit quaternion (w x y z) base_link in world
  std::vector<Tare> tares_;
};

}  // namespace omav_inspection
