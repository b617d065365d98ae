// SPDX-License-Identifier: BSD-3-Clause
// Selective impedance controller nodelet: odometry k + wrench_estimate k + reference -> command/wrench k.
// Failsafe: without fresh odometry + estimate it commands a slow level descent (see onWatchdog).
#include <diagnostic_updater/diagnostic_updater.h>
#include <dynamic_reconfigure/server.h>
#include <geometry_msgs/PoseStamped.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <trajectory_msgs/MultiDOFJointTrajectory.h>

#include <array>
#include <memory>
#include <mutex>
#include <vector>

#include "omav_inspection/ImpedanceControllerConfig.h"
#include "omav_inspection/SetPreset.h"
#include "omav_inspection/common/envelope.h"
#include "omav_inspection/common/failsafe.h"
#include "omav_inspection/common/yaml_reader.h"
#include "omav_inspection/control/impedance_controller.h"
#include "omav_inspection/control/impedance_presets.h"
#include "param_loader.h"
#include "reference_conversions.h"
#include "ros_conversions.h"

namespace omav_inspection {

class ImpedanceControllerNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    diagnostics_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());
    diagnostics_->setHardwareID("impedance_controller");
    diagnostics_->add("impedance_controller", this, &ImpedanceControllerNodelet::diagnose);
    diagnostics_timer_ =
        nh.createTimer(ros::Duration(0.05), [this](const ros::TimerEvent&) { diagnostics_->update(); });
    try {
      loadParams(pnh);
    } catch (const std::exception& e) {
      NODELET_FATAL("impedance_controller: refusing to start: %s", e.what());
      refused_ = true;
      return;
    }
    wrench_pub_ = nh.advertise<geometry_msgs::WrenchStamped>("command/wrench", 100);
    odometry_sub_ =
        nh.subscribe("odometry", 8, &ImpedanceControllerNodelet::onOdometry, this, ros::TransportHints().tcpNoDelay());
    estimate_sub_ = nh.subscribe("wrench_estimate", 4, &ImpedanceControllerNodelet::onEstimate, this,
                                 ros::TransportHints().tcpNoDelay());
    pose_sub_ = nh.subscribe("command/pose", 1, &ImpedanceControllerNodelet::onPose, this);
    trajectory_sub_ = nh.subscribe("command/trajectory", 1, &ImpedanceControllerNodelet::onTrajectory, this);
    preset_srv_ = pnh.advertiseService("set_preset", &ImpedanceControllerNodelet::onSetPreset, this);
    reconfigure_ = std::make_unique<dynamic_reconfigure::Server<ImpedanceControllerConfig>>(reconfigure_mutex_, pnh);
    reconfigure_->updateConfig(toConfig());
    reconfigure_->setCallback([this](ImpedanceControllerConfig& c, uint32_t) { onReconfigure(c); });
    watchdog_ = nh.createTimer(ros::Duration(0.01), &ImpedanceControllerNodelet::onWatchdog, this);
    initialized_ = true;
    NODELET_INFO("impedance_controller: preset '%s' (%s frame)", controller_->preset().name.c_str(),
                 frameName(controller_->preset().frame));
  }

  // ~vehicle_config, ~arm_pitch_deg (optional), ~controller_config (sections impedance_controller, failsafe),
  // ~presets_config, ~preset (a Table III row), ~initial_hold/{position_m [m] world, yaw_deg [deg]} (optional:
  // the pose held from the first sample until a reference arrives; without it, the first odometry pose).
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
    params.moved("odometry_timeout_s", "it is failsafe.odometry_timeout_s of controller_config");
    params.moved("failsafe_thrust_fraction", "it is failsafe.thrust_fraction of controller_config");
    vehicle_ = loadVehicle(params);  // throws the parameter problems collected so far
    const YAML::Node config_yaml = loadYamlFile(config, "controller config");
    policy_ = std::make_unique<FailsafePolicy>(failsafeParamsFromYaml(config_yaml, config));
    const Envelope envelope = envelopeFromYaml(config_yaml, config);
    presets_ = loadImpedancePresets(presets);
    controller_ =
        std::make_unique<ImpedanceController>(vehicle_, impedanceControllerParamsFromYaml(config_yaml, config),
                                              selectPreset(presets_, preset, vehicle_.tool_pitch_rad));
    controller_->setEnvelope(envelope);
  }

  // Holds (p_W, level at yaw) from the first sample on: deterministic, no race with a first command/pose.
  void holdInitially(const Vector3& p_W, double yaw_rad) {
    reference_ = ControlReference();
    reference_.p_W = p_W;
    reference_.q_WB = Quaternion(Eigen::AngleAxisd(yaw_rad, Vector3::UnitZ()));
    have_reference_ = true;
  }

  static bool parseOdometry(const nav_msgs::Odometry& m, ControlState* s) {
    OdometryState o;
    if (!fromMsg(m, &o)) return false;
    s->p_W = o.p_W;
    s->q_WB = o.q_WB;
    s->v_B = o.v_B.head<3>();
    s->omega_B = o.v_B.tail<3>();
    return true;
  }

  void onOdometry(const nav_msgs::Odometry::ConstPtr& msg) {
    if (!initialized_) return;
    ControlState s;
    std::lock_guard<std::mutex> lock(mutex_);
    if (!parseOdometry(*msg, &s)) {
      ++dropped_odometry_;
      NODELET_WARN_THROTTLE(1.0, "impedance_controller: dropped a non-finite or mis-framed odometry message");
      return;
    }
    if (msg->header.stamp < last_odometry_stamp_) {  // time went backwards (a bag loop): start over
      controller_->reset();
      policy_->reset();
    }
    odometry_[odometry_head_] = {msg->header.stamp, s};
    odometry_head_ = (odometry_head_ + 1) % odometry_.size();
    last_odometry_stamp_ = msg->header.stamp;
    last_state_ = s;
    if (!have_reference_) {  // no reference yet: hold where we are, level, at the current yaw
      const double yaw = std::atan2(s.q_WB.toRotationMatrix()(1, 0), s.q_WB.toRotationMatrix()(0, 0));
      reference_ = ControlReference();
      reference_.p_W = s.p_W;
      reference_.q_WB = Quaternion(Eigen::AngleAxisd(yaw, Vector3::UnitZ()));
      have_reference_ = true;
      NODELET_INFO("impedance_controller: no reference yet, holding (%.2f, %.2f, %.2f)", s.p_W.x(), s.p_W.y(),
                   s.p_W.z());
    }
  }

  void onEstimate(const geometry_msgs::WrenchStamped::ConstPtr& msg) {
    if (!initialized_) return;
    const Wrench tau_hat_B = toWrench(msg->wrench);
    std::lock_guard<std::mutex> lock(mutex_);
    if (!tau_hat_B.allFinite() || msg->header.frame_id != kBodyFrame) {
      ++dropped_estimate_;
      NODELET_WARN_THROTTLE(1.0, "impedance_controller: dropped a non-finite or mis-framed wrench estimate");
      return;
    }
    const Sample* sample = nullptr;
    for (const Sample& o : odometry_)
      if (o.stamp == msg->header.stamp) sample = &o;
    if (sample == nullptr || !have_reference_) {
      ++unmatched_estimate_;  // an estimate without its odometry sample: nothing to control with
      return;
    }
    Wrench wrench_B;
    if (!controller_->compute(sample->state, reference_, tau_hat_B, wrench_B)) {
      ++refused_implausible_;  // odometry, reference or estimate outside the envelope: no command from it
      NODELET_WARN_THROTTLE(1.0, "impedance_controller: state, reference or estimate outside the envelope (%lu)",
                            refused_implausible_);
      return;
    }
    const bool was_engaged = policy_->engaged();
    if (!policy_->sample(msg->header.stamp.toSec())) {
      ++held_back_;  // older than the last command, or the failsafe still waits for fresh samples
      return;
    }
    if (was_engaged)
      NODELET_WARN("impedance_controller: %d fresh samples in a row: failsafe released",
                   policy_->params().recovery_samples);
    publish(wrench_B, msg->header.stamp);
  }

  void publish(const Wrench& wrench_B, const ros::Time& stamp) {
    auto out = boost::make_shared<geometry_msgs::WrenchStamped>();
    out->header.stamp = stamp;
    out->header.frame_id = kBodyFrame;
    out->wrench = toMsg(wrench_B);
    wrench_pub_.publish(out);
  }

  // Stale state estimate (or a dead estimator: no sample is matched): a controller without state cannot hold a
  // pose. While FailsafePolicy is engaged, only the failsafe command goes out — thrust failsafe.thrust_fraction
  // m g along the last known world z, no torque, stamped never before the last command — and diagnostics
  // report ERROR, published at once on engaging and latched for at least one report.
  void onWatchdog(const ros::TimerEvent&) {
    bool engaged_now = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!initialized_) return;
      const bool was_engaged = policy_->engaged();
      double stamp_s = 0.0;
      if (!policy_->tick(ros::Time::now().toSec(), &stamp_s)) return;
      engaged_now = !was_engaged;
      if (engaged_now)
        NODELET_ERROR("impedance_controller: no fresh sample for > %.2f s: failsafe descent",
                      policy_->params().odometry_timeout_s);
      ++failsafe_commands_;
      Wrench w = Wrench::Zero();
      w.head<3>() = policy_->params().thrust_fraction * vehicle_.mass_kg * vehicle_.gravity_m_s2 *
                    (last_state_.q_WB.conjugate() * Vector3::UnitZ());
      publish(w, ros::Time(stamp_s));
    }
    if (engaged_now) diagnostics_->force_update();  // outside mutex_: diagnose() takes it
  }

  void setReference(bool frame_ok, bool converted, const ControlReference& r) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!frame_ok || !converted) {
      ++dropped_reference_;
      NODELET_WARN_THROTTLE(1.0, "impedance_controller: dropped a non-finite or mis-framed reference (need world)");
      return;
    }
    reference_ = r;
    have_reference_ = true;
  }

  void onPose(const geometry_msgs::PoseStamped::ConstPtr& msg) {
    if (!initialized_) return;
    ControlReference r;
    const bool converted = fromMsg(msg->pose, &r);
    setReference(msg->header.frame_id == kWorldFrame, converted, r);
  }

  void onTrajectory(const trajectory_msgs::MultiDOFJointTrajectory::ConstPtr& msg) {
    if (!initialized_) return;
    ControlReference r;
    const bool converted = !msg->points.empty() && fromMsg(msg->points.front(), &r);
    setReference(msg->header.frame_id == kWorldFrame, converted, r);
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
    if (!initialized_) {
      if (refused_)
        stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "refused its parameters: inert (see the FATAL log)");
      else
        stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "starting: loading parameters");
      return;
    }
    // ERROR while engaged, and once after an episode shorter than the diagnostics period (latched).
    if (policy_->engaged() || policy_->engagements() != reported_engagements_)
      stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, policy_->engaged()
                                                                 ? "no fresh odometry + estimate: failsafe descent"
                                                                 : "failsafe descent since the last report (released)");
    else if (dropped_odometry_ + dropped_estimate_ + dropped_reference_ + refused_implausible_ > 0)
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "dropped bad input");
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "ok");
    stat.add("preset", controller_->preset().name);
    stat.add("dropped_odometry", dropped_odometry_);
    stat.add("dropped_estimate", dropped_estimate_);
    stat.add("unmatched_estimate", unmatched_estimate_);
    stat.add("dropped_reference", dropped_reference_);
    stat.add("refused_implausible", refused_implausible_);
    stat.add("failsafe_commands", failsafe_commands_);
    stat.add("failsafe_engagements", policy_->engagements());
    stat.add("held_back", held_back_);
    reported_engagements_ = policy_->engagements();
  }

  struct Sample {
    ros::Time stamp;
    ControlState state;
  };
  bool initialized_ = false;
  bool refused_ = false;  // parameters refused at load: inert
  VehicleModel vehicle_;
  ImpedancePresetMap presets_;
  std::unique_ptr<ImpedanceController> controller_;
  std::unique_ptr<diagnostic_updater::Updater> diagnostics_;
  std::unique_ptr<dynamic_reconfigure::Server<ImpedanceControllerConfig>> reconfigure_;
  boost::recursive_mutex reconfigure_mutex_;
  ros::Timer diagnostics_timer_, watchdog_;
  ros::Publisher wrench_pub_;
  ros::Subscriber odometry_sub_, estimate_sub_, pose_sub_, trajectory_sub_;
  ros::ServiceServer preset_srv_;
  std::array<Sample, 8> odometry_{};
  std::size_t odometry_head_ = 0;
  ControlState last_state_;
  ControlReference reference_;
  bool have_reference_ = false;
  std::unique_ptr<FailsafePolicy> policy_;
  unsigned long reported_engagements_ = 0;  // engagements at the last diagnostics report
  ros::Time last_odometry_stamp_;
  std::mutex mutex_;
  unsigned long dropped_odometry_ = 0, dropped_estimate_ = 0, unmatched_estimate_ = 0, dropped_reference_ = 0,
                refused_implausible_ = 0, failsafe_commands_ = 0, held_back_ = 0;
};

}  // namespace omav_inspection

PLUGINLIB_EXPORT_CLASS(omav_inspection::ImpedanceControllerNodelet, nodelet::Nodelet)
