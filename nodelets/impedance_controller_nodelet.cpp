// SPDX-License-Identifier: BSD-3-Clause
// Selective impedance controller nodelet: odometry k + wrench_estimate k + reference -> command/wrench k.
// Every input passes the envelope and its InputWatchdog first. Failsafe: without fresh odometry + estimate
// it commands a slow level descent (see onWatchdog); a stale trajectory point is held still. The reference: a
// shaped set point (command/pose, initial hold), a one-point command/trajectory (goes stale) or a multi-point
// one (a Trajectory sampled at each odometry stamp, held at its last knot after its end).
#include <diagnostic_updater/diagnostic_updater.h>
#include <dynamic_reconfigure/server.h>
#include <geometry_msgs/PoseStamped.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <trajectory_msgs/MultiDOFJointTrajectory.h>

#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "chain_queue.h"
#include "diagnostics_timer.h"
#include "input_gate.h"
#include "omav_inspection/ImpedanceControllerConfig.h"
#include "omav_inspection/SetPreset.h"
#include "omav_inspection/WrenchBias.h"
#include "omav_inspection/common/envelope.h"
#include "omav_inspection/common/failsafe.h"
#include "omav_inspection/common/input_watchdog.h"
#include "omav_inspection/common/yaml_reader.h"
#include "omav_inspection/control/impedance_controller.h"
#include "omav_inspection/control/impedance_presets.h"
#include "omav_inspection/control/setpoint_shaper.h"
#include "omav_inspection/planning/trajectory.h"
#include "param_loader.h"
#include "reference_conversions.h"
#include "ros_conversions.h"
#include "stamped_ring.h"
#include "trajectory_conversions.h"

namespace omav_inspection {

class ImpedanceControllerNodelet : public nodelet::Nodelet {
 public:
  // Its subscriptions first (chain_queue.h, "Lifetime"): those on a chain queue run on that queue's thread or the
  // plant's, which the nodelet framework does not stop; shutdown() waits for a callback that is running.
  ~ImpedanceControllerNodelet() override {
    odometry_sub_.shutdown();
    estimate_sub_.shutdown();
    pose_sub_.shutdown();
    trajectory_sub_.shutdown();
    bias_sub_.shutdown();
  }

 private:
  using OdometryRing = StampedRing<ControlState, 8>;
  using Sample = OdometryRing::Entry;  // stamp, value: the state

  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    pnh.setParam("wired", false);  // a restarted nodelet is not wired until it subscribes again
    diagnostics_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());
    diagnostics_->setHardwareID("impedance_controller");
    diagnostics_->add("impedance_controller", this, &ImpedanceControllerNodelet::diagnose);
    try {
      loadParams(pnh);
    } catch (const std::exception& e) {
      NODELET_FATAL("impedance_controller: refusing to start: %s", e.what());
      refused_ = true;
      diagnostics_timer_ = createDiagnosticsTimer(nh, pnh, diagnostics_.get());  // reports the refusal
      return;
    }
    wrench_pub_ = nh.advertise<geometry_msgs::WrenchStamped>("command/wrench", 100);
    reference_pub_ = pnh.advertise<geometry_msgs::PoseStamped>("reference", 10);
    preset_srv_ = pnh.advertiseService("set_preset", &ImpedanceControllerNodelet::onSetPreset, this);
    reconfigure_ = std::make_unique<dynamic_reconfigure::Server<ImpedanceControllerConfig>>(reconfigure_mutex_, pnh);
    reconfigure_->updateConfig(toConfig());
    reconfigure_->setCallback([this](ImpedanceControllerConfig& c, uint32_t) { onReconfigure(c); });
    watchdog_ = nh.createTimer(ros::Duration(0.01), &ImpedanceControllerNodelet::onWatchdog, this);
    initialized_ = true;
    // Queues of 10 samples (40 ms at 250 Hz), oldest dropped under a flood (counted by the stamp gaps);
    // odometry last: the plant starts the lockstep chain once every stage subscribes to it.
    pose_sub_ = nh.subscribe("command/pose", 1, &ImpedanceControllerNodelet::onPose, this);
    trajectory_sub_ = nh.subscribe("command/trajectory", 10, &ImpedanceControllerNodelet::onTrajectory, this);
    bias_sub_ = nh.subscribe("command/wrench_bias", 2, &ImpedanceControllerNodelet::onBias, this);
    chain_ = ChainQueue::acquire();  // the chain's own thread (chain_queue.h)
    ros::NodeHandle chain_nh = chain_->handle(nh);
    estimate_sub_ = chain_nh.subscribe("wrench_estimate", 10, &ImpedanceControllerNodelet::onEstimate, this,
                                       ros::TransportHints().tcpNoDelay());
    odometry_sub_ = chain_nh.subscribe("odometry", 10, &ImpedanceControllerNodelet::onOdometry, this,
                                       ros::TransportHints().tcpNoDelay());
    markWired(pnh);
    NODELET_INFO("impedance_controller: preset '%s' (%s frame)", controller_->preset().name.c_str(),
                 frameName(controller_->preset().frame));
    // Only now: the manager's worker threads run this timer while onInit() still builds what diagnose() reads.
    diagnostics_timer_ = createDiagnosticsTimer(nh, pnh, diagnostics_.get());
  }

  // ~vehicle_config, ~arm_pitch_deg (optional), ~controller_config (sections impedance_controller, failsafe,
  // setpoint_shaping), ~presets_config, ~preset (a Table III row), ~initial_hold/{position_m [m] world, yaw_deg
  // [deg]} (optional: the set point from the first sample until a reference arrives, flown to from the first
  // odometry pose — the take-off; without it, the first odometry pose is held), ~shape_setpoints (optional,
  // default true: set points are flown to along SetpointShaper segments; false: a set point is a step, as the
  // law's own tests want it).
  void loadParams(ros::NodeHandle& pnh) {
    ParamLoader params(pnh);
    const std::string config = params.required<std::string>("controller_config", "path to controller.yaml");
    const std::string presets = params.required<std::string>("presets_config", "path to impedance_presets.yaml");
    const std::string preset = params.required<std::string>("preset", "a Table III row");
    if (params.has("initial_hold")) {
      const auto p = params.numbers("initial_hold/position_m", 3, "[m] x, y, z in world");
      const double yaw_deg = params.required<double>("initial_hold/yaw_deg", "[deg]");
      if (p.size() == 3 && !(Vector3(p[0], p[1], p[2]).allFinite() && std::isfinite(yaw_deg)))
        params.refuse("initial_hold", "needs finite position_m and yaw_deg");
      else if (p.size() == 3)
        holdInitially(Vector3(p[0], p[1], p[2]), yaw_deg * (M_PI / 180.0));
    }
    const bool shape = params.optional("shape_setpoints", true);
    params.moved("odometry_timeout_s", "it is failsafe.odometry_timeout_s of controller_config");
    params.moved("failsafe_thrust_fraction", "it is failsafe.thrust_fraction of controller_config");
    vehicle_ = loadVehicle(params);  // throws the parameter problems collected so far
    const YAML::Node config_yaml = loadYamlFile(config, "controller config");
    policy_ = std::make_unique<FailsafePolicy>(failsafeParamsFromYaml(config_yaml, config));
    const Envelope envelope = envelopeFromYaml(config_yaml, config);
    const InputWatchdogParams samples = inputWatchdogParamsFromYaml(config_yaml, InputKind::kSample, config);
    odometry_watchdog_ = std::make_unique<InputWatchdog>("odometry", samples);
    estimate_watchdog_ = std::make_unique<InputWatchdog>("estimate", samples);
    reference_watchdog_ = std::make_unique<InputWatchdog>(
        "reference", inputWatchdogParamsFromYaml(config_yaml, InputKind::kReference, config));
    bias_watchdog_ = std::make_unique<InputWatchdog>(
        "bias", inputWatchdogParamsFromYaml(config_yaml, InputKind::kReference, config));
    presets_ = loadImpedancePresets(presets);
    controller_ =
        std::make_unique<ImpedanceController>(vehicle_, impedanceControllerParamsFromYaml(config_yaml, config),
                                              selectPreset(presets_, preset, vehicle_.tool_pitch_rad));
    controller_->setEnvelope(envelope);
    shaper_ = std::make_unique<SetpointShaper>(shape ? setpointShaperParamsFromYaml(config_yaml, config)
                                                     : SetpointShaperParams{0.0, 0.0, 0.0});
  }

  // The set point from the first sample on (level at yaw), flown to from where the vehicle is: deterministic,
  // no race with a first command/pose.
  void holdInitially(const Vector3& p_W, double yaw_rad) {
    setpoint_p_W_ = p_W;
    setpoint_q_WB_ = Quaternion(Eigen::AngleAxisd(yaw_rad, Vector3::UnitZ()));
    setpoint_pending_ = true;
  }

  // At each odometry sample: a pending Trajectory takes over from its first knot's time on; the shaper starts at
  // the first pose (level, its yaw), takes a new set point at the first sample after it arrived (a trajectory
  // bypasses it).
  void updateReference(const ControlState& s, double t_s) {
    if (trajectories_.update(t_s)) {  // held at its last knot at rest: the planner's to replace, not an error
      ++trajectory_ended_;
      NODELET_INFO("impedance_controller: trajectory ended at %.3f s: holding its last knot",
                   trajectories_.followed().end_s());
    }
    if (trajectories_.active()) have_reference_ = true;
    if (point_reference_ || trajectories_.active()) return;
    if (!shaper_->initialized()) {
      const double yaw = std::atan2(s.q_WB.toRotationMatrix()(1, 0), s.q_WB.toRotationMatrix()(0, 0));
      shaper_->reset(s.p_W, Quaternion(Eigen::AngleAxisd(yaw, Vector3::UnitZ())), t_s);
      if (!setpoint_pending_)
        NODELET_INFO("impedance_controller: no set point yet, holding (%.2f, %.2f, %.2f)", s.p_W.x(), s.p_W.y(),
                     s.p_W.z());
    }
    if (setpoint_pending_) {
      shaper_->setTarget(setpoint_p_W_, setpoint_q_WB_, t_s);
      setpoint_pending_ = false;
      if (shaper_->segmentEnd_s() > t_s)
        NODELET_INFO("impedance_controller: flying to (%.2f, %.2f, %.2f) in %.2f s", setpoint_p_W_.x(),
                     setpoint_p_W_.y(), setpoint_p_W_.z(), shaper_->segmentEnd_s() - t_s);
    }
    reference_ = shaper_->sample(t_s);
    have_reference_ = true;
  }

  void onOdometry(const nav_msgs::Odometry::ConstPtr& msg) {
    if (!initialized_) return;
    OdometryState o;
    MsgCheck check = checkedFromMsg(*msg, &o);
    const Envelope& envelope = controller_->envelope();
    if (check == MsgCheck::kOk && !(envelope.position(o.p_W) && envelope.twist(o.v_B.head<3>(), o.v_B.tail<3>())))
      check = MsgCheck::kInvalid;
    std::lock_guard<std::mutex> lock(mutex_);
    bool new_timeline = false;
    const bool admitted = admit(*odometry_watchdog_, check, msg->header.stamp, &new_timeline);
    // A new timeline is started even if this sample is refused (the last of the old one, late).
    if (new_timeline) {  // the clock went back (a bag loop): start over
      controller_->reset();
      if (shaper_->initialized())  // at rest at its set point, on the new timeline
        shaper_->reset(shaper_->target_p_W(), shaper_->target_q_WB(), msg->header.stamp.toSec());
      if (trajectories_.active() || trajectories_.pending()) {  // stamped on the old timeline: held where it was
        const ControlReference r = referenceAt(last_odometry_s_);
        reference_ = ControlReference();
        reference_.p_W = r.p_W;
        reference_.q_WB = r.q_WB;
        point_reference_ = reference_held_ = true;
        trajectories_.stop();
      }
      policy_->reset();
      estimate_watchdog_->reset();
      odometry_.clear();
      pending_estimate_.reset();
      pending_bias_.reset();  // a tare belongs to its timeline (a bag loop replays the flight without it)
      controller_->setWrenchBias(Wrench::Zero());
      ++time_resets_;
    }
    if (!admitted) {
      NODELET_WARN_THROTTLE(1.0,
                            "impedance_controller: dropped an odometry sample (%lu so far): outside the "
                            "envelope, not world -> base_link, or its stamp repeated, old, ahead of or behind "
                            "the clock",
                            odometry_watchdog_->refused());
      return;
    }
    ControlState s;
    s.p_W = o.p_W;
    s.q_WB = o.q_WB;
    s.v_B = o.v_B.head<3>();
    s.omega_B = o.v_B.tail<3>();
    odometry_.push(msg->header.stamp, s);
    last_state_ = s;
    last_odometry_s_ = msg->header.stamp.toSec();
    updateReference(s, last_odometry_s_);
    if (pending_estimate_ && pending_estimate_->stamp == msg->header.stamp) {
      // Its estimate came first (the manager's threads deliver the shared odometry message to the estimator
      // and to this nodelet in either order): answer it now.
      const Pending pending = *pending_estimate_;
      pending_estimate_.reset();
      answer(odometry_.last(), pending.tau_hat_B);
    } else if (policy_->failsafeFor(msg->header.stamp.toSec(), previousStamp(msg->header.stamp))) {
      publishFailsafe(msg->header.stamp);  // engaged: every odometry sample gets the failsafe command
    }
  }

  void onEstimate(const geometry_msgs::WrenchStamped::ConstPtr& msg) {
    if (!initialized_) return;
    Wrench tau_hat_B;
    MsgCheck check = checkedFromMsg(*msg, kBodyFrame, &tau_hat_B);
    if (check == MsgCheck::kOk && !controller_->envelope().wrench(tau_hat_B)) check = MsgCheck::kInvalid;
    std::lock_guard<std::mutex> lock(mutex_);
    bool new_timeline = false;
    if (!admit(*estimate_watchdog_, check, msg->header.stamp, &new_timeline)) {
      NODELET_WARN_THROTTLE(1.0,
                            "impedance_controller: dropped a wrench estimate (%lu so far): outside the "
                            "envelope, not in %s, or its stamp repeated, old, ahead of or behind the clock",
                            estimate_watchdog_->refused(), kBodyFrame);
      return;
    }
    const Sample* sample = odometry_.at(msg->header.stamp);
    if (sample == nullptr) {
      if (pending_estimate_) ++unmatched_estimate_;  // replaced: its odometry never came
      pending_estimate_ = Pending{msg->header.stamp, tau_hat_B};
      return;
    }
    answer(*sample, tau_hat_B);
  }

  // The reference at stamp t_s: a Trajectory's (see TrajectoryFollower), else the point's or the shaper's.
  ControlReference referenceAt(double t_s) const {
    ControlReference r;
    if (trajectories_.sample(t_s, &r)) return r;
    return point_reference_ ? reference_ : shaper_->sample(t_s);
  }

  // command/wrench_bias (omav_inspection/WrenchBias): a tare from the planner, checked at once (frame, finite,
  // the controller's bounds, a fresh stamp, apply_from within 1 s after it) and applied from the first sample
  // stamped >= apply_from, so a lockstep run does not depend on when it arrived. A refused one changes nothing.
  void onBias(const omav_inspection::WrenchBias::ConstPtr& msg) {
    if (!initialized_) return;
    const Wrench b = toWrench(msg->bias);
    std::lock_guard<std::mutex> lock(mutex_);
    const auto& p = controller_->params();
    MsgCheck check = msg->header.frame_id != kBodyFrame ? MsgCheck::kFrame : MsgCheck::kOk;
    const double lead_s = (msg->apply_from - msg->header.stamp).toSec();
    if (check == MsgCheck::kOk && !(p.biasWithinBounds(b) && lead_s >= 0.0 && lead_s <= 1.0))
      check = MsgCheck::kInvalid;
    bool new_timeline = false;
    if (!admit(*bias_watchdog_, check, msg->header.stamp, &new_timeline)) {
      NODELET_WARN(
          "impedance_controller: refused a wrench bias (%lu so far): not in %s, not finite, beyond "
          "%.1f N / %.1f N m, apply_from not within 1 s after its stamp, or its stamp old or off the clock",
          bias_watchdog_->refused(), kBodyFrame, p.max_bias_force_n, p.max_bias_torque_nm);
      return;
    }
    pending_bias_ = PendingBias{msg->apply_from, b};
  }

  // One matched sample: the impedance law, then what FailsafePolicy allows (normal, failsafe or nothing).
  void answer(const Sample& sample, const Wrench& tau_hat_B) {
    if (pending_bias_ && sample.stamp >= pending_bias_->apply_from) {
      if (controller_->setWrenchBias(pending_bias_->bias_B)) {
        ++biases_applied_;
        const Wrench& b = pending_bias_->bias_B;
        NODELET_INFO(
            "impedance_controller: t = %.3f s: wrench bias (%.2f, %.2f, %.2f) N, (%.2f, %.2f, %.2f) N m "
            "cancelled from here on",
            sample.stamp.toSec(), b[0], b[1], b[2], b[3], b[4], b[5]);
      }
      pending_bias_.reset();
    }
    Wrench wrench_B;
    // the reference at this sample's own stamp (a later odometry sample may already have arrived)
    const ControlReference reference = referenceAt(sample.stamp.toSec());
    if (!controller_->compute(sample.value, reference, tau_hat_B, wrench_B)) {
      ++refused_implausible_;  // the controller's own check (inputs are checked above): no command from it
      NODELET_WARN_THROTTLE(1.0, "impedance_controller: state, reference or estimate outside the envelope (%lu)",
                            refused_implausible_);
      return;
    }
    switch (policy_->sample(sample.stamp.toSec(), previousStamp(sample.stamp))) {
      case FailsafePolicy::Answer::kNone:
        ++held_back_;  // not newer than the last command
        return;
      case FailsafePolicy::Answer::kFailsafe:
        publishFailsafe(sample.stamp);  // engaged: counting fresh samples toward recovery
        return;
      case FailsafePolicy::Answer::kNormal:
        if (policy_->engagements() > 0 && released_engagements_ != policy_->engagements()) {
          released_engagements_ = policy_->engagements();
          NODELET_WARN("impedance_controller: %d fresh samples in a row: failsafe released",
                       policy_->params().recovery_samples);
        }
        publish(wrench_B, sample.stamp);
        publishReference(reference, sample.stamp);
        return;
    }
  }

  // ~reference: the set point this sample's command flew to (rviz, the experiment recorder), only if someone listens.
  void publishReference(const ControlReference& r, const ros::Time& stamp) {
    if (reference_pub_.getNumSubscribers() == 0) return;
    auto m = boost::make_shared<geometry_msgs::PoseStamped>();
    m->header.stamp = stamp;
    m->header.frame_id = kWorldFrame;
    m->pose.position = toPoint(r.p_W);
    m->pose.orientation.w = r.q_WB.w();
    m->pose.orientation.x = r.q_WB.x();
    m->pose.orientation.y = r.q_WB.y();
    m->pose.orientation.z = r.q_WB.z();
    reference_pub_.publish(geometry_msgs::PoseStamped::ConstPtr(m));
  }

  // [s] The stamp of the fresh odometry sample before `stamp` in the ring (0 if none).
  double previousStamp(const ros::Time& stamp) const {
    const Sample* previous = odometry_.newestUpTo(stamp, /*strict=*/true);
    return previous == nullptr ? 0.0 : previous->stamp.toSec();
  }

  // thrust_fraction m g along the last known world z, no torque.
  void publishFailsafe(const ros::Time& stamp) {
    ++failsafe_commands_;
    Wrench w = Wrench::Zero();
    w.head<3>() = policy_->params().thrust_fraction * vehicle_.mass_kg * vehicle_.gravity_m_s2 *
                  (last_state_.q_WB.conjugate() * Vector3::UnitZ());
    publish(w, stamp);
  }

  void publish(const Wrench& wrench_B, const ros::Time& stamp) {
    auto out = boost::make_shared<geometry_msgs::WrenchStamped>();
    out->header.stamp = stamp;
    out->header.frame_id = kBodyFrame;
    out->wrench = toMsg(wrench_B);
    wrench_pub_.publish(out);
  }

  // Stale state estimate (odometry or estimate not fresh for failsafe.odometry_timeout_s: stopped, frozen or
  // lagging stamps, a dead estimator): a controller without state cannot hold a pose. While FailsafePolicy is
  // engaged, only the failsafe command goes out — thrust failsafe.thrust_fraction m g along the last known
  // world z, no torque, stamped after the last command — and diagnostics report ERROR, published at once on
  // engaging and latched for at least one report. A stale trajectory point is held: its pose, no feed-forward
  // (a multi-point trajectory does not go stale: Trajectory holds its last knot after its end).
  void onWatchdog(const ros::TimerEvent&) {
    bool changed = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!initialized_) return;
      const double now_s = ros::Time::now().toSec();
      if (point_reference_ && !trajectories_.active() && !reference_held_ && reference_watchdog_->stale(now_s)) {
        reference_.v_W.setZero();
        reference_.omega_W.setZero();
        reference_.a_W.setZero();
        reference_.alpha_W.setZero();
        reference_held_ = true;
        ++reference_timeouts_;
        changed = true;
        NODELET_WARN("impedance_controller: no trajectory point for %.2f s: holding its last pose",
                     reference_watchdog_->params().timeout_s);
      }
      const bool was_engaged = policy_->engaged();
      const bool odometry_stale = odometry_watchdog_->stale(now_s);
      const bool stale = odometry_stale || estimate_watchdog_->stale(now_s);
      double stamp_s = 0.0;
      const bool send = policy_->tick(now_s, stale, odometry_stale, &stamp_s);
      if (policy_->engaged() && !was_engaged) {
        changed = true;
        NODELET_ERROR("impedance_controller: no fresh %s for > %.2f s: failsafe descent",
                      odometry_stale ? "odometry" : "wrench estimate", odometry_watchdog_->params().timeout_s);
      }
      if (send) publishFailsafe(ros::Time(stamp_s));
    }
    if (changed) diagnostics_->force_update();  // outside mutex_: diagnose() takes it
  }

  // command/pose: a set point, held until replaced (its stamp is not checked: a latched pose is valid).
  // command/trajectory with one point: it must be fresh (InputWatchdog) and goes stale after reference_timeout_s.
  // Either replaces any Trajectory, followed or pending, at once.
  void setReference(MsgCheck check, const ControlReference& r, const ros::Time* trajectory_stamp) {
    if (check == MsgCheck::kOk && !withinEnvelope(controller_->envelope(), r)) check = MsgCheck::kInvalid;
    std::lock_guard<std::mutex> lock(mutex_);
    bool new_timeline = false;
    bool admitted = false;
    if (trajectory_stamp != nullptr)
      admitted = admit(*reference_watchdog_, check, *trajectory_stamp, &new_timeline);
    else if (check == MsgCheck::kFrame)
      reference_watchdog_->countFrame();
    else if (check == MsgCheck::kInvalid)
      reference_watchdog_->countInvalid();
    else
      admitted = true;
    if (!admitted) {
      NODELET_WARN_THROTTLE(1.0,
                            "impedance_controller: dropped a reference (%lu so far): outside the envelope, "
                            "not in %s, or a trajectory stamp repeated, old or off the clock; the previous one "
                            "is kept",
                            reference_watchdog_->refused(), kWorldFrame);
      return;
    }
    if (trajectory_stamp != nullptr) {
      reference_ = r;
      have_reference_ = true;
      point_reference_ = true;
    } else {  // a set point: flown to from the current reference's pose (at rest), from the next odometry sample
      if ((point_reference_ || trajectories_.active()) && have_reference_ && shaper_->initialized()) {
        const ControlReference from = referenceAt(last_odometry_s_);
        shaper_->reset(from.p_W, from.q_WB, last_odometry_s_);
      }
      point_reference_ = false;
      setpoint_p_W_ = r.p_W;
      setpoint_q_WB_ = r.q_WB;
      setpoint_pending_ = true;
    }
    trajectories_.stop();
    reference_held_ = false;
  }

  // command/trajectory with two or more points: a Trajectory, fresh (InputWatchdog on its header stamp), every
  // knot valid and inside the envelope; it replaces what is followed from its first knot's time on.
  void setTrajectory(MsgCheck check, Trajectory trajectory, const ros::Time& stamp, const std::string& problem) {
    std::lock_guard<std::mutex> lock(mutex_);
    bool new_timeline = false;
    if (!admit(*reference_watchdog_, check, stamp, &new_timeline)) {
      NODELET_WARN_THROTTLE(1.0,
                            "impedance_controller: dropped a trajectory (%lu references so far): %s; the previous "
                            "reference is kept",
                            reference_watchdog_->refused(),
                            check == MsgCheck::kInvalid ? problem.c_str()
                            : check == MsgCheck::kFrame ? "not in world"
                                                        : "its stamp repeated, old or off the clock");
      return;
    }
    trajectories_.offer(std::move(trajectory));
    reference_held_ = false;
  }

  void onPose(const geometry_msgs::PoseStamped::ConstPtr& msg) {
    if (!initialized_) return;
    ControlReference r;
    const bool converted = fromMsg(msg->pose, &r);
    setReference(msg->header.frame_id != kWorldFrame ? MsgCheck::kFrame
                 : converted                         ? MsgCheck::kOk
                                                     : MsgCheck::kInvalid,
                 r, nullptr);
  }

  void onTrajectory(const trajectory_msgs::MultiDOFJointTrajectory::ConstPtr& msg) {
    if (!initialized_) return;
    if (msg->points.size() >= 2) {  // checked and built here, outside mutex_ (it allocates)
      std::vector<TrajectoryKnot> knots;
      std::string problem;
      const MsgCheck check = msg->header.frame_id != kWorldFrame                             ? MsgCheck::kFrame
                             : knotsFromMsg(*msg, controller_->envelope(), &knots, &problem) ? MsgCheck::kOk
                                                                                             : MsgCheck::kInvalid;
      setTrajectory(check, check == MsgCheck::kOk ? Trajectory(std::move(knots)) : Trajectory(), msg->header.stamp,
                    problem);
      return;
    }
    ControlReference r;
    const bool converted = !msg->points.empty() && fromMsg(msg->points.front(), &r);
    setReference(msg->header.frame_id != kWorldFrame ? MsgCheck::kFrame
                 : converted                         ? MsgCheck::kOk
                                                     : MsgCheck::kInvalid,
                 r, &msg->header.stamp);
  }

  bool onSetPreset(SetPreset::Request& req, SetPreset::Response& res) {
    if (!initialized_) return false;
    ImpedanceControllerConfig config;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      try {
        controller_->setPreset(selectPreset(presets_, req.name, vehicle_.tool_pitch_rad));
        res.success = true;
        res.message = "preset " + req.name;
        config = toConfig();
      } catch (const std::exception& e) {
        res.success = false;
        res.message = std::string("refused, previous preset kept: ") + e.what();
        return true;
      }
    }
    // The reconfigure server must show the new multipliers, or its next update would restore the old ones.
    // Outside mutex_: the server's callback takes its own mutex first, then mutex_.
    reconfigure_->updateConfig(config);
    return true;
  }

  ImpedanceControllerConfig toConfig() const {
    ImpedanceControllerConfig c;
    const auto& p = controller_->params();
    const auto& m = controller_->preset().multipliers;
    c.stiffness_translational_n_m = p.stiffness_translational_n_m.x();
    c.damping_translational_n_s_m = p.damping_translational_n_s_m.x();
    c.stiffness_rotational_nm_rad = p.stiffness_rotational_nm_rad.x();
    c.damping_rotational_xy_nm_s_rad = p.damping_rotational_nm_s_rad.x();
    c.damping_rotational_z_nm_s_rad = p.damping_rotational_nm_s_rad.z();
    c.m_x = m[0], c.m_y = m[1], c.m_z = m[2], c.I_xx = m[3], c.I_yy = m[4], c.I_zz = m[5];
    c.frame = frameName(controller_->preset().frame);
    return c;
  }

  void onReconfigure(ImpedanceControllerConfig& c) {
    std::lock_guard<std::mutex> lock(mutex_);
    ImpedanceController::Params p = controller_->params();
    p.stiffness_translational_n_m.setConstant(c.stiffness_translational_n_m);
    p.damping_translational_n_s_m.setConstant(c.damping_translational_n_s_m);
    p.stiffness_rotational_nm_rad.setConstant(c.stiffness_rotational_nm_rad);
    p.damping_rotational_nm_s_rad =
        Vector3(c.damping_rotational_xy_nm_s_rad, c.damping_rotational_xy_nm_s_rad, c.damping_rotational_z_nm_s_rad);
    ImpedancePreset preset = controller_->preset();
    preset.multipliers << c.m_x, c.m_y, c.m_z, c.I_xx, c.I_yy, c.I_zz;
    try {
      if (c.frame != "body" && c.frame != "tool") throw std::invalid_argument("frame = '" + c.frame + "' (body|tool)");
      preset.frame = c.frame == "tool" ? ImpedancePreset::Frame::kTool : ImpedancePreset::Frame::kBody;
      ImpedanceController::Params(p).validate();
      preset.validate();
      controller_->setGains(p);
      controller_->setPreset(preset);
    } catch (const std::exception& e) {
      NODELET_ERROR("impedance_controller: reconfigure refused, previous values kept: %s", e.what());
      c = toConfig();  // the server echoes the values in force
    }
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (refused_) {  // the timer starts after onInit(): refused or initialized
      stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "refused its parameters: inert (see the FATAL log)");
      return;
    }
    // ERROR while engaged, and once after an episode shorter than the diagnostics period (latched).
    const unsigned long refused = odometry_watchdog_->refused() + estimate_watchdog_->refused() +
                                  reference_watchdog_->refused() + bias_watchdog_->refused();
    if (policy_->engaged() || policy_->engagements() != reported_engagements_)
      stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, policy_->engaged()
                                                                 ? "no fresh odometry + estimate: failsafe descent"
                                                                 : "failsafe descent since the last report (released)");
    else if (reference_held_)
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "trajectory stale: holding its last pose");
    else if (refused + refused_implausible_ > 0)
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN,
                   "dropped inputs: bad content, frame or stamp (see the counters)");
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "ok");
    stat.add("preset", controller_->preset().name);
    reportInput(*odometry_watchdog_, stat);
    reportInput(*estimate_watchdog_, stat);
    reportInput(*reference_watchdog_, stat);
    reportInput(*bias_watchdog_, stat);
    stat.add("biases_applied", biases_applied_);
    stat.add("bias_force_n", controller_->wrenchBias_B().head<3>().norm());
    stat.add("bias_torque_nm", controller_->wrenchBias_B().tail<3>().norm());
    stat.add("unmatched_estimate", unmatched_estimate_);
    stat.add("refused_implausible", refused_implausible_);
    stat.add("reference_timeouts", reference_timeouts_);
    stat.add("trajectory_ended", trajectory_ended_);
    stat.add("failsafe_commands", failsafe_commands_);
    stat.add("failsafe_engagements", policy_->engagements());
    stat.add("held_back", held_back_);
    stat.add("time_resets", time_resets_);
    reported_engagements_ = policy_->engagements();
  }

  std::atomic<bool> initialized_{false};  // set at the end of onInit(); read by callbacks on the worker threads
  bool refused_ = false;                  // parameters refused at load: inert
  VehicleModel vehicle_;
  ImpedancePresetMap presets_;
  std::unique_ptr<ImpedanceController> controller_;
  std::unique_ptr<diagnostic_updater::Updater> diagnostics_;
  std::unique_ptr<dynamic_reconfigure::Server<ImpedanceControllerConfig>> reconfigure_;
  boost::recursive_mutex reconfigure_mutex_;
  ros::Timer diagnostics_timer_, watchdog_;
  ros::Publisher wrench_pub_, reference_pub_;
  std::shared_ptr<ChainQueue> chain_;  // before the subscribers on it: they go first
  ros::Subscriber odometry_sub_, estimate_sub_, pose_sub_, trajectory_sub_, bias_sub_;
  ros::ServiceServer preset_srv_;
  OdometryRing odometry_;
  ControlState last_state_;
  ControlReference reference_;
  bool have_reference_ = false;
  std::unique_ptr<SetpointShaper> shaper_;  // set points (initial hold, command/pose) become smooth segments
  Vector3 setpoint_p_W_ = Vector3::Zero();
  Quaternion setpoint_q_WB_ = Quaternion::Identity();
  bool setpoint_pending_ = false;    // a set point waiting for the next odometry sample
  double last_odometry_s_ = 0.0;     // [s] stamp of the last admitted odometry sample
  bool point_reference_ = false;     // the reference is a one-point trajectory (it can go stale), not a set point
  bool reference_held_ = false;      // ... and went stale (or the timeline reset): held still
  TrajectoryFollower trajectories_;  // multi-point trajectories: override both while one is followed
  std::unique_ptr<InputWatchdog> odometry_watchdog_, estimate_watchdog_, reference_watchdog_, bias_watchdog_;
  struct PendingBias {
    ros::Time apply_from;
    Wrench bias_B;
  };
  std::optional<PendingBias> pending_bias_;  // a tare waiting for its first sample
  unsigned long biases_applied_ = 0;
  struct Pending {
    ros::Time stamp;
    Wrench tau_hat_B;
  };
  std::optional<Pending> pending_estimate_;  // an estimate that arrived before its odometry sample
  unsigned long released_engagements_ = 0;
  std::unique_ptr<FailsafePolicy> policy_;
  unsigned long reported_engagements_ = 0;  // engagements at the last diagnostics report
  std::mutex mutex_;
  unsigned long unmatched_estimate_ = 0, refused_implausible_ = 0, failsafe_commands_ = 0, held_back_ = 0,
                reference_timeouts_ = 0, time_resets_ = 0, trajectory_ended_ = 0;
};

}  // namespace omav_inspection

PLUGINLIB_EXPORT_CLASS(omav_inspection::ImpedanceControllerNodelet, nodelet::Nodelet)
