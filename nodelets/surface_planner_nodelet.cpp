// SPDX-License-Identifier: BSD-3-Clause
// Surface planner nodelet (Section IV-E): odometry, surface/estimate, wrench_estimate -> command/trajectory at
// 5 Hz with planner/status (the step at each update), contact_state at the estimate rate, planner/markers for
// rviz.
//
// Deterministic on the odometry clock: the planner runs on every ~update_every-th odometry sample t_k (50:
// 5 Hz at ~odometry_rate_hz 250 Hz; the grid is on the stamps, so a dropped sample delays one update by a sample
// and shifts none) and uses the newest surface estimate stamped <= t_k - ~estimate_lag_s, turned into world with
// the odometry pose at the estimate's stamp; the trajectory it sends starts at t_k + ~start_delay_s, where the
// previous one (still followed by the controller) says the reference is, so the replacement is continuous and
// arrives before it is needed. No wall-clock timer is in the chain. The mission (~mission_yaml, the steps of
// planning/mission.h) starts at the first update at or after ~mission_start_s; without one the planner only
// reports contact.
//
// NDT (Section VI-E): ndt/measurement readings are gated (planning/ndt_gate.h: at a measure step, in contact for
// ~ndt_min_contact_s) at the first update after their stamp; the first accepted one ends the measure step and goes
// out on ndt/points with where and how hard the tool pressed; the rest are dropped and counted.
#include <actionlib/server/action_server.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <geometry_msgs/WrenchStamped.h>
#include <nav_msgs/Odometry.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <std_msgs/Header.h>
#include <trajectory_msgs/MultiDOFJointTrajectory.h>
#include <visualization_msgs/MarkerArray.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "chain_queue.h"
#include "diagnostics_timer.h"
#include "ndt_readings.h"
#include "omav_inspection/ContactState.h"
#include "omav_inspection/MissionAction.h"
#include "omav_inspection/PlannerStatus.h"
#include "omav_inspection/SurfaceEstimate.h"
#include "omav_inspection/WrenchBias.h"
#include "omav_inspection/allocation/force_envelope.h"
#include "omav_inspection/common/yaml_reader.h"
#include "omav_inspection/control/impedance_controller.h"
#include "omav_inspection/control/impedance_presets.h"
#include "omav_inspection/planning/contact_state.h"
#include "omav_inspection/planning/mission.h"
#include "omav_inspection/planning/surface_planner.h"
#include "param_loader.h"
#include "reference_conversions.h"
#include "ros_conversions.h"
#include "stamped_ring.h"

namespace omav_inspection {
namespace {

struct Pose {
  Vector3 p_W = Vector3::Zero();
  Quaternion q_WB = Quaternion::Identity();
};

// The trajectory as command/trajectory carries it: stamp = its first knot, each point's time_from_start.
trajectory_msgs::MultiDOFJointTrajectory::Ptr toMsg(const Trajectory& t) {
  auto m = boost::make_shared<trajectory_msgs::MultiDOFJointTrajectory>();
  const ros::Time start(t.start_s());
  m->header.stamp = start;
  m->header.frame_id = kWorldFrame;
  m->joint_names = {kBodyFrame};
  m->points.resize(t.knots().size());
  for (std::size_t k = 0; k < t.knots().size(); ++k) {
    const ControlReference& r = t.knots()[k].state;
    auto& pt = m->points[k];
    pt.time_from_start = ros::Time(t.knots()[k].t_s) - start;
    pt.transforms.resize(1);
    pt.transforms[0].translation.x = r.p_W.x(), pt.transforms[0].translation.y = r.p_W.y();
    pt.transforms[0].translation.z = r.p_W.z();
    pt.transforms[0].rotation.w = r.q_WB.w(), pt.transforms[0].rotation.x = r.q_WB.x();
    pt.transforms[0].rotation.y = r.q_WB.y(), pt.transforms[0].rotation.z = r.q_WB.z();
    pt.velocities.resize(1);
    pt.velocities[0].linear.x = r.v_W.x(), pt.velocities[0].linear.y = r.v_W.y(), pt.velocities[0].linear.z = r.v_W.z();
    pt.velocities[0].angular.x = r.omega_W.x(), pt.velocities[0].angular.y = r.omega_W.y();
    pt.velocities[0].angular.z = r.omega_W.z();
    pt.accelerations.resize(1);
    pt.accelerations[0].linear.x = r.a_W.x(), pt.accelerations[0].linear.y = r.a_W.y();
    pt.accelerations[0].linear.z = r.a_W.z();
    pt.accelerations[0].angular.x = r.alpha_W.x(), pt.accelerations[0].angular.y = r.alpha_W.y();
    pt.accelerations[0].angular.z = r.alpha_W.z();
  }
  return m;
}

}  // namespace

class SurfacePlannerNodelet : public nodelet::Nodelet {
 public:
  // Its subscriptions first (chain_queue.h, "Lifetime"): those on a chain queue run on that queue's thread or the
  // plant's, which the nodelet framework does not stop; shutdown() waits for a callback that is running.
  ~SurfacePlannerNodelet() override {
    odometry_sub_.shutdown();
    estimate_sub_.shutdown();
    wrench_sub_.shutdown();
    ndt_sub_.shutdown();
  }

 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    pnh.setParam("wired", false);
    diagnostics_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());
    diagnostics_->setHardwareID("surface_planner");
    diagnostics_->add("surface_planner", this, &SurfacePlannerNodelet::diagnose);
    try {
      // ~vehicle_config, ~arm_pitch_deg (optional), ~controller_config (`surface_planner`, `contact`),
      // ~mission_yaml (optional, a YAML list of steps), ~mission_start_s [s], ~update_every [samples],
      // ~odometry_rate_hz [Hz], ~start_delay_s [s], ~estimate_lag_s [s], ~presets_config and ~preset (optional: the
      // impedance law along z_t for force requests and the expected push), ~ndt_min_contact_s [s]
      ParamLoader params(pnh);
      const std::string config = params.required<std::string>("controller_config", "path to controller.yaml");
      vehicle_ = loadVehicle(params);
      const std::string mission_yaml = params.optional<std::string>("mission_yaml", "");
      mission_start_s_ = params.optional("mission_start_s", 0.0);
      update_every_ = params.optional("update_every", 50);
      odometry_rate_hz_ = params.optional("odometry_rate_hz", 250.0);
      start_delay_s_ = params.optional("start_delay_s", 0.1);
      estimate_lag_s_ = params.optional("estimate_lag_s", 0.05);
      const std::string presets_config = params.optional<std::string>("presets_config", "");
      const std::string preset = params.optional<std::string>("preset", "");
      NdtGate::Params gate;  // ~ndt_min_contact_s: 2 s, the estimate's step response has settled (see NdtGate)
      gate.min_contact_s = params.optional("ndt_min_contact_s", gate.min_contact_s);
      params.throwIfProblems();
      gate.validate();
      gate_params_ = gate;
      if (!(std::isfinite(odometry_rate_hz_) && odometry_rate_hz_ >= 10.0 && odometry_rate_hz_ <= 10000.0))
        throw std::invalid_argument(pnh.resolveName("odometry_rate_hz") + " = " + std::to_string(odometry_rate_hz_) +
                                    " must be in [10, 10000] Hz");
      if (!(update_every_ >= 1 && update_every_ <= 1000))
        throw std::invalid_argument(pnh.resolveName("update_every") + " = " + std::to_string(update_every_) +
                                    " must be in [1, 1000] odometry samples");
      for (const auto& [name, value] : {std::pair<const char*, double>{"start_delay_s", start_delay_s_},
                                        {"estimate_lag_s", estimate_lag_s_},
                                        {"mission_start_s", mission_start_s_}})
        if (!(std::isfinite(value) && value >= 0.0 && (value <= 0.5 || std::string(name) == "mission_start_s")))
          throw std::invalid_argument(pnh.resolveName(name) + " = " + std::to_string(value) +
                                      " must be finite, >= 0 (and <= 0.5 s for the delays)");
      const YAML::Node config_yaml = loadYamlFile(config, "controller config");
      const SurfacePlannerParams planner_params = surfacePlannerParamsFromYaml(config_yaml, config);
      if (start_delay_s_ >= planner_params.horizon_s)
        throw std::invalid_argument(pnh.resolveName("start_delay_s") + " must be < surface_planner.horizon_s");
      contact_ = std::make_unique<ContactDetector>(contactDetectorParamsFromYaml(config_yaml, config));
      gains_ = impedanceControllerParamsFromYaml(config_yaml, config);  // a tare it would refuse is not sent
      if (!preset.empty() && presets_config.empty())
        throw std::invalid_argument(pnh.resolveName("preset") + " = " + preset + " needs ~presets_config");
      if (!preset.empty())
        law_ = contactLaw(selectPreset(loadImpedancePresets(presets_config), preset, vehicle_.tool_pitch_rad));
      planner_ = std::make_unique<SurfacePlanner>(vehicle_, planner_params, law_);
      if (!mission_yaml.empty()) {
        mission_ = missionFromYaml(YAML::Load(mission_yaml), pnh.resolveName("mission_yaml"));
        // the steps' bounds are the planner's: checked now, not at the first update
        SurfacePlanner check(vehicle_, planner_params, law_);
        check.setMission(mission_, ControlReference(), 0.0);
      }
    } catch (const std::exception& e) {
      NODELET_FATAL("surface_planner: refusing to start: %s", e.what());
      refused_ = true;
      diagnostics_timer_ = createDiagnosticsTimer(nh, pnh, diagnostics_.get());  // reports the refusal
      return;
    }
    trajectory_pub_ = nh.advertise<trajectory_msgs::MultiDOFJointTrajectory>("command/trajectory", 10);
    contact_pub_ = nh.advertise<omav_inspection::ContactState>("contact_state", 100);
    status_pub_ = nh.advertise<omav_inspection::PlannerStatus>("planner/status", 10);
    bias_pub_ = nh.advertise<omav_inspection::WrenchBias>("command/wrench_bias", 2);
    markers_pub_ = nh.advertise<visualization_msgs::MarkerArray>("planner/markers", 2);
    progress_pub_ = nh.advertise<std_msgs::Header>("planner/progress", 10);
    ndt_ = std::make_unique<NdtReadings>(nh, gate_params_);
    initialized_ = true;
    beside_ = ChainQueue::acquire(ChainQueue::kBeside);  // the per-sample inputs (chain_queue.h)
    ros::NodeHandle beside_nh = beside_->handle(nh);
    estimate_sub_ = beside_nh.subscribe("surface/estimate", 10, &SurfacePlannerNodelet::onEstimate, this);
    ndt_sub_ = nh.subscribe("ndt/measurement", 20, &SurfacePlannerNodelet::onNdt, this);
    wrench_sub_ = beside_nh.subscribe("wrench_estimate", 10, &SurfacePlannerNodelet::onWrench, this,
                                      ros::TransportHints().tcpNoDelay());
    odometry_sub_ = beside_nh.subscribe("odometry", 10, &SurfacePlannerNodelet::onOdometry, this,
                                        ros::TransportHints().tcpNoDelay());
    // ~mission (omav_inspection/Mission action): an operator's mission at run time, taken at the next update
    action_ = std::make_unique<MissionServer>(pnh, "mission", false);
    action_->registerGoalCallback([this](MissionServer::GoalHandle g) { onGoal(g); });
    action_->registerCancelCallback([this](MissionServer::GoalHandle g) { onCancel(g); });
    action_->start();
    markWired(pnh);
    NODELET_INFO(
        "surface_planner: %zu mission steps from t = %.2f s, every %d odometry samples; contact law %.2f N/m"
        " along z_t, %.1f N push at most",
        mission_.size(), mission_start_s_, update_every_, law_.push_n_per_m,
        planner_->params().max_push_fraction * law_.max_push_n);
    // Only now: the manager's worker threads run this timer while onInit() still builds what diagnose() reads.
    diagnostics_timer_ = createDiagnosticsTimer(nh, pnh, diagnostics_.get());
  }

  // The impedance law along z_t (control/impedance_presets.h, from the preset's and the gains' numbers) and the
  // largest force along z_t the allocation adds to the weight at the level attitude.
  ContactLaw contactLaw(const ImpedancePreset& preset) const {
    ContactLaw law;
    law.push_n_per_m = lawPushPerMetreAlongZt(preset, gains_.stiffness_translational_n_m, vehicle_.R_BT());
    law.max_push_n = maxForceAlong(vehicle_, vehicle_.R_BT().col(2), Vector3::UnitZ());
    return law;
  }

  // Kept until the first update after its stamp, when the gate decides (lockstep: all contact states up to it are in).
  void onNdt(const NdtMeasurement::ConstPtr& msg) {
    if (!initialized_) return;
    std::lock_guard<std::mutex> lock(mutex_);
    ndt_->take(*msg, ros::Time::now());
  }

  void onEstimate(const SurfaceEstimate::ConstPtr& msg) {
    if (!initialized_) return;
    std::lock_guard<std::mutex> lock(mutex_);
    if (msg->header.frame_id != kToolFrame) {
      ++estimates_frame_;
      return;
    }
    estimates_.push(msg->header.stamp, *msg);
    // the NDT gate's second witness: the surface beyond the tip sphere along z_t
    ndt_->surface(msg->header.stamp.toSec(), msg->valid, msg->distance - vehicle_.tool_tip_radius_m);
  }

  void onWrench(const geometry_msgs::WrenchStamped::ConstPtr& msg) {
    if (!initialized_) return;
    Wrench w;
    if (checkedFromMsg(*msg, kBodyFrame, &w) != MsgCheck::kOk) {
      std::lock_guard<std::mutex> lock(mutex_);
      ++wrench_invalid_;
      return;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    // an estimate from the future would stall the contact history (and the freshness check) until then
    if (msg->header.stamp.toSec() > ros::Time::now().toSec() + kWrenchMaxFuture_s) {
      ++wrench_future_;
      return;
    }
    if (!have_wrench_ || msg->header.stamp > last_wrench_) last_wrench_ = msg->header.stamp;
    have_wrench_ = true;
    wrenches_.emplace_back(msg->header.stamp, w);  // for a tare: the last kTareHistory_s
    // (in seconds: a ros::Time before 0 would throw)
    while (!wrenches_.empty() && wrenches_.front().first.toSec() < msg->header.stamp.toSec() - kTareHistory_s)
      wrenches_.pop_front();
    const bool was = contact_->inContact();
    // After a tare only the rest is external: the detector sees what the controller treats as contact.
    const bool tared = have_bias_ && msg->header.stamp >= bias_from_;
    contact_->update(tared ? Wrench(w - bias_B_) : w, vehicle_.R_BT().col(2));
    auto out = boost::make_shared<omav_inspection::ContactState>();
    out->header = msg->header;
    out->header.frame_id = kToolFrame;
    out->in_contact = contact_->inContact();
    out->push_force = contact_->pushForce_n();
    out->entries = static_cast<std::uint32_t>(contact_->entries());
    out->exits = static_cast<std::uint32_t>(contact_->exits());
    contact_pub_.publish(out);
    ndt_->contact(msg->header.stamp.toSec(), contact_->inContact(), contact_->pushForce_n());
    if (was != contact_->inContact())
      NODELET_INFO("surface_planner: %s contact (push %.2f N along z_t)", was ? "out of" : "in",
                   contact_->pushForce_n());
  }

  using MissionServer = actionlib::ActionServer<omav_inspection::MissionAction>;

  static omav_inspection::MissionResult result(const std::string& final_step, unsigned steps,
                                               const std::string& message) {
    omav_inspection::MissionResult r;
    r.final_step = final_step;
    r.steps_completed = steps;
    r.message = message;
    return r;
  }

  // A goal is checked at once (the loader's and the planner's bounds, like ~mission_yaml at load) and refused
  // naming the step and field, or while another mission runs (cancel it first: a mission is never replaced in
  // flight); an accepted one starts at the next update from where the reference is.
  void onGoal(MissionServer::GoalHandle goal) {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<MissionStep> steps;
    try {
      if (!initialized_) throw std::runtime_error("the planner refused its parameters: inert");
      if (goal_ || have_pending_ || (mission_started_ && planner_->active()))
        throw std::runtime_error("a mission is running: cancel it first");
      steps = missionFromYaml(YAML::Load(goal.getGoal()->mission_yaml), "goal mission_yaml");
      if (steps.empty()) throw std::invalid_argument("goal mission_yaml has no steps");
      SurfacePlanner check(vehicle_, planner_->params(), law_);
      check.setMission(steps, ControlReference(), 0.0);
    } catch (const std::exception& e) {
      ++goals_refused_;
      NODELET_WARN("surface_planner: mission goal refused: %s", e.what());
      goal.setRejected(result("refused", 0, e.what()), e.what());
      return;
    }
    goal.setAccepted();
    goal_ = std::make_unique<MissionServer::GoalHandle>(goal);
    pending_ = steps;
    have_pending_ = true;
    ++goals_accepted_;
  }
  void onCancel(MissionServer::GoalHandle goal) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (goal_ && *goal_ == goal) cancel_pending_ = true;
  }

  // At an update: a pending goal's mission starts, a cancel ends it (the planner holds the reference), the
  // running goal gets its feedback and, once the mission is over, its result.
  void serveGoal(double t_k, double t_plan) {
    if (have_pending_) {  // before any mission, onOdometry starts it from where the vehicle is, at rest
      mission_ = pending_;
      if (mission_started_) planner_->setMission(mission_, planner_->reference(t_plan), t_plan);
      have_pending_ = false;
      NODELET_INFO("surface_planner: goal mission of %zu steps at t = %.3f s", mission_.size(), t_k);
    }
    if (cancel_pending_ && goal_) {
      const unsigned done = static_cast<unsigned>(planner_->stepIndex());
      planner_->setMission({}, planner_->reference(t_plan), t_plan);
      goal_->setCanceled(result("preempted", done, "cancelled at t = " + std::to_string(t_k) + " s: holding"));
      goal_.reset();
      NODELET_INFO("surface_planner: goal mission cancelled at t = %.3f s: holding", t_k);
    }
    cancel_pending_ = false;
  }
  void reportGoal() {
    if (!goal_) return;
    omav_inspection::MissionFeedback feedback;
    feedback.step = planner_->stepName();
    feedback.step_index = static_cast<std::uint32_t>(planner_->stepIndex());
    feedback.last_event = planner_->lastEvent();
    goal_->publishFeedback(feedback);
    if (planner_->active()) return;
    const unsigned done = static_cast<unsigned>(planner_->stepIndex());
    if (planner_->aborted())
      goal_->setAborted(result("aborted", done, planner_->lastEvent()), planner_->lastEvent());
    else
      goal_->setSucceeded(result("done", done, planner_->lastEvent()));
    goal_.reset();
  }

  void onOdometry(const nav_msgs::Odometry::ConstPtr& msg) {
    if (!initialized_) return;
    OdometryState s;
    if (checkedFromMsg(*msg, &s) != MsgCheck::kOk) {
      std::lock_guard<std::mutex> lock(mutex_);
      ++odometry_invalid_;
      return;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (have_odometry_ && msg->header.stamp <= last_odometry_) {
      // the clock went back: start over (in seconds: a ros::Time before 0 would throw)
      if (msg->header.stamp.toSec() < last_odometry_.toSec() - 1.0) {
        ++time_resets_;
        have_grid_ = false;
        have_wrench_ = false;
        have_bias_ = false;  // the controller drops its tare on a new timeline too
        wrenches_.clear();
        poses_.clear();
        estimates_.clear();
        ndt_->reset();
        mission_started_ = false;
      } else {
        ++odometry_old_;
        return;
      }
    }
    have_odometry_ = true;
    last_odometry_ = msg->header.stamp;
    // planner/progress: this sample is done, whatever it sent (the lockstep plant waits for it; nothing else needs it)
    const ProgressOnExit progress(progress_pub_, msg->header.stamp);
    poses_.push(msg->header.stamp, Pose{s.p_W, s.q_WB});
    if (!onUpdateGrid(msg->header.stamp.toSec())) return;
    const double t_k = msg->header.stamp.toSec();
    if (t_k < mission_start_s_) return;
    const double t_plan = t_k + start_delay_s_;
    serveGoal(t_k, t_plan);
    if (mission_.empty()) return;  // no mission yet: nothing sent, the controller keeps its reference
    if (!mission_started_) {       // from where the vehicle is, at rest
      ControlReference start;
      start.p_W = s.p_W;
      start.q_WB = s.q_WB;
      planner_->setMission(mission_, start, t_plan);
      mission_started_ = true;
      NODELET_INFO("surface_planner: mission started at t = %.3f s: %s", t_k, planner_->stepName().c_str());
    }
    const std::string step_before = planner_->stepName();
    // Contact is what the newest wrench estimate says, only while it is fresh: a wrench estimator that stopped
    // leaves the detector latched in its last state, and a latched contact would hold and retreat for nothing
    // (or press on): stale is out of contact, counted.
    const bool wrench_fresh = have_wrench_ && (msg->header.stamp - last_wrench_).toSec() <= kWrenchMaxAge_s &&
                              last_wrench_ <= msg->header.stamp;
    if (contact_->inContact() && !wrench_fresh) ++wrench_stale_;
    const SurfaceObservation seen = observation(msg->header.stamp);
    if (seen.valid) last_normal_W_ = seen.normal_W;
    const ros::Time decided_upto(std::max(0.0, t_k - estimate_lag_s_));  // their surface estimates are in
    ndt_->decide(
        decided_upto, *planner_, [this](const ros::Time& t) { return tipAt(t); }, last_normal_W_);
    const Trajectory& trajectory = planner_->update(t_plan, seen, contact_->inContact() && wrench_fresh);
    ndt_->afterUpdate(t_k, planner_->measurePoint() > 0);
    ++updates_;
    if (planner_->stepName() != step_before || planner_->lastEvent() != last_event_) {
      NODELET_INFO("surface_planner: t = %.2f s: %s", t_k, planner_->lastEvent().c_str());
      last_event_ = planner_->lastEvent();
    }
    trajectory_pub_.publish(toMsg(trajectory));
    if (planner_->tareRequest()) tare(*planner_->tareRequest(), msg->header.stamp, ros::Time(t_plan));
    reportGoal();
    omav_inspection::PlannerStatus status;
    status.header.stamp = msg->header.stamp;
    status.header.frame_id = kWorldFrame;
    status.step = planner_->stepName();
    status.step_index = static_cast<std::uint32_t>(planner_->stepIndex());
    status.aborted = planner_->aborted();
    status.last_event = planner_->lastEvent();
    status.expected_force_n = planner_->expectedForce_n(planner_->stepIndex());
    status_pub_.publish(status);
    if (markers_pub_.getNumSubscribers() > 0) markers_pub_.publish(markers(trajectory, msg->header.stamp));
  }

  // The planner's tare: the mean wrench estimate over its window (planner time, the odometry stamps shifted by
  // start_delay_s), of estimates stamped before t_k only — all of them are in, whatever the threads did, so a
  // lockstep run stays bit-identical. Sent to the controller from t_plan on; the detector uses it from then too.
  // A mean beyond the controller's bounds is not a model error (something touches already): not sent, counted.
  void tare(const SurfacePlanner::TareWindow& window, const ros::Time& t_k, const ros::Time& t_plan) {
    const ros::Time from(std::max(0.0, window.from_s - start_delay_s_));
    Wrench sum = Wrench::Zero();
    int n = 0;
    for (const auto& [stamp, w] : wrenches_)
      if (stamp >= from && stamp < t_k) sum += w, ++n;
    const Wrench b = n > 0 ? Wrench(sum / n) : Wrench::Zero();
    if (n < 10 || !gains_.biasWithinBounds(b)) {
      ++tares_refused_;
      NODELET_WARN(
          "surface_planner: t = %.2f s: tare refused: %d estimates, |f| = %.2f N, |tau| = %.2f N m "
          "(bounds %.1f N, %.1f N m): going in without it",
          t_k.toSec(), n, b.head<3>().norm(), b.tail<3>().norm(), gains_.max_bias_force_n, gains_.max_bias_torque_nm);
      return;
    }
    omav_inspection::WrenchBias out;
    out.header.stamp = t_k;
    out.header.frame_id = kBodyFrame;
    out.apply_from = t_plan;
    out.bias = toMsg(b);
    bias_pub_.publish(out);
    bias_B_ = b;
    bias_from_ = t_plan;
    have_bias_ = true;
    ++tares_;
    NODELET_INFO(
        "surface_planner: t = %.2f s: tare of %d estimates: (%.2f, %.2f, %.2f) N, (%.2f, %.2f, %.2f) N m, "
        "cancelled from t = %.2f s",
        t_k.toSec(), n, b[0], b[1], b[2], b[3], b[4], b[5], t_plan.toSec());
  }

  // Publishes planner/progress, stamped like the odometry sample, when onOdometry() leaves: after the trajectory,
  // tare and status of an update, and after a sample that was not one. Only while someone listens.
  class ProgressOnExit {
   public:
    ProgressOnExit(const ros::Publisher& pub, const ros::Time& stamp) : pub_(pub), stamp_(stamp) {}
    ~ProgressOnExit() {
      if (pub_.getNumSubscribers() == 0) return;
      auto h = boost::make_shared<std_msgs::Header>();
      h->stamp = stamp_;
      pub_.publish(std_msgs::Header::ConstPtr(h));
    }
    ProgressOnExit(const ProgressOnExit&) = delete;
    ProgressOnExit& operator=(const ProgressOnExit&) = delete;

   private:
    const ros::Publisher& pub_;
    ros::Time stamp_;
  };

  // The 5 Hz grid on the stamps: every update_every-th odometry period from the first sample (of the timeline). A
  // sample dropped at a grid time (an input queue overrun on a loaded machine) delays that update to the next
  // sample and never shifts the later ones, as counting received samples did.
  bool onUpdateGrid(double t_s) {
    const double period_s = update_every_ / odometry_rate_hz_;
    if (!have_grid_) grid_origin_s_ = t_s, next_update_ = 0, have_grid_ = true;
    const double due_s = grid_origin_s_ + static_cast<double>(next_update_) * period_s;
    if (t_s < due_s - 0.25 / odometry_rate_hz_) return false;  // a quarter period: the stamps' rounding
    next_update_ = static_cast<long>(std::floor((t_s - grid_origin_s_) / period_s + 0.25 / update_every_)) + 1;
    return true;
  }

  // Where the tip sphere touched at `stamp` (its centre + its radius along z_t), from the odometry pose of that
  // stamp (within one sample).
  std::optional<Vector3> tipAt(const ros::Time& stamp) const {
    const auto* pose = poses_.newestUpTo(stamp, /*strict=*/false);
    if (pose == nullptr || (stamp - pose->stamp).toSec() > 0.005) return std::nullopt;
    const Vector3 z_W = pose->value.q_WB * vehicle_.R_BT().col(2);
    return Vector3(pose->value.p_W + pose->value.q_WB * vehicle_.toolTip_B() + vehicle_.tool_tip_radius_m * z_W);
  }

  // The newest estimate stamped <= t_k - estimate_lag_s, in world with the odometry pose at its stamp.
  SurfaceObservation observation(const ros::Time& t_k) {
    SurfaceObservation o;
    const ros::Time upto(std::max(0.0, t_k.toSec() - estimate_lag_s_));  // not before 0: that would throw
    const auto* e = estimates_.newestUpTo(upto, /*strict=*/false);
    if (e == nullptr) return o;
    const auto* pose = poses_.newestUpTo(e->stamp, /*strict=*/false);
    if (pose == nullptr || (e->stamp - pose->stamp).toSec() > 0.02) {
      ++estimate_unposed_;
      return o;
    }
    const SurfaceEstimate& m = e->value;
    const Matrix3 R_WT = pose->value.q_WB.toRotationMatrix() * vehicle_.R_BT();
    const Vector3 tip_W = pose->value.p_W + pose->value.q_WB * vehicle_.toolTip_B();
    o.t_s = e->stamp.toSec();
    o.valid = m.valid;
    o.point_W = tip_W + R_WT * Vector3(m.contact_point.x, m.contact_point.y, m.contact_point.z);
    o.normal_W = R_WT * Vector3(m.normal.x, m.normal.y, m.normal.z);
    if (!(o.point_W.allFinite() && o.normal_W.allFinite() && std::abs(o.normal_W.norm() - 1.0) < 1e-3)) o.valid = false;
    ++(o.valid ? estimates_used_valid_ : estimates_used_invalid_);
    return o;
  }

  // The planned tool-tip path (world), and the contact state and the mission's step as text beside the tool tip.
  visualization_msgs::MarkerArray::Ptr markers(const Trajectory& t, const ros::Time& stamp) const {
    auto array = boost::make_shared<visualization_msgs::MarkerArray>();
    visualization_msgs::Marker m;
    m.header.stamp = stamp;
    m.header.frame_id = kWorldFrame;
    m.ns = "planner";
    m.id = 0;
    m.type = visualization_msgs::Marker::LINE_STRIP;
    m.pose.orientation.w = 1.0;
    m.scale.x = 0.02;  // [m] line width
    m.color.a = 1.0, m.color.r = 0.2f, m.color.g = 0.6f, m.color.b = 1.0f;
    m.lifetime = ros::Duration(0.5);
    for (const auto& k : t.knots()) m.points.push_back(toPoint(planner_->tipOf(k.state)));
    array->markers.push_back(m);
    // the text: the line's stamp, orientation and lifetime; orange in contact, white free
    visualization_msgs::Marker text = m;
    text.points.clear();
    text.header.frame_id = kToolFrame;
    text.ns = "contact_state";
    text.id = 1;
    text.type = visualization_msgs::Marker::TEXT_VIEW_FACING;
    text.pose.position.x = -0.15;  // [m] beside the tip, off the surface
    text.scale.x = 0.0;
    text.scale.z = 0.06;  // [m] letter height
    const bool touching = contact_->inContact();
    text.color.a = 1.0, text.color.r = 1.0f, text.color.g = touching ? 0.45f : 1.0f,
    text.color.b = touching ? 0.0f : 1.0f;
    char label[96];
    std::snprintf(label, sizeof(label), "%s %.1f N | %s", touching ? "CONTACT" : "free", contact_->pushForce_n(),
                  mission_.empty() ? "no mission" : planner_->stepName().c_str());
    text.text = label;
    array->markers.push_back(text);
    return array;
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (refused_) {
      stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "refused its parameters: inert (see the FATAL log)");
      return;
    }
    // none: no mission given; waiting: before ~mission_start_s; then the planner's step, done or aborted
    const std::string step = mission_.empty() ? "none" : !mission_started_ ? "waiting" : planner_->stepName();
    if (planner_->aborted())
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "mission aborted: " + planner_->lastEvent());
    else if (mission_.empty())
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "no mission: contact only");
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "step " + step);
    stat.add("step", step);
    stat.add("step_index", planner_->stepIndex());
    stat.add("updates", updates_);
    for (int r = 0; r < static_cast<int>(SurfacePlanner::Refusal::kCount); ++r) {
      const auto refusal = static_cast<SurfacePlanner::Refusal>(r);
      stat.add(SurfacePlanner::refusalName(refusal), planner_->refusals(refusal));
    }
    stat.add("in_contact", contact_->inContact());
    stat.add("contact_entries", contact_->entries());
    stat.add("contact_exits", contact_->exits());
    stat.add("push_force_n", contact_->pushForce_n());
    stat.add("estimates_used_valid", estimates_used_valid_);
    stat.add("estimates_used_invalid", estimates_used_invalid_);
    stat.add("estimates_frame", estimates_frame_);
    stat.add("estimates_unposed", estimate_unposed_);
    stat.add("odometry_invalid", odometry_invalid_);
    stat.add("odometry_old", odometry_old_);
    stat.add("wrench_invalid", wrench_invalid_);
    stat.add("wrench_stale", wrench_stale_);
    stat.add("wrench_future", wrench_future_);
    stat.add("tares", tares_);
    stat.add("tares_refused", tares_refused_);
    stat.add("bias_force_n", have_bias_ ? bias_B_.head<3>().norm() : 0.0);
    stat.add("time_resets", time_resets_);
    stat.add("goals_accepted", goals_accepted_);
    stat.add("goals_refused", goals_refused_);
    stat.add("goal_running", goal_ != nullptr);
    stat.add("contact_law_n_per_m", law_.push_n_per_m);
    stat.add("max_push_n", law_.max_push_n);
    ndt_->diagnose(stat);
    stat.add("last_event", planner_->lastEvent());
  }

  // set at the end of onInit(); read by callbacks on the worker threads
  std::atomic<bool> initialized_{false};
  bool refused_ = false;
  VehicleModel vehicle_;
  std::unique_ptr<SurfacePlanner> planner_;
  std::unique_ptr<ContactDetector> contact_;
  ContactLaw law_;
  NdtGate::Params gate_params_;
  std::unique_ptr<NdtReadings> ndt_;
  Vector3 last_normal_W_ = Vector3::Zero();  // the newest valid surface normal seen, world
  std::vector<MissionStep> mission_;
  std::unique_ptr<MissionServer> action_;
  std::unique_ptr<MissionServer::GoalHandle> goal_;  // the running goal, if any
  std::vector<MissionStep> pending_;                 // an accepted goal's steps, started at the next update
  bool have_pending_ = false, cancel_pending_ = false;
  unsigned long goals_accepted_ = 0, goals_refused_ = 0, wrench_stale_ = 0;
  bool have_wrench_ = false;
  ros::Time last_wrench_;
  static constexpr double kTareHistory_s = 10.0;       // [s] wrench estimates kept for a tare (>= tare_s)
  std::deque<std::pair<ros::Time, Wrench>> wrenches_;  // stamp, estimate in base_link
  ImpedanceController::Params gains_;                  // the controller's, for its bias bounds (controller_config)
  bool have_bias_ = false;
  Wrench bias_B_ = Wrench::Zero();
  ros::Time bias_from_;
  unsigned long tares_ = 0, tares_refused_ = 0;
  // [s] a wrench estimate older than this at an update says nothing about contact (the failsafe's odometry
  // timeout: 25 estimates at 250 Hz)
  static constexpr double kWrenchMaxAge_s = 0.1;
  static constexpr double kWrenchMaxFuture_s = 0.25;  // [s] the InputWatchdog's future tolerance
  unsigned long wrench_future_ = 0;
  double mission_start_s_ = 0.0, start_delay_s_ = 0.1, estimate_lag_s_ = 0.05;
  int update_every_ = 50;
  double odometry_rate_hz_ = 250.0;  // [Hz] nominal: the update grid's sample period
  bool have_grid_ = false;
  double grid_origin_s_ = 0.0;  // [s] the timeline's first odometry stamp
  long next_update_ = 0;        // the grid index of the next update
  bool mission_started_ = false, have_odometry_ = false;
  ros::Time last_odometry_;
  unsigned long updates_ = 0;
  StampedRing<Pose, 128> poses_;  // 0.5 s at 250 Hz: an estimate is at most estimate_lag_s + a frame old
  StampedRing<SurfaceEstimate, 16> estimates_;
  std::string last_event_;
  unsigned long estimates_used_valid_ = 0, estimates_used_invalid_ = 0, estimates_frame_ = 0, estimate_unposed_ = 0;
  unsigned long odometry_invalid_ = 0, odometry_old_ = 0, wrench_invalid_ = 0, time_resets_ = 0;
  std::unique_ptr<diagnostic_updater::Updater> diagnostics_;
  ros::Timer diagnostics_timer_;
  ros::Publisher trajectory_pub_, status_pub_, contact_pub_, markers_pub_, bias_pub_, progress_pub_;
  std::shared_ptr<ChainQueue> beside_;  // before the subscribers on it: they go first
  ros::Subscriber odometry_sub_, estimate_sub_, wrench_sub_, ndt_sub_;
  std::mutex mutex_;
};

}  // namespace omav_inspection

PLUGINLIB_EXPORT_CLASS(omav_inspection::SurfacePlannerNodelet, nodelet::Nodelet)
