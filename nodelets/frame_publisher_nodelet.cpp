// SPDX-License-Identifier: BSD-3-Clause
// The stack's own tf: static base_link -> tool / tof from the vehicle model, world -> base_link from odometry.
#include <geometry_msgs/TransformStamped.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>

#include <memory>

#include "param_loader.h"
#include "ros_conversions.h"

namespace omav_inspection {

class FramePublisherNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    VehicleModel vehicle;
    try {
      ParamLoader params(getPrivateNodeHandle());  // ~vehicle_config, ~arm_pitch_deg (optional)
      vehicle = loadVehicle(params);
    } catch (const std::exception& e) {
      NODELET_FATAL("frame_publisher: refusing to start: %s", e.what());
      return;
    }
    static_broadcaster_ = std::make_unique<tf2_ros::StaticTransformBroadcaster>();
    const Quaternion q_BT(vehicle.R_BT());
    static_broadcaster_->sendTransform(
        {fixed(kToolFrame, vehicle.toolTip_B(), q_BT), fixed(kTofFrame, vehicle.tofPosition_B(), q_BT)});
    broadcaster_ = std::make_unique<tf2_ros::TransformBroadcaster>();
    odometry_sub_ = nh.subscribe("odometry", 4, &FramePublisherNodelet::onOdometry, this);
  }

  static geometry_msgs::TransformStamped fixed(const std::string& child, const Vector3& p_B, const Quaternion& q_B) {
    geometry_msgs::TransformStamped t;
    t.header.frame_id = kBodyFrame;
    t.child_frame_id = child;
    t.transform.translation.x = p_B.x();
    t.transform.translation.y = p_B.y();
    t.transform.translation.z = p_B.z();
    t.transform.rotation.w = q_B.w();
    t.transform.rotation.x = q_B.x();
    t.transform.rotation.y = q_B.y();
    t.transform.rotation.z = q_B.z();
    return t;
  }

  void onOdometry(const nav_msgs::Odometry::ConstPtr& msg) {
    OdometryState s;
    if (!fromMsg(*msg, &s)) {
      NODELET_WARN_THROTTLE(1.0, "frame_publisher: dropped a non-finite or mis-framed odometry message (no tf)");
      return;
    }
    if (msg->header.stamp == last_stamp_) return;  // a re-published sample: tf has it already
    last_stamp_ = msg->header.stamp;
    geometry_msgs::TransformStamped t = fixed(msg->child_frame_id, s.p_W, s.q_WB);
    t.header = msg->header;
    broadcaster_->sendTransform(t);
  }

  std::unique_ptr<tf2_ros::StaticTransformBroadcaster> static_broadcaster_;
  std::unique_ptr<tf2_ros::TransformBroadcaster> broadcaster_;
  ros::Subscriber odometry_sub_;
  ros::Time last_stamp_;
};

}  // namespace omav_inspection

PLUGINLIB_EXPORT_CLASS(omav_inspection::FramePublisherNodelet, nodelet::Nodelet)
