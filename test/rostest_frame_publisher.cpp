// SPDX-License-Identifier: BSD-3-Clause
// The robot in tf (arm_pitch_deg = 30, overriding the vehicle file's 90): the frame publisher nodelet, the
// JointStates nodelet and robot_state_publisher on the generated robot_description (rostest_frame_publisher.test):
//  - static base_link -> tool and base_link -> tof (the URDF's fixed joints) match the 30 deg geometry computed by
//    hand here;
//  - odometry becomes world -> base_link at the odometry's stamp, and world -> tool is that pose composed with
//    the static base_link -> tool (the chain is consistent);
//  - an odometry with a NaN position, or repeating the last stamp, is not broadcast;
//  - actuator tilts become joint_states and base_link -> group_<g>: each group at its arm's end, its z axis the
//    thrust axis d_g(alpha) = cos(alpha) z_b + sin(alpha) e_t,g computed by hand; an actuator message with a NaN
//    tilt, a tilt beyond the servo's travel or the wrong size is not published.
#include <geometry_msgs/TransformStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <tf2_msgs/TFMessage.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <cmath>
#include <limits>
#include <mutex>
#include <vector>

#include "../nodelets/ros_conversions.h"  // toMsg, as the plant builds odometry
#include "omav_inspection/Actuators.h"
#include "omav_inspection/common/types.h"
#include "ros_test_helpers.h"

namespace omav_inspection {
namespace {

constexpr double kWait = 5.0;  // [s] wall time, the most any wait may take (never asserted on)

// The 30 deg tool frame by hand (vehicle_model.h: z_t declined by phi_t from -z_b toward +x_b, y_t = y_b,
// x_t = y_t x z_t; tip at 0.55 m along z_t; ToF at R_BT * (-0.06, 0, 0.12)).
const double kC30 = std::sqrt(3.0) / 2.0;
const Vector3 kZt(0.5, 0.0, -kC30);
const Vector3 kYt(0.0, 1.0, 0.0);
const Vector3 kXt(-kC30, 0.0, -0.5);  // (0,1,0) x (0.5, 0, -c30)
const Vector3 kTip_B(0.275, 0.0, -0.55 * kC30);
const Vector3 kTof_B(0.06 * kC30 + 0.06, 0.0, 0.03 - 0.12 * kC30);  // -0.06 x_t + 0.12 z_t

Vector3 translation(const geometry_msgs::TransformStamped& t) {
  return Vector3(t.transform.translation.x, t.transform.translation.y, t.transform.translation.z);
}
Quaternion rotation(const geometry_msgs::TransformStamped& t) {
  const auto& q = t.transform.rotation;
  return Quaternion(q.w, q.x, q.y, q.z);
}

void expectNear(const Vector3& actual, const Vector3& expected, double tol, const std::string& what) {
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(actual[i], expected[i], tol) << what << " [" << i << "]";
}

class FramePublisherWiring : public ::testing::Test {
 protected:
  FramePublisherWiring() : listener_(buffer_) {}

  void SetUp() override {
    odometry_pub_ = nh_.advertise<nav_msgs::Odometry>("odometry", 10);
    actuators_pub_ = nh_.advertise<Actuators>("actuators", 10);
    joints_sub_ = nh_.subscribe("joint_states", 100, &FramePublisherWiring::onJoints, this);
    tf_sub_ = nh_.subscribe("/tf", 100, &FramePublisherWiring::onTf, this);
    ASSERT_TRUE(waitFor([&] { return odometry_pub_.getNumSubscribers() > 0 && tf_sub_.getNumPublishers() > 0; }))
        << "frame publisher nodelet did not come up (odometry subscribers " << odometry_pub_.getNumSubscribers()
        << ", /tf publishers " << tf_sub_.getNumPublishers() << ")";
    ros::WallDuration(0.2).sleep();  // a connection counted on one side may still be finishing on the other
  }

  template <typename Pred>
  bool waitFor(Pred pred, double timeout_s = kWait) {
    return test::waitFor(pred, timeout_s);
  }

  void publish(const Vector3& p, const Quaternion& q, const ros::Time& stamp) {
    OdometryState state;
    state.p_W = p;
    state.q_WB = q;  // as given: a NaN pose must reach the nodelet unchanged
    odometry_pub_.publish(toMsg(state, stamp));
  }

  // Raw /tf (the buffer itself refuses NaN, so only the wire shows whether the nodelet dropped it).
  void onTf(const tf2_msgs::TFMessage::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& t : m->transforms)
      if (t.header.frame_id == "world" && t.child_frame_id == "base_link") odometry_tfs_.push_back(t);
  }
  void onJoints(const sensor_msgs::JointState::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    joint_states_.push_back(*m);
  }
  std::vector<sensor_msgs::JointState> jointStates() {
    std::lock_guard<std::mutex> lock(mutex_);
    return joint_states_;
  }
  size_t odometryTfCount() {
    std::lock_guard<std::mutex> lock(mutex_);
    return odometry_tfs_.size();
  }
  std::vector<geometry_msgs::TransformStamped> odometryTfs() {
    std::lock_guard<std::mutex> lock(mutex_);
    return odometry_tfs_;
  }

  ros::Time latestStamp(const std::string& target, const std::string& source) {
    try {
      return buffer_.lookupTransform(target, source, ros::Time(0)).header.stamp;
    } catch (const tf2::TransformException&) {
      return ros::Time();
    }
  }

  ros::NodeHandle nh_;
  tf2_ros::Buffer buffer_;
  tf2_ros::TransformListener listener_;
  ros::Publisher odometry_pub_, actuators_pub_;
  ros::Subscriber tf_sub_, joints_sub_;
  std::mutex mutex_;
  std::vector<geometry_msgs::TransformStamped> odometry_tfs_;
  std::vector<sensor_msgs::JointState> joint_states_;
};

TEST_F(FramePublisherWiring, StaticToolAndTofFramesFollowThe30DegArm) {
  ASSERT_TRUE(waitFor([&] {
    return buffer_.canTransform("base_link", "tool", ros::Time(0)) &&
           buffer_.canTransform("base_link", "tof", ros::Time(0));
  })) << "no static base_link -> tool / tof";
  const auto tool = buffer_.lookupTransform("base_link", "tool", ros::Time(0));
  const auto tof = buffer_.lookupTransform("base_link", "tof", ros::Time(0));

  // The tool frame: origin at the tip, axes (x_t, y_t, z_t) as columns of its rotation.
  expectNear(translation(tool), kTip_B, 1e-12, "tool tip in base_link");
  const Matrix3 R_BT = rotation(tool).toRotationMatrix();
  expectNear(R_BT.col(0), kXt, 1e-12, "x_t");
  expectNear(R_BT.col(1), kYt, 1e-12, "y_t");
  expectNear(R_BT.col(2), kZt, 1e-12, "z_t");

  // The ToF camera: at R_BT * offset, oriented like the tool.
  expectNear(translation(tof), kTof_B, 1e-12, "tof in base_link");
  const Matrix3 R_BC = rotation(tof).toRotationMatrix();
  EXPECT_NEAR((R_BC - R_BT).cwiseAbs().maxCoeff(), 0.0, 1e-12) << "tof orientation differs from the tool's\n"
                                                               << R_BC << "\nvs\n"
                                                               << R_BT;
}

TEST_F(FramePublisherWiring, OdometryBecomesWorldToBaseLinkAndDropsBadOdometry) {
  ASSERT_TRUE(waitFor([&] { return buffer_.canTransform("base_link", "tool", ros::Time(0)); }));
  const ros::Time t1 = ros::Time::now();
  const ros::Time t2 = t1 + ros::Duration(0.01);
  const ros::Time t3 = t1 + ros::Duration(0.02);

  // 1) A known pose: world -> base_link at its stamp is exactly that pose.
  const Vector3 p1(1.5, -2.25, 3.0);
  const Quaternion q1 = Quaternion(Eigen::AngleAxisd(0.7, Vector3(0.3, -0.5, 0.8).normalized())).normalized();
  publish(p1, q1, t1);
  ASSERT_TRUE(waitFor([&] { return buffer_.canTransform("world", "base_link", t1); })) << "no world -> base_link";
  const auto wb = buffer_.lookupTransform("world", "base_link", t1);
  EXPECT_EQ(wb.header.stamp, t1);
  expectNear(translation(wb), p1, 1e-9, "world -> base_link translation");
  const Quaternion q_wb = rotation(wb);
  EXPECT_NEAR(q_wb.w(), q1.w(), 1e-9);
  EXPECT_NEAR(q_wb.x(), q1.x(), 1e-9);
  EXPECT_NEAR(q_wb.y(), q1.y(), 1e-9);
  EXPECT_NEAR(q_wb.z(), q1.z(), 1e-9);

  // The chain: world -> tool = pose * (base_link -> tool).
  ASSERT_TRUE(buffer_.canTransform("world", "tool", t1));
  const auto wt = buffer_.lookupTransform("world", "tool", t1);
  expectNear(translation(wt), p1 + q1 * kTip_B, 1e-9, "tool tip in world");
  Matrix3 R_BT;
  R_BT << kXt, kYt, kZt;
  EXPECT_NEAR((rotation(wt).toRotationMatrix() - q1.toRotationMatrix() * R_BT).cwiseAbs().maxCoeff(), 0.0, 1e-9)
      << "world -> tool orientation";
  ASSERT_TRUE(waitFor([&] { return odometryTfCount() == 1; }));
  const size_t count_good = odometryTfCount();

  // 2) A NaN position is not broadcast: nothing on /tf, the latest world -> base_link keeps stamp t1.
  publish(Vector3(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0), q1, t2);
  EXPECT_FALSE(waitFor([&] { return odometryTfCount() > count_good; }, 0.5)) << "a NaN odometry reached /tf";
  EXPECT_EQ(latestStamp("world", "base_link"), t1);
  EXPECT_FALSE(buffer_.canTransform("world", "base_link", t2));

  // 3) A repeat of the last stamp (with another pose) is not broadcast either.
  publish(Vector3(9.0, 9.0, 9.0), q1, t1);
  EXPECT_FALSE(waitFor([&] { return odometryTfCount() > count_good; }, 0.5)) << "a repeated stamp reached /tf";

  // 4) The next good odometry goes through, and the pose at t1 is still the first one.
  const Vector3 p3(1.6, -2.25, 3.0);
  publish(p3, q1, t3);
  ASSERT_TRUE(waitFor([&] { return latestStamp("world", "base_link") == t3; })) << "odometry after the NaN lost";
  expectNear(translation(buffer_.lookupTransform("world", "base_link", t3)), p3, 1e-9, "pose at t3");
  expectNear(translation(buffer_.lookupTransform("world", "base_link", t1)), p1, 1e-9, "pose at t1 after t3");
  ASSERT_TRUE(waitFor([&] { return odometryTfCount() == count_good + 1; }));
  const auto tfs = odometryTfs();
  ASSERT_EQ(tfs.size(), 2u);
  EXPECT_EQ(tfs[0].header.stamp, t1);
  EXPECT_EQ(tfs[1].header.stamp, t3);
  for (const auto& t : tfs) EXPECT_TRUE(translation(t).allFinite());
}

TEST_F(FramePublisherWiring, TiltJointsTurnEachGroupAboutItsArm) {
  ASSERT_TRUE(waitFor([&] { return actuators_pub_.getNumSubscribers() > 0 && joints_sub_.getNumPublishers() > 0; }))
      << "the JointStates nodelet did not come up";
  ros::WallDuration(0.2).sleep();
  const std::vector<double> tilts = {0.0, 0.3, -0.7, 1.2, 3.0, -2.0};  // [rad]
  Actuators a;
  a.angles = tilts;
  a.angular_velocities.assign(12, 500.0);
  a.header.stamp = ros::Time::now();
  actuators_pub_.publish(a);
  ASSERT_TRUE(waitFor([&] { return jointStates().size() == 1; })) << "no joint_states";
  const sensor_msgs::JointState js = jointStates()[0];
  EXPECT_EQ(js.header.stamp, a.header.stamp);
  ASSERT_EQ(js.name.size(), 6u);
  ASSERT_EQ(js.position.size(), 6u);
  for (int g = 0; g < 6; ++g) {
    EXPECT_EQ(js.name[g], "group_" + std::to_string(g) + "_tilt");
    EXPECT_EQ(js.position[g], tilts[g]);
  }

  // By hand: group g at azimuth 30 + 60 g deg, 0.3 m out; e_t = z_b x e_r; d_g = cos(alpha) z_b + sin(alpha) e_t.
  for (int g = 0; g < 6; ++g) {
    const std::string link = "group_" + std::to_string(g);
    ASSERT_TRUE(waitFor([&] { return buffer_.canTransform("base_link", link, a.header.stamp); })) << "no " << link;
    const auto t = buffer_.lookupTransform("base_link", link, a.header.stamp);
    const double gamma = (30.0 + 60.0 * g) * M_PI / 180.0;
    const Vector3 e_r(std::cos(gamma), std::sin(gamma), 0.0), e_t(-std::sin(gamma), std::cos(gamma), 0.0);
    expectNear(translation(t), 0.3 * e_r, 1e-9, link + " origin");
    const Matrix3 R = rotation(t).toRotationMatrix();
    expectNear(R.col(2), std::cos(tilts[g]) * Vector3::UnitZ() + std::sin(tilts[g]) * e_t, 1e-9, link + " thrust axis");
    expectNear(R.col(0), e_r, 1e-9, link + " tilt axis (x = e_r, turning about -x)");
  }

  // Refused: a NaN tilt, a tilt beyond the servo's travel (vehicle.yaml: +/- 360 deg), 5 angles. Then a good one.
  Actuators nan = a, far = a, short_one = a;
  nan.angles[2] = std::numeric_limits<double>::quiet_NaN();
  far.angles[4] = 6.3;
  short_one.angles.resize(5);
  for (Actuators* bad : {&nan, &far, &short_one}) {
    bad->header.stamp = ros::Time::now();
    actuators_pub_.publish(*bad);
  }
  EXPECT_FALSE(waitFor([&] { return jointStates().size() > 1; }, 0.5)) << "a bad actuator message became joint_states";
  Actuators next = a;
  next.angles[0] = 0.5;
  next.header.stamp = ros::Time::now();
  actuators_pub_.publish(next);
  ASSERT_TRUE(waitFor([&] { return jointStates().size() == 2; })) << "the good message after the bad ones was lost";
  EXPECT_EQ(jointStates()[1].position[0], 0.5);
}

}  // namespace
}  // namespace omav_inspection

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "rostest_frame_publisher");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
