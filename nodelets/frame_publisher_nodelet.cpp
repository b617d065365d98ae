// SPDX-License-Identifier: BSD-3-Clause
// The vehicle's pose in tf: world -> base_link from odometry, at the odometry's stamp. The rest of the robot
// (base_link -> tool, tof and the six tilting groups) is the robot_description's (common/robot_description.h),
// published by robot_state_publisher from the URDF and joint_states: one owner per transform.
#include <geometry_msgs/TransformStamped.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <tf2_ros/transform_broadcaster.h>

#include <memory>

#include "chain_queue.h"
#include "param_loader.h"
#include "ros_conversions.h"

namespace omav_inspection {

class FramePublisherNodelet : public nodelet::Nodelet {
 public:
  // Its subscriptions first (chain_queue.h, "Lifetime"): those on a chain queue run on that queue's thread or the
  // plant's, which the nodelet framework does not stop; shutdown() waits for a callback that is running.
  ~FramePublisherNodelet() override { odometry_sub_.shutdown(); }

 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    try {
      ParamLoader params(getPrivateNodeHandle());
      params.moved("vehicle_config", "base_link -> tool / tof come from robot_description (robot_state_publisher)");
      params.moved("arm_pitch_deg", "base_link -> tool / tof come from robot_description (robot_state_publisher)");
      params.throwIfProblems();
    } catch (const std::exception& e) {
      NODELET_FATAL("frame_publisher: refusing to start: %s", e.what());
      return;
    }
    broadcaster_ = std::make_unique<tf2_ros::TransformBroadcaster>();
    beside_ = ChainQueue::acquire(ChainQueue::kBeside);  // per sample, beside the chain (chain_queue.h)
    odometry_sub_ = beside_->handle(nh).subscribe("odometry", 4, &FramePublisherNodelet::onOdometry, this);
  }

  static geometry_msgs::TransformStamped pose(const std::string& child, const Vector3& p_W, const Quaternion& q_WB) {
    geometry_msgs::TransformStamped t;
    t.child_frame_id = child;
    t.transform.translation.x = p_W.x();
    t.transform.translation.y = p_W.y();
    t.transform.translation.z = p_W.z();
    t.transform.rotation.w = q_WB.w();
    t.transform.rotation.x = q_WB.x();
    t.transform.rotation.y = q_WB.y();
    t.transform.rotation.z = q_WB.z();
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
    geometry_msgs::TransformStamped t = pose(msg->child_frame_id, s.p_W, s.q_WB);
    t.header = msg->header;
    broadcaster_->sendTransform(t);
  }

  std::unique_ptr<tf2_ros::TransformBroadcaster> broadcaster_;
  std::shared_ptr<ChainQueue> beside_;  // before the subscriber on it: it goes first
  ros::Subscriber odometry_sub_;
  ros::Time last_stamp_;
};

}  // namespace omav_inspection

PLUGINLIB_EXPORT_CLASS(omav_inspection::FramePublisherNodelet, nodelet::Nodelet)
