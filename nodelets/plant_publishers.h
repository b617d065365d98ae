// SPDX-License-Identifier: BSD-3-Clause
// What the plant publishes each sample: the sensors a real vehicle has, plus ground_truth/* (sim only).
#pragma once

#include <cv_bridge/cv_bridge.h>
#include <geometry_msgs/WrenchStamped.h>
#include <nav_msgs/Odometry.h>
#include <opencv2/core.hpp>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/image_encodings.h>
#include <sensor_msgs/point_cloud2_iterator.h>

#include <cstring>
#include <stdexcept>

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
  ActuatorState actuators;  // the real rotor speeds and servo tilts (what rviz shows tilting)

  void take(PlantSim& sim) {
    stamp = ros::Time(sim.time());
    truth = sim.groundTruth();
    measured = sim.measureOdometry();  // advances the estimator noise by one sample
    external_B = sim.externalWrench_B();
    contact_T = sim.contactWrench_T();
    disturbance_B = sim.disturbanceWrench_B();
    model_error_B = sim.modelErrorWrench_B();
    actuators = sim.actuatorState();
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
    truth_actuators_pub_ = nh.advertise<Actuators>("ground_truth/actuators", 10);
    tof_pub_ = nh.advertise<sensor_msgs::PointCloud2>("tof/points", 2);
    tof_depth_pub_ = nh.advertise<sensor_msgs::Image>("tof/depth", 2);
    tof_info_pub_ = nh.advertise<sensor_msgs::CameraInfo>("tof/camera_info", 2);
  }

  // Ground truth first, then the measured odometry: a recorder keyed on odometry finds the truth already there.
  void publish(const PlantSnapshot& snap) {
    truth_odometry_pub_.publish(toOdometry(snap.truth, snap.stamp));
    truth_external_pub_.publish(wrench(snap.external_B, snap.stamp, kBodyFrame));
    truth_contact_pub_.publish(wrench(snap.contact_T, snap.stamp, kToolFrame));
    truth_disturbance_pub_.publish(wrench(snap.disturbance_B, snap.stamp, kBodyFrame));
    truth_model_error_pub_.publish(wrench(snap.model_error_B, snap.stamp, kBodyFrame));
    if (truth_actuators_pub_.getNumSubscribers() > 0) {
      auto a = boost::make_shared<Actuators>();
      a->header.stamp = snap.stamp;
      toMsg(snap.actuators, a.get());
      truth_actuators_pub_.publish(Actuators::ConstPtr(a));
    }
    odometry_pub_.publish(toOdometry(snap.measured, snap.stamp));
  }

  int truthSubscribers() const { return static_cast<int>(truth_odometry_pub_.getNumSubscribers()); }
  int odometrySubscribers() const { return static_cast<int>(odometry_pub_.getNumSubscribers()); }

  // One ToF frame, all stamped `stamp` in frame `tof`, each only if someone listens: tof/points (organised
  // PointCloud2, width x height, NaN where no return), tof/depth (32FC1 z-depth in metres, REP 118: the point's z,
  // NaN where no return) and tof/camera_info (the ray-caster's pinhole, tofIntrinsics()).
  // Returns whether the cloud went out (tof/points has a subscriber).
  bool publishTof(const TofRaycaster& tof, const ros::Time& stamp) {
    const bool cloud = tof_pub_.getNumSubscribers() > 0;
    if (cloud) tof_pub_.publish(tofCloud(tof, stamp));
    if (tof_depth_pub_.getNumSubscribers() > 0) tof_depth_pub_.publish(tofDepth(tof, stamp));
    if (tof_info_pub_.getNumSubscribers() > 0) tof_info_pub_.publish(tofCameraInfo(tof, stamp));
    return cloud;
  }

  static sensor_msgs::PointCloud2::Ptr tofCloud(const TofRaycaster& tof, const ros::Time& stamp) {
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
    // x, y, z are the first three float32 of each point (setPointCloud2FieldsByString "xyz": offsets 0, 4, 8): one
    // copy of 12 bytes per point (on the plant's thread in lockstep), not three iterators stepped per point
    if (cloud->fields.size() < 3 || cloud->fields[0].offset != 0 || cloud->fields[1].offset != 4 ||
        cloud->fields[2].offset != 8)
      throw std::logic_error("plant_sim: the xyz cloud layout is not x, y, z at 0, 4, 8");
    const std::size_t step = cloud->point_step;
    std::uint8_t* out = cloud->data.data();
    for (const Eigen::Vector3f& p : tof.points()) {
      std::memcpy(out, p.data(), 3 * sizeof(float));
      out += step;
    }
    return cloud;
  }

  static sensor_msgs::Image::Ptr tofDepth(const TofRaycaster& tof, const ros::Time& stamp) {
    const int w = tof.params().width_px, h = tof.params().height_px;
    cv_bridge::CvImage image;
    image.header.stamp = stamp;
    image.header.frame_id = kTofFrame;
    image.encoding = sensor_msgs::image_encodings::TYPE_32FC1;
    image.image = cv::Mat(h, w, CV_32FC1);
    for (int v = 0; v < h; ++v) {
      float* row = image.image.ptr<float>(v);
      for (int u = 0; u < w; ++u) row[u] = tof.points()[static_cast<std::size_t>(v * w + u)].z();  // NaN stays NaN
    }
    return image.toImageMsg();
  }

  // K and P of tofIntrinsics(): exactly the inverse of TofRaycaster::ray_C (pixel centres at integer coordinates,
  // cx = (width - 1) / 2); no distortion, no rectification.
  static sensor_msgs::CameraInfo::Ptr tofCameraInfo(const TofRaycaster& tof, const ros::Time& stamp) {
    const PinholeIntrinsics k = tof.intrinsics();
    auto info = boost::make_shared<sensor_msgs::CameraInfo>();
    info->header.stamp = stamp;
    info->header.frame_id = kTofFrame;
    info->width = static_cast<uint32_t>(k.width_px);
    info->height = static_cast<uint32_t>(k.height_px);
    info->distortion_model = "plumb_bob";
    info->D.assign(5, 0.0);
    info->K = {k.fx, 0.0, k.cx, 0.0, k.fy, k.cy, 0.0, 0.0, 1.0};
    info->R = {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
    info->P = {k.fx, 0.0, k.cx, 0.0, 0.0, k.fy, k.cy, 0.0, 0.0, 0.0, 1.0, 0.0};
    return info;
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
      truth_actuators_pub_, truth_model_error_pub_, tof_pub_, tof_depth_pub_, tof_info_pub_;
};

}  // namespace omav_inspection
