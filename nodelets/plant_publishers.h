// SPDX-License-Identifier: BSD-3-Clause
// What the plant publishes each sample: the sensors a real vehicle has, plus ground_truth/* (sim only).
#pragma once

#include <geometry_msgs/WrenchStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/point_cloud2_iterator.h>

#include "omav_inspection/sim/plant_sim.h"
#include "omav_inspection/sim/tof_raycaster.h"
#include "ros_conversions.h"

namespace omav_inspection {

// Everything the plant measures at one odometry sample, taken at the measurement time and published once the
// odometry latency has passed, stamped with the measurement time (the stack's estimator and the lockstep key
// on it).
struct PlantSnapshot {
  ros::Time stamp;  // measurement time
  OdometrySample truth, measured;
  Wrench external_B = Wrench::Zero(), contact_T = Wrench::Zero(), disturbance_B = Wrench::Zero(),
         model_error_B = Wrench::Zero();

  void take(PlantSim& sim) {
    stamp = ros::Time(sim.time());
    truth = sim.groundTruth();
    measured = sim.measureOdometry();  // advances the estimator noise by one sample
    external_B = sim.externalWrench_B();
    contact_T = sim.contactWrench_T();
    disturbance_B = sim.disturbanceWrench_B();
    model_error_B = sim.modelErrorWrench_B();
  }
};

class PlantPublishers {
 public:
  explicit PlantPublishers(ros::NodeHandle& nh) {
    odometry_pub_ = nh.advertise<nav_msgs::Odometry>("odometry", 100);
    truth_odometry_pub_ = nh.advertise<nav_msgs::Odometry>("ground_truth/odometry", 100);
    truth_external_pub_ = nh.advertise<geometry_msgs::WrenchStamped>("ground_truth/external_wrench", 100);
    truth_contact_pub_ = nh.advertise<geometry_msgs::WrenchStamped>("ground_truth/contact_wrench", 100);
    truth_disturbance_pub_ = nh.advertise<geometry_msgs::WrenchStamped>("ground_truth/disturbance", 100);
    truth_model_error_pub_ = nh.advertise<geometry_msgs::WrenchStamped>("ground_truth/model_error_wrench", 100);
    tof_pub_ = nh.advertise<sensor_msgs::PointCloud2>("tof/points", 2);
  }

  // Ground truth first, then the measured odometry: a recorder keyed on odometry finds the truth already there.
  void publish(const PlantSnapshot& snap) {
    truth_odometry_pub_.publish(toOdometry(snap.truth, snap.stamp));
    truth_external_pub_.publish(wrench(snap.external_B, snap.stamp, kBodyFrame));
    truth_contact_pub_.publish(wrench(snap.contact_T, snap.stamp, kToolFrame));
    truth_disturbance_pub_.publish(wrench(snap.disturbance_B, snap.stamp, kBodyFrame));
    truth_model_error_pub_.publish(wrench(snap.model_error_B, snap.stamp, kBodyFrame));
    odometry_pub_.publish(toOdometry(snap.measured, snap.stamp));
  }

  int truthSubscribers() const { return static_cast<int>(truth_odometry_pub_.getNumSubscribers()); }
  int odometrySubscribers() const { return static_cast<int>(odometry_pub_.getNumSubscribers()); }

  void publishTof(const TofRaycaster& tof, const ros::Time& stamp) {
    if (tof_pub_.getNumSubscribers() == 0) return;
    auto cloud = boost::make_shared<sensor_msgs::PointCloud2>();
    cloud->header.stamp = stamp;
    cloud->header.frame_id = kTofFrame;
    sensor_msgs::PointCloud2Modifier modifier(*cloud);
    modifier.setPointCloud2FieldsByString(1, "xyz");
    cloud->width = static_cast<uint32_t>(tof.params().width_px);
    cloud->height = static_cast<uint32_t>(tof.params().height_px);
    cloud->row_step = cloud->width * cloud->point_step;
    cloud->data.resize(static_cast<size_t>(cloud->row_step) * cloud->height);
    cloud->is_dense = false;  // NaN where there is no return
    sensor_msgs::PointCloud2Iterator<float> x(*cloud, "x"), y(*cloud, "y"), z(*cloud, "z");
    for (const Eigen::Vector3f& p : tof.points()) {
      *x = p.x();
      *y = p.y();
      *z = p.z();
      ++x, ++y, ++z;
    }
    tof_pub_.publish(cloud);
  }

 private:
  static nav_msgs::Odometry::Ptr toOdometry(const OdometrySample& s, const ros::Time& stamp) {
    OdometryState state;
    state.p_W = s.position_W;
    state.q_WB = s.q_WB;
    state.v_B << s.velocity_B, s.omega_B;
    return boost::make_shared<nav_msgs::Odometry>(toMsg(state, stamp));
  }

  static geometry_msgs::WrenchStamped::Ptr wrench(const Wrench& w, const ros::Time& stamp, const char* frame) {
    auto m = boost::make_shared<geometry_msgs::WrenchStamped>();
    m->header.stamp = stamp;
    m->header.frame_id = frame;
    m->wrench = toMsg(w);
    return m;
  }

  ros::Publisher odometry_pub_, truth_odometry_pub_, truth_external_pub_, truth_contact_pub_, truth_disturbance_pub_,
      truth_model_error_pub_, tof_pub_;
};

}  // namespace omav_inspection
