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

class PlantPublishers {
 public:
  explicit PlantPublishers(ros::NodeHandle& nh) {
    odometry_pub_ = nh.advertise<nav_msgs::Odometry>("odometry", 100);
    truth_odometry_pub_ = nh.advertise<nav_msgs::Odometry>("ground_truth/odometry", 100);
    truth_external_pub_ = nh.advertise<geometry_msgs::WrenchStamped>("ground_truth/external_wrench", 100);
    truth_contact_pub_ = nh.advertise<geometry_msgs::WrenchStamped>("ground_truth/contact_wrench", 100);
    truth_disturbance_pub_ = nh.advertise<geometry_msgs::WrenchStamped>("ground_truth/disturbance", 100);
    tof_pub_ = nh.advertise<sensor_msgs::PointCloud2>("tof/points", 2);
  }

  // Ground truth first, then the measured odometry: a recorder keyed on odometry finds the truth already there.
  // A repeated stamp (the start-up re-publishes its first sample) repeats the same measurement: measuring
  // again would advance the noise by a timing-dependent number of draws and break run-to-run determinism.
  void publishState(PlantSim& sim, const ros::Time& stamp) {
    truth_odometry_pub_.publish(toOdometry(sim.groundTruth(), stamp));
    truth_external_pub_.publish(wrench(sim.externalWrench_B(), stamp, kBodyFrame));
    truth_contact_pub_.publish(wrench(sim.contactWrench_T(), stamp, kToolFrame));
    truth_disturbance_pub_.publish(wrench(sim.disturbanceWrench_B(), stamp, kBodyFrame));
    if (!last_odometry_ || last_odometry_->header.stamp != stamp)
      last_odometry_ = toOdometry(sim.measureOdometry(), stamp);
    odometry_pub_.publish(last_odometry_);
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

  nav_msgs::Odometry::ConstPtr last_odometry_;
  ros::Publisher odometry_pub_, truth_odometry_pub_, truth_external_pub_, truth_contact_pub_, truth_disturbance_pub_,
      tof_pub_;
};

}  // namespace omav_inspection
