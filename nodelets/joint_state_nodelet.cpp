// SPDX-License-Identifier: BSD-3-Clause
// The tilt of the six rotor groups as sensor_msgs/JointState (joints group_<g>_tilt of the robot_description,
// common/robot_description.h), so robot_state_publisher moves the groups in tf and rviz shows them tilting.
// Input `actuators` (omav_inspection/Actuators): command/actuators on the vehicle (what the allocator asks;
// the servos have no feedback topic here), ground_truth/actuators in simulation (what the plant's servos do).
// Visualisation only: nothing downstream flies on it.
#include <diagnostic_updater/diagnostic_updater.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <sensor_msgs/JointState.h>

#include <array>
#include <memory>
#include <mutex>
#include <string>

#include "chain_queue.h"
#include "diagnostics_timer.h"
#include "omav_inspection/common/robot_description.h"
#include "param_loader.h"
#include "ros_conversions.h"

namespace omav_inspection {

class JointStatesNodelet : public nodelet::Nodelet {
 public:
  // Its subscriptions first (chain_queue.h, "Lifetime"): those on a chain queue run on that queue's thread or the
  // plant's, which the nodelet framework does not stop; shutdown() waits for a callback that is running.
  ~JointStatesNodelet() override { actuators_sub_.shutdown(); }

 private:
  enum Drop { kSize, kInvalid, kTravel, kDrops };

  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    diagnostics_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());
    diagnostics_->setHardwareID("joint_states");
    diagnostics_->add("joint_states", this, &JointStatesNodelet::diagnose);
    try {
      ParamLoader params(pnh);  // ~vehicle_config (the servo travel), ~arm_pitch_deg (optional), ~max_rate_hz
      vehicle_ = loadVehicle(params);
      max_rate_hz_ = params.optional("max_rate_hz", 50.0);  // [Hz] of ROS and of wall time; 0: every message
      params.throwIfProblems();
      if (!(max_rate_hz_ >= 0.0) || !std::isfinite(max_rate_hz_))
        throw std::invalid_argument(pnh.resolveName("max_rate_hz") + " = " + std::to_string(max_rate_hz_) +
                                    ": needs a finite rate >= 0 Hz");
    } catch (const std::exception& e) {
      NODELET_FATAL("joint_states: refusing to start: %s", e.what());
      refused_ = true;
      diagnostics_timer_ = createDiagnosticsTimer(nh, pnh, diagnostics_.get());  // reports the refusal
      return;
    }
    for (int g = 0; g < kNumGroups; ++g) names_[g] = tiltJointName(g);
    joint_pub_ = nh.advertise<sensor_msgs::JointState>("joint_states", 10);
    beside_ = ChainQueue::acquire(ChainQueue::kBeside);  // per sample, beside the chain (chain_queue.h)
    actuators_sub_ = beside_->handle(nh).subscribe("actuators", 10, &JointStatesNodelet::onActuators, this);
    // Only now: the manager's worker threads run this timer while onInit() still builds what diagnose() reads.
    diagnostics_timer_ = createDiagnosticsTimer(nh, pnh, diagnostics_.get());
  }

  void onActuators(const Actuators::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++received_;
    ActuatorState s;
    std::string why;
    if (!fromMsg(*msg, &s, &why)) {
      drop(msg->angles.size() != kNumGroups || msg->angular_velocities.size() != kNumRotors ? kSize : kInvalid, why);
      return;
    }
    constexpr double kTravelTolerance_rad = 1e-6;  // the clamp's rounding
    if (s.tilt_rad.minCoeff() < vehicle_.tilt_min_rad - kTravelTolerance_rad ||
        s.tilt_rad.maxCoeff() > vehicle_.tilt_max_rad + kTravelTolerance_rad) {
      drop(kTravel, "a tilt beyond the servo's travel");
      return;
    }
    const ros::Time stamp = msg->header.stamp;
    if (stamp < last_published_) last_published_ = ros::Time();  // time went back (a bag loop): start again
    // At most max_rate_hz of ROS time, and 1.25 x that of wall time (the margin: jitter of a realtime stream): a
    // lockstep run at 20x real time would otherwise hand robot_state_publisher 1000 joint states per wall second,
    // and it asks the master for its tf_prefix at each one.
    const ros::WallTime wall = ros::WallTime::now();
    if (!last_published_.isZero() && max_rate_hz_ > 0.0 &&
        ((stamp - last_published_).toSec() < 1.0 / max_rate_hz_ ||
         (wall - last_published_wall_).toSec() < 0.8 / max_rate_hz_))
      return;
    last_published_ = stamp;
    last_published_wall_ = wall;
    auto joints = boost::make_shared<sensor_msgs::JointState>();
    joints->header.stamp = stamp;
    joints->name.assign(names_.begin(), names_.end());
    joints->position.assign(s.tilt_rad.data(), s.tilt_rad.data() + kNumGroups);
    joint_pub_.publish(sensor_msgs::JointState::ConstPtr(joints));
    ++published_;
  }

  void drop(Drop d, const std::string& why) {
    ++drops_[d];
    NODELET_WARN_THROTTLE(1.0, "joint_states: dropped an actuator message: %s", why.c_str());
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (refused_) {
      stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "refused its parameters: inert (see the FATAL log)");
      return;
    }
    const unsigned long dropped = drops_[kSize] + drops_[kInvalid] + drops_[kTravel];
    if (received_ == 0)
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no actuator message yet");
    else if (dropped > 0)
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "publishing; dropped bad actuator messages");
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "publishing");
    stat.add("received", received_);
    stat.add("published", published_);
    stat.add("dropped_size", drops_[kSize]);
    stat.add("dropped_invalid", drops_[kInvalid]);
    stat.add("dropped_travel", drops_[kTravel]);
  }

  bool refused_ = false;
  VehicleModel vehicle_;
  double max_rate_hz_ = 50.0;
  std::array<std::string, kNumGroups> names_;
  ros::Time last_published_;
  ros::WallTime last_published_wall_;
  unsigned long received_ = 0, published_ = 0;
  std::array<unsigned long, kDrops> drops_{};
  std::unique_ptr<diagnostic_updater::Updater> diagnostics_;
  ros::Timer diagnostics_timer_;
  ros::Publisher joint_pub_;
  std::shared_ptr<ChainQueue> beside_;  // before the subscriber on it: it goes first
  ros::Subscriber actuators_sub_;
  std::mutex mutex_;
};

}  // namespace omav_inspection

PLUGINLIB_EXPORT_CLASS(omav_inspection::JointStatesNodelet, nodelet::Nodelet)
