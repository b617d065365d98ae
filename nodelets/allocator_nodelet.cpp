// SPDX-License-Identifier: BSD-3-Clause
// Allocator nodelet: command/wrench (base_link) -> command/actuators + wrench_applied, same stamp. The
// attitude of the odometry sample of the same stamp tells the desaturation where the weight is.
#include <diagnostic_updater/diagnostic_updater.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <mutex>
#include <string>

#include "chain_queue.h"
#include "diagnostics_timer.h"
#include "input_gate.h"
#include "omav_inspection/SetRotorFailed.h"
#include "omav_inspection/allocation/actuator_predictor.h"
#include "omav_inspection/allocation/allocator.h"
#include "omav_inspection/common/input_watchdog.h"
#include "omav_inspection/common/yaml_reader.h"
#include "param_loader.h"
#include "ros_conversions.h"
#include "stamped_ring.h"

namespace omav_inspection {

class AllocatorNodelet : public nodelet::Nodelet {
 public:
  // Its subscriptions first (chain_queue.h, "Lifetime"): those on a chain queue run on that queue's thread or the
  // plant's, which the nodelet framework does not stop; shutdown() waits for a callback that is running.
  ~AllocatorNodelet() override {
    wrench_sub_.shutdown();
    odometry_sub_.shutdown();
  }

 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    pnh.setParam("wired", false);  // a restarted nodelet is not wired until it subscribes again
    diagnostics_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());
    diagnostics_->setHardwareID("allocator");
    diagnostics_->add("allocation", this, &AllocatorNodelet::diagnose);
    try {
      loadParams(pnh);
    } catch (const std::exception& e) {
      NODELET_FATAL("allocator: refusing to start: %s", e.what());
      refused_ = true;
      diagnostics_timer_ = createDiagnosticsTimer(nh, pnh, diagnostics_.get());  // reports the refusal
      return;  // inert: no publishers, so nothing reaches the actuators
    }
    actuators_pub_ = nh.advertise<Actuators>("command/actuators", 100);
    applied_pub_ = nh.advertise<geometry_msgs::WrenchStamped>("wrench_applied", 100);
    achieved_pub_ = pnh.advertise<geometry_msgs::WrenchStamped>("achieved", 1);
    rotor_service_ = pnh.advertiseService("set_rotor_failed", &AllocatorNodelet::onSetRotorFailed, this);
    initialized_ = true;
    // Queues of 10 samples (40 ms at 250 Hz): the chain never loses one of its own; a flood drops the
    // oldest (roscpp) and the stamp gaps count them (wrench_missed). Odometry last: the plant starts the
    // lockstep chain once every stage subscribes to it (plant_sim's min_odometry_subscribers).
    chain_ = ChainQueue::acquire();  // the chain's own thread (chain_queue.h)
    ros::NodeHandle chain_nh = chain_->handle(nh);
    wrench_sub_ =
        chain_nh.subscribe("command/wrench", 10, &AllocatorNodelet::onWrench, this, ros::TransportHints().tcpNoDelay());
    odometry_sub_ =
        chain_nh.subscribe("odometry", 10, &AllocatorNodelet::onOdometry, this, ros::TransportHints().tcpNoDelay());
    markWired(pnh);
    NODELET_INFO("allocator: ready, arm pitch %.1f deg, group thrust %.2f..%.2f N",
                 vehicle_.tool_pitch_rad * 180.0 / M_PI, vehicle_.groupThrustMin_n(), vehicle_.groupThrustMax_n());
    // Only now: the manager's worker threads run this timer while onInit() still builds what diagnose() reads.
    diagnostics_timer_ = createDiagnosticsTimer(nh, pnh, diagnostics_.get());
  }

  // ~vehicle_config, ~arm_pitch_deg (optional), ~controller_config (its `allocator` section), ~start_in_flight
  // (optional, default false: the vehicle starts on the ground with its rotors at idle; true: the stack is
  // engaged with the vehicle already hovering, as a pilot placed it, so the actuator predictor starts from the
  // model's hover command instead of idle and reports no phantom wrench while the real rotors are at speed),
  // ~failed_rotors (optional list of rotor indices 2 g + r known failed at start-up, default none),
  // ~declared_failure_rotor and ~declared_failure_at_s (optional, default -1 = none: the rotor is declared failed
  // at the first command stamped at or after that time [s], as an experiment's rotor_failure: does in place of
  // ESC telemetry). At run time ~set_rotor_failed (omav_inspection/SetRotorFailed) declares and restores.
  void loadParams(ros::NodeHandle& pnh) {
    ParamLoader params(pnh);
    const std::string config = params.required<std::string>("controller_config", "path to controller.yaml");
    for (const char* key : {"hold_force_n", "nominal_dt_s", "max_dt_s"})
      params.moved(key, std::string("it is allocator.") + key + " of controller_config");
    params.moved("frame_id", "commands are in base_link");
    start_in_flight_ = params.optional("start_in_flight", false);
    vehicle_ = loadVehicle(params);
    const YAML::Node config_yaml = loadYamlFile(config, "controller config");
    params_ = allocatorParamsFromYaml(config_yaml, config);
    watchdog_ = std::make_unique<InputWatchdog>("wrench",
                                                inputWatchdogParamsFromYaml(config_yaml, InputKind::kCommand, config));
    allocator_ = std::make_unique<Allocator>(vehicle_, params_);
    // Rotors known failed at start-up, and one declared failed from a stamp on (an experiment file's
    // rotor_failure: the stand-in for ESC telemetry, which the stack does not have).
    Allocator::RotorSet failed;
    for (const int rotor : params.optional("failed_rotors", std::vector<int>())) {
      if (rotor < 0 || rotor >= kNumRotors)
        params.refuse("failed_rotors", "holds " + std::to_string(rotor) + ": not a rotor index (0..11)");
      else
        failed.set(static_cast<std::size_t>(rotor));
    }
    scheduled_rotor_ = params.optional("declared_failure_rotor", -1);
    scheduled_at_s_ = params.optional("declared_failure_at_s", 0.0);
    if (scheduled_rotor_ < -1 || scheduled_rotor_ >= kNumRotors)
      params.refuse("declared_failure_rotor", "= " + std::to_string(scheduled_rotor_) + ": not -1 (none) or 0..11");
    if (!(std::isfinite(scheduled_at_s_) && scheduled_at_s_ >= 0.0))
      params.refuse("declared_failure_at_s", "= " + std::to_string(scheduled_at_s_) + ": must be finite, >= 0 [s]");
    params.throwIfProblems();
    allocator_->setFailedRotors(failed);  // throws (refused at load) if the rest cannot carry
    predictor_ = std::make_unique<ActuatorPredictor>(vehicle_);
    forward_ = std::make_unique<ForwardModel>(vehicle_);
    resetState();
  }

  void resetState() {
    allocator_->reset();
    ActuatorState start;  // idle, tilts at 0
    start.rotor_speed_rad_s.setConstant(vehicle_.rotor_speed_min_rad_s);
    if (start_in_flight_)  // the model's open-loop hover: every rotor at sqrt(m g / (12 k_f)), tilts 0
      start.rotor_speed_rad_s.setConstant(std::clamp(
          std::sqrt(vehicle_.mass_kg * vehicle_.gravity_m_s2 / (kNumRotors * vehicle_.thrust_coefficient_n_s2)),
          vehicle_.rotor_speed_min_rad_s, vehicle_.rotor_speed_max_rad_s));
    predictor_->reset(start);
    last_stamp_ = ros::Time(0);
    attitudes_.clear();
  }

  // The attitude only, for the desaturation's weight direction: world z in base_link, by stamp.
  void onOdometry(const nav_msgs::Odometry::ConstPtr& msg) {
    if (!initialized_) return;
    OdometryState odometry;
    if (!fromMsg(*msg, &odometry)) return;  // the estimator and the controller count bad odometry
    std::lock_guard<std::mutex> lock(mutex_);
    attitudes_.push(msg->header.stamp, odometry.q_WB.conjugate() * Vector3::UnitZ());
  }

  // The attitude of the sample stamped `stamp`, else the newest older one (a failsafe command), else level.
  Vector3 upFor(const ros::Time& stamp) {
    const auto* best = attitudes_.newestUpTo(stamp, /*strict=*/false);
    if (best == nullptr || best->stamp != stamp) ++attitude_unmatched_;
    return best == nullptr ? Vector3::UnitZ() : best->value;
  }

  void onWrench(const geometry_msgs::WrenchStamped::ConstPtr& msg) {
    if (!initialized_) return;
    Wrench wrench_B;
    const MsgCheck check = checkedFromMsg(*msg, kBodyFrame, &wrench_B);
    std::lock_guard<std::mutex> lock(mutex_);
    bool new_timeline = false;
    const bool admitted = admit(*watchdog_, check, msg->header.stamp, &new_timeline);
    // A new timeline is started even if this sample is refused (the last of the old one, late).
    if (new_timeline) {  // the clock went back (bag loop, sim restart): start over, never integrate negative dt
      ++time_resets_;
      resetState();
    }
    if (!admitted) {
      NODELET_WARN_THROTTLE(1.0,
                            "allocator: dropped a wrench command (%lu so far): non-finite, not in %s, or "
                            "its stamp repeated, old, ahead of or behind the clock",
                            watchdog_->refused(), kBodyFrame);
      return;
    }
    double dt = params_.nominal_dt_s;
    if (!last_stamp_.isZero()) dt = std::min((msg->header.stamp - last_stamp_).toSec(), params_.max_dt_s);
    last_stamp_ = msg->header.stamp;

    if (scheduled_rotor_ >= 0 && msg->header.stamp.toSec() >= scheduled_at_s_) {
      declare(scheduled_rotor_, true);
      scheduled_rotor_ = -1;
    }
    const AllocationResult result = allocator_->allocate(wrench_B, dt, upFor(msg->header.stamp));
    if (result.redistributed_groups > 0) ++redistributed_;
    const ActuatorState& predicted = predictor_->step(result.command, dt);
    if (result.saturated()) ++saturated_;
    if (result.request_limited) ++limited_;
    last_weight_scale_ = result.weight_scale;
    last_force_scale_ = result.force_scale;
    last_torque_scale_ = result.torque_scale;

    auto actuators = boost::make_shared<Actuators>();
    actuators->header.stamp = msg->header.stamp;
    actuators->header.frame_id = kBodyFrame;
    toMsg(result.command, actuators.get());
    auto applied = boost::make_shared<geometry_msgs::WrenchStamped>();
    applied->header = actuators->header;
    applied->wrench = toMsg(forward_->wrench(predicted));
    // wrench_applied first: in lockstep the plant steps on command/actuators and its next odometry must not
    // overtake the wrench_applied the estimator integrates with.
    applied_pub_.publish(applied);
    actuators_pub_.publish(actuators);

    if (achieved_pub_.getNumSubscribers() > 0) {
      auto achieved = boost::make_shared<geometry_msgs::WrenchStamped>();
      achieved->header = actuators->header;
      achieved->wrench = toMsg(result.achieved_B);
      achieved_pub_.publish(achieved);
    }
    ++allocated_;
  }

  // Under mutex_. Returns "" or why the declaration was refused (nothing changed then).
  std::string declare(int rotor, bool failed) {
    if (rotor < 0 || rotor >= kNumRotors) return "rotor = " + std::to_string(rotor) + " is not a rotor index (0..11)";
    Allocator::RotorSet set = allocator_->failedRotors();
    set.set(static_cast<std::size_t>(rotor), failed);
    try {
      allocator_->setFailedRotors(set);
    } catch (const std::invalid_argument& e) {
      NODELET_ERROR("allocator: %s", e.what());
      return e.what();
    }
    ++declarations_;
    NODELET_WARN("allocator: rotor %d (group %d) declared %s; failed now: %s", rotor, rotor / kRotorsPerGroup,
                 failed ? "failed" : "healthy", failedList().c_str());
    return "";
  }

  std::string failedList() const {
    std::string list;
    for (int i = 0; i < kNumRotors; ++i)
      if (allocator_->failedRotors()[static_cast<std::size_t>(i)])
        list += (list.empty() ? "" : " ") + std::to_string(i);
    return list.empty() ? "none" : list;
  }

  bool onSetRotorFailed(SetRotorFailed::Request& req, SetRotorFailed::Response& res) {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::string refusal = declare(req.rotor, req.failed);
    res.success = refusal.empty();
    res.message = refusal.empty() ? "failed rotors: " + failedList() : refusal;
    return true;
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (refused_)  // the timer starts after onInit(): refused or initialized
      stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "refused its parameters: inert (see the FATAL log)");
    else if (watchdog_->refused() > 0)
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN,
                   "dropped wrench commands: non-finite, mis-framed, or stamps repeated, old or off the clock");
    else if (allocator_->failedRotors().any())
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN,
                   "rotor(s) declared failed: " + failedList() + "; the others carry the wrench");
    else if (limited_ > 0)
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN,
                   "absurd wrench requests scaled back to the actuators' envelope");
    else if (last_weight_scale_ < 1.0 || last_force_scale_ < 1.0 || last_torque_scale_ < 1.0)
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "saturated: wrench desaturated (weight, torque, rest)");
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "ok");
    if (!initialized_) return;
    stat.add("allocated", allocated_);
    reportInput(*watchdog_, stat);
    stat.add("attitude_unmatched", attitude_unmatched_);
    stat.add("saturated", saturated_);
    stat.add("request_limited", limited_);
    stat.add("time_resets", time_resets_);
    stat.add("failed_rotors", failedList());
    stat.add("failure_declarations", declarations_);
    stat.add("redistributed", redistributed_);
    stat.add("last_weight_scale", last_weight_scale_);
    stat.add("last_force_scale", last_force_scale_);
    stat.add("last_torque_scale", last_torque_scale_);
  }

  std::atomic<bool> initialized_{false};  // set at the end of onInit(); read by callbacks on the worker threads
  bool refused_ = false;                  // parameters refused at load: inert
  VehicleModel vehicle_;
  std::unique_ptr<Allocator> allocator_;
  std::unique_ptr<ActuatorPredictor> predictor_;
  bool start_in_flight_ = false;
  std::unique_ptr<ForwardModel> forward_;
  std::unique_ptr<diagnostic_updater::Updater> diagnostics_;
  ros::Timer diagnostics_timer_;
  std::shared_ptr<ChainQueue> chain_;  // before the subscribers on it: they go first
  ros::Subscriber wrench_sub_, odometry_sub_;
  ros::Publisher actuators_pub_, applied_pub_, achieved_pub_;
  ros::ServiceServer rotor_service_;
  int scheduled_rotor_ = -1;     // declared failed once a command is stamped >= scheduled_at_s_ (-1: none)
  double scheduled_at_s_ = 0.0;  // [s] stamp
  Allocator::Params params_;
  std::unique_ptr<InputWatchdog> watchdog_;  // command/wrench
  ros::Time last_stamp_;
  StampedRing<Vector3, 16> attitudes_;  // world z in base_link, by odometry stamp
  std::mutex mutex_;
  unsigned long allocated_ = 0, saturated_ = 0, limited_ = 0, time_resets_ = 0, attitude_unmatched_ = 0;
  unsigned long declarations_ = 0, redistributed_ = 0;
  double last_weight_scale_ = 1.0, last_force_scale_ = 1.0, last_torque_scale_ = 1.0;
};

}  // namespace omav_inspection

PLUGINLIB_EXPORT_CLASS(omav_inspection::AllocatorNodelet, nodelet::Nodelet)
