// SPDX-License-Identifier: BSD-3-Clause
// Experiment recorder nodelet: sends the experiment's reference, records ground truth and estimates on sim
// time, and at the end writes <results_dir>/<name>.yaml (metrics) and .csv (time series). The pulls are
// scripted in the plant; experiment_runner (a plain node) ends the run when this reports done.
#include <cv_bridge/cv_bridge.h>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/WrenchStamped.h>
#include <nav_msgs/Odometry.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <sensor_msgs/Image.h>
#include <std_msgs/String.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <memory>

#include "force_eval_recording.h"
#include "omav_inspection/Actuators.h"
#include "omav_inspection/ContactState.h"
#include "omav_inspection/NdtPoint.h"
#include "omav_inspection/PlannerStatus.h"
#include "omav_inspection/SurfaceEstimate.h"
#include "omav_inspection/common/vehicle_model.h"
#include "omav_inspection/common/yaml_reader.h"
#include "omav_inspection/control/impedance_controller.h"
#include "omav_inspection/control/impedance_presets.h"
#include "omav_inspection/experiments/contact_metrics.h"
#include "omav_inspection/experiments/experiment.h"
#include "omav_inspection/experiments/experiment_metrics.h"
#include "omav_inspection/experiments/impedance_law.h"
#include "omav_inspection/experiments/ndt_metrics.h"
#include "omav_inspection/inspection/potential_map.h"
#include "omav_inspection/sim/scene.h"
#include "param_loader.h"
#include "ros_conversions.h"

namespace omav_inspection {

class ExperimentRecording {
 public:
  ExperimentRecording(ros::NodeHandle& nh, ros::NodeHandle& pnh) {
    // ~experiment, ~experiments_dir, ~results_dir, ~vehicle_config, ~arm_pitch_deg, ~controller_config,
    // ~presets_config: the run's file and what the law of its checks is computed from; ~scenes_dir (the NDT
    // mission's corrosion field).
    ParamLoader params(pnh);
    const std::string experiment = params.required<std::string>("experiment", "name or path of the experiment file");
    const std::string experiments_dir = params.optional<std::string>("experiments_dir", ".");
    results_dir_ = params.optional<std::string>("results_dir", "results");
    const std::string controller_config = params.required<std::string>("controller_config", "path to controller.yaml");
    const std::string presets_config = params.required<std::string>("presets_config", "path to impedance_presets.yaml");
    const std::string scenes_dir = params.optional<std::string>("scenes_dir", ".");
    vehicle_ = loadVehicle(params, /*reads_experiment=*/true);
    spec_ = loadExperiment(experiment, experiments_dir, vehicle_.tool_length_m);
    // <results_dir>/<name>.yaml is where the results go: never onto the experiment file itself (results_dir its
    // own directory and the file named as its `name:`), which a run would silently replace with its results.
    const std::filesystem::path file = resolveConfigPath(experiment, experiments_dir);
    const std::filesystem::path results = std::filesystem::path(results_dir_) / (spec_.name + ".yaml");
    std::error_code same_error;
    if (std::filesystem::exists(results) && std::filesystem::equivalent(results, file, same_error))
      throw std::invalid_argument("results_dir '" + results_dir_ + "': the results " + results.string() +
                                  " would overwrite the experiment file itself; choose another results_dir");
    checkArmPitch(spec_, vehicle_);
    preset_ = selectPreset(loadImpedancePresets(presets_config), spec_.preset, vehicle_.tool_pitch_rad);
    const ImpedanceController::Params gains =
        impedanceControllerParamsFromYaml(loadYamlFile(controller_config, "controller config"), controller_config);
    stiffness_B_ << gains.stiffness_translational_n_m, gains.stiffness_rotational_nm_rad;
    // the law's push with the set point `depth` behind the surface: m*_z K~_z d (the preset's tool-frame z, the
    // gains' z), from the numbers, not from the controller
    law_push_n_per_m_ = preset_.multipliers[2] * gains.stiffness_translational_n_m.z();
    recorder_ = std::make_unique<ExperimentRecorder>(spec_, static_cast<std::size_t>(spec_.duration_s * 260.0));
    reference_q_ = Quaternion(Eigen::AngleAxisd(spec_.reference_yaw_rad, Vector3::UnitZ()));

    pose_pub_ = nh.advertise<geometry_msgs::PoseStamped>("command/pose", 1, true);
    geometry_msgs::PoseStamped ref;
    ref.header.frame_id = kWorldFrame;
    ref.pose.position.x = spec_.reference_position_W.x();
    ref.pose.position.y = spec_.reference_position_W.y();
    ref.pose.position.z = spec_.reference_position_W.z();
    ref.pose.orientation.w = reference_q_.w();
    ref.pose.orientation.z = reference_q_.z();
    pose_pub_.publish(ref);
    external_sub_ = nh.subscribe("ground_truth/external_wrench", 100000, &ExperimentRecording::onExternal, this);
    disturbance_sub_ = nh.subscribe("ground_truth/disturbance", 100000, &ExperimentRecording::onDisturbance, this);
    model_error_sub_ =
        nh.subscribe("ground_truth/model_error_wrench", 100000, &ExperimentRecording::onModelError, this);
    estimate_sub_ = nh.subscribe("wrench_estimate", 100000, &ExperimentRecording::onEstimate, this);
    setpoint_sub_ = nh.subscribe("impedance_controller/reference", 100000, &ExperimentRecording::onSetpoint, this);
    actuators_sub_ = nh.subscribe("command/actuators", 100000, &ExperimentRecording::onActuators, this);
    diag_sub_ = nh.subscribe("/diagnostics", 1000, &ExperimentRecording::onDiagnostics, this);
    if (!spec_.mission.empty()) {
      contact_wrench_sub_ =
          nh.subscribe("ground_truth/contact_wrench", 100000, &ExperimentRecording::onContactWrench, this);
      contact_state_sub_ = nh.subscribe("contact_state", 1000, &ExperimentRecording::onContactState, this);
      planner_status_sub_ = nh.subscribe("planner/status", 1000, &ExperimentRecording::onPlannerStatus, this);
      // the stack's own odometry (onboard estimation: with its drift), against the truth at the first contact
      stack_odometry_sub_ = nh.subscribe("odometry", 100000, &ExperimentRecording::onStackOdometry, this);
      if (spec_.has_servoing_evaluation)  // the ToF estimates, against the surface's true normal
        surface_sub_ = nh.subscribe("surface/estimate", 10000, &ExperimentRecording::onSurface, this);
      if (spec_.has_ndt_evaluation) {  // the accepted NDT points and the onboard map, against the scene's field
        const Scene scene = loadScene(resolveConfigPath(spec_.scene, scenes_dir));
        if (!scene.ndt_field.present)
          throw std::invalid_argument("evaluation.ndt: scene '" + scene.name + "' has no ndt_field to measure against");
        ndt_field_ = scene.ndt_field;
        ndt_points_sub_ = nh.subscribe("ndt/points", 100, &ExperimentRecording::onNdtPoint, this);
        ndt_map_sub_ = nh.subscribe("ndt/map", 2, &ExperimentRecording::onNdtMap, this);
      }
    }
    // the wall's force sensor, the onboard pose and the tares, for the force evaluation (force_eval_recording.h)
    force_eval_ = std::make_unique<ForceEvalRecording>(nh, spec_.duration_s, spec_.analysis == "force_eval");
    // Last: the plant (min_truth_subscribers) starts the run once this subscription exists.
    truth_sub_ = nh.subscribe("ground_truth/odometry", 100000, &ExperimentRecording::onTruth, this);
  }

  // Called from the spin loop: finishes once the run is over and the streams had time to arrive.
  const std::string& result() const { return result_; }
  bool poll() {
    if (!done_ && !finish_wall_.isZero() && ros::WallTime::now() > finish_wall_) finish();
    return done_;
  }

 private:
  struct Joined {
    nav_msgs::Odometry odometry;
    Wrench external = Wrench::Zero();
    Wrench estimate = Wrench::Zero();
    Wrench disturbance = Wrench::Zero();
    Wrench model_error = Wrench::Zero();
    Vector3 contact_force_T = Vector3::Zero();  // [N] ground truth at the tool tip (mission runs only)
    geometry_msgs::Pose setpoint;               // the controller's set point (impedance_controller/reference)
    bool have_contact = false, have_setpoint = false;
    bool have_odometry = false, have_external = false, have_estimate = false;
    bool have_disturbance = false, have_model_error = false;
    bool complete() const {
      return have_odometry && have_external && have_estimate && have_disturbance && have_model_error;
    }
  };

  // The three streams arrive on separate connections in any order: keep them by stamp, join at the end.
  void onTruth(const nav_msgs::Odometry::ConstPtr& m) {
    if (done_) return;
    samples_[m->header.stamp].odometry = *m, samples_[m->header.stamp].have_odometry = true;
    // a long run says where it is (make demo shows these lines): every kProgressPeriod_s of sim time
    constexpr double kProgressPeriod_s = 10.0;
    const double t_s = m->header.stamp.toSec();
    if (t_s >= next_progress_s_) {
      ROS_INFO("progress: %s at %.0f of %.0f s (sim)", spec_.name.c_str(), t_s, spec_.duration_s);
      next_progress_s_ = (std::floor(t_s / kProgressPeriod_s) + 1.0) * kProgressPeriod_s;
    }
  }
  void onStackOdometry(const nav_msgs::Odometry::ConstPtr& m) {
    if (done_) return;
    const auto& p = m->pose.pose.position;
    stack_positions_[m->header.stamp] = Vector3(p.x, p.y, p.z);
  }
  void onSurface(const SurfaceEstimate::ConstPtr& m) {
    if (done_ || !m->valid || m->header.frame_id != kToolFrame) return;
    surface_estimates_.push_back({m->header.stamp.toSec(), Vector3(m->normal.x, m->normal.y, m->normal.z),
                                  Vector3(m->contact_point.x, m->contact_point.y, m->contact_point.z)});
  }
  void onExternal(const geometry_msgs::WrenchStamped::ConstPtr& m) {
    if (done_) return;
    samples_[m->header.stamp].external = toWrench(m->wrench);
    samples_[m->header.stamp].have_external = true;
  }
  void onDisturbance(const geometry_msgs::WrenchStamped::ConstPtr& m) {
    if (done_) return;
    samples_[m->header.stamp].disturbance = toWrench(m->wrench);
    samples_[m->header.stamp].have_disturbance = true;
  }
  void onModelError(const geometry_msgs::WrenchStamped::ConstPtr& m) {
    if (done_) return;
    samples_[m->header.stamp].model_error = toWrench(m->wrench);
    samples_[m->header.stamp].have_model_error = true;
  }
  void onSetpoint(const geometry_msgs::PoseStamped::ConstPtr& m) {
    if (done_) return;
    samples_[m->header.stamp].setpoint = m->pose, samples_[m->header.stamp].have_setpoint = true;
  }
  void onEstimate(const geometry_msgs::WrenchStamped::ConstPtr& m) {
    if (done_) return;
    samples_[m->header.stamp].estimate = toWrench(m->wrench);
    samples_[m->header.stamp].have_estimate = true;
    if (m->header.stamp.toSec() >= spec_.duration_s && finish_wall_.isZero())
      finish_wall_ = ros::WallTime::now() + ros::WallDuration(0.5);  // let the other streams catch up
  }

  void onContactWrench(const geometry_msgs::WrenchStamped::ConstPtr& m) {
    if (done_) return;
    const auto& f = m->wrench.force;
    samples_[m->header.stamp].contact_force_T = Vector3(f.x, f.y, f.z);
    samples_[m->header.stamp].have_contact = true;
  }
  void onNdtPoint(const NdtPoint::ConstPtr& m) {
    if (done_) return;
    NdtReadingRecord r;
    r.number = static_cast<int>(m->number);
    r.attempt = static_cast<int>(m->attempt);
    r.t_s = m->header.stamp.toSec();
    r.position_W = Vector3(m->position.x, m->position.y, m->position.z);
    r.estimated_force_n = m->contact_force_n;
    r.surface_gap_m = m->surface_gap_m;
    r.potential_mv = m->potential_mv;
    r.resistance_kohm = m->resistance_kohm;
    r.corrosion_class = m->corrosion_class;
    ndt_readings_.push_back(r);
  }
  void onNdtMap(const sensor_msgs::Image::ConstPtr& m) {
    if (!done_) ndt_map_ = m;
  }
  void onContactState(const ContactState::ConstPtr& m) {
    contact_entries_ = m->entries;
    contact_exits_ = m->exits;
  }
  // The planner's step at each update: the step windows (a step changes only at an update).
  void onPlannerStatus(const PlannerStatus::ConstPtr& m) {
    if (done_) return;
    if (steps_.empty() || steps_.back().second != m->step) steps_.emplace_back(m->header.stamp.toSec(), m->step);
    planner_aborted_ = m->aborted;
  }

  void onActuators(const Actuators::ConstPtr& m) {
    bool at_limit = false;
    for (double w : m->angular_velocities)
      at_limit |= (w >= vehicle_.rotor_speed_max_rad_s - 1e-6 || w <= vehicle_.rotor_speed_min_rad_s + 1e-6);
    const double t = m->header.stamp.toSec();
    if (!at_limit)
      limit_since_ = -1.0;
    else if (limit_since_ < 0.0)
      limit_since_ = t;
    if (limit_since_ >= 0.0) longest_limit_s_ = std::max(longest_limit_s_, t - limit_since_);
  }

  void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
    for (const auto& s : m->status)
      for (const auto& kv : s.values)
        if (kv.key == "missed_steps")
          missed_steps_ = std::stol(kv.value);
        else if (kv.key == "surface_estimates_late")
          surface_estimates_late_ = std::stol(kv.value);
        else if (kv.key == "planner_late")
          planner_late_ = std::stol(kv.value);
  }

  void record() {
    for (const auto& [stamp, j] : samples_) {
      if (stamp.toSec() > spec_.duration_s) break;  // the plant runs on while the recording catches up
      if (!j.complete()) {
        ++unmatched_;
        missing_odometry_ += !j.have_odometry;
        missing_external_ += !(j.have_external && j.have_disturbance && j.have_model_error);
        missing_estimate_ += !j.have_estimate;
        continue;
      }
      ExperimentSample s;
      s.t = stamp.toSec();
      const auto& p = j.odometry.pose.pose;
      s.position_W = Vector3(p.position.x, p.position.y, p.position.z);
      s.q_WB = Quaternion(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z);
      s.reference_position_W = spec_.reference_position_W;
      s.reference_q_WB = reference_q_;
      s.estimate_B = j.estimate;
      s.external_truth_B = j.external;
      s.disturbance_B = j.disturbance;
      s.model_error_B = j.model_error;
      if (j.have_setpoint) {
        const auto& sp = j.setpoint;
        s.setpoint_position_W = Vector3(sp.position.x, sp.position.y, sp.position.z);
        s.setpoint_q_WB = Quaternion(sp.orientation.w, sp.orientation.x, sp.orientation.y, sp.orientation.z);
      }
      recorder_->add(s);
      if (j.have_contact) {
        ContactSample c;
        c.t_s = s.t;
        c.p_W = s.position_W;
        c.q_WB = s.q_WB;
        c.contact_force_T = j.contact_force_T;
        contact_samples_.push_back(c);
      }
    }
  }

  // Steady state of Eq. (4) once the estimate has converged: K~ x = M~^-1 tau_e (per axis, base_link), from
  // the preset's and the gains' numbers (impedance_law.h), not from the controller under test. tau_e is what the
  // estimator should see at the end of the hold: the applied pull (ground truth, so a rope's turned direction
  // counts) plus the wrench of the plant's model errors, which the controller cannot tell from an external one.
  Vector6 lawDisplacement(const PullMetrics& p) const {
    return impedanceLawDisplacement_B(preset_, stiffness_B_, vehicle_.R_BT(), p.end_hold_expected_estimate_B);
  }

  static std::vector<double> list(const Vector6& v) { return std::vector<double>(v.data(), v.data() + 6); }

  void finish() {
    done_ = true;
    record();
    ROS_INFO("experiment %s: %zu stamps, missing odometry %ld, external %ld, estimate %ld", spec_.name.c_str(),
             samples_.size(), missing_odometry_, missing_external_, missing_estimate_);
    const ExperimentMetrics metrics = recorder_->compute(spec_.measure_from_s > 0.0 ? spec_.measure_from_s : 5.0);
    YAML::Emitter out;
    out << YAML::BeginMap << YAML::Key << "experiment" << YAML::Value << spec_.name;
    out << YAML::Key << "preset" << YAML::Value << spec_.preset;
    out << YAML::Key << "estimator" << YAML::Value << spec_.estimator;  // the K_I (controller.yaml)
    out << YAML::Key << "missed_lockstep_steps" << YAML::Value << missed_steps_;
    out << YAML::Key << "lockstep_surface_estimates_late" << YAML::Value << surface_estimates_late_;
    out << YAML::Key << "lockstep_planner_late" << YAML::Value << planner_late_;
    out << YAML::Key << "measure_from_s" << YAML::Value << spec_.measure_from_s;
    out << YAML::Key << "unmatched_samples" << YAML::Value << unmatched_;
    out << YAML::Key << "longest_actuator_limit_s" << YAML::Value << longest_limit_s_;
    out << YAML::Key << "max_position_error_m" << YAML::Value << metrics.max_position_error_m;
    out << YAML::Key << "max_attitude_error_rad" << YAML::Value << metrics.max_attitude_error_rad;
    out << YAML::Key << "settled_position_error_m" << YAML::Value << metrics.settled_position_error_m;
    out << YAML::Key << "settled_attitude_error_rad" << YAML::Value << metrics.settled_attitude_error_rad;
    out << YAML::Key << "estimate_rmse" << YAML::Value << YAML::Flow
        << std::vector<double>(metrics.estimate_rmse.data(), metrics.estimate_rmse.data() + 6);
    out << YAML::Key << "pulls" << YAML::Value << YAML::BeginSeq;
    for (std::size_t i = 0; i < metrics.pulls.size(); ++i) {
      const PullMetrics& p = metrics.pulls[i];
      const Vector6 law = lawDisplacement(p);
      const Vector3 applied_B = p.end_hold_disturbance_B.head<3>();
      const Vector3 dir_B = applied_B.norm() > 1e-9 ? applied_B.normalized() : p.force_B_n.normalized();
      out << YAML::BeginMap;
      out << YAML::Key << "force_n" << YAML::Value << YAML::Flow
          << std::vector<double>{p.force_B_n.x(), p.force_B_n.y(), p.force_B_n.z()};
      out << YAML::Key << "yaw_torque_nm" << YAML::Value << p.yaw_torque_nm;
      out << YAML::Key << "peak_translation_m" << YAML::Value << p.peak_translation_m;
      out << YAML::Key << "end_hold_translation_m" << YAML::Value << p.end_hold_translation_m;
      out << YAML::Key << "end_hold_along_pull_m" << YAML::Value << p.end_hold_along_pull_m;
      out << YAML::Key << "law_end_hold_along_pull_m" << YAML::Value << law.head<3>().dot(dir_B);
      out << YAML::Key << "peak_yaw_rad" << YAML::Value << p.peak_yaw_rad;
      out << YAML::Key << "end_hold_yaw_rad" << YAML::Value << p.end_hold_yaw_rad;
      out << YAML::Key << "law_end_hold_yaw_rad" << YAML::Value << std::abs(law[5]);
      out << YAML::Key << "peak_attitude_rad" << YAML::Value << p.peak_attitude_rad;
      out << YAML::Key << "end_hold_attitude_rad" << YAML::Value << p.end_hold_attitude_rad;
      out << YAML::Key << "end_hold_estimate" << YAML::Value << YAML::Flow
          << std::vector<double>(p.end_hold_estimate_B.data(), p.end_hold_estimate_B.data() + 6);
      out << YAML::Key << "end_hold_truth" << YAML::Value << YAML::Flow << list(p.end_hold_truth_B);
      out << YAML::Key << "end_hold_expected_estimate" << YAML::Value << YAML::Flow
          << list(p.end_hold_expected_estimate_B);
      out << YAML::Key << "end_hold_disturbance" << YAML::Value << YAML::Flow << list(p.end_hold_disturbance_B);
      out << YAML::Key << "end_hold_displacement" << YAML::Value << YAML::Flow << list(p.end_hold_displacement_B);
      out << YAML::Key << "law_end_hold_displacement" << YAML::Value << YAML::Flow << list(law);
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;
    if (metrics.rotor_failure.present) {
      const RotorFailureMetrics& f = metrics.rotor_failure;
      out << YAML::Key << "rotor_failure" << YAML::Value << YAML::BeginMap;
      out << YAML::Key << "rotor" << YAML::Value << spec_.rotor_failure.rotor;
      out << YAML::Key << "at_s" << YAML::Value << spec_.rotor_failure.at_s;
      out << YAML::Key << "declared_at_s" << YAML::Value << spec_.rotor_failure.declared_at_s;
      out << YAML::Key << "window_s" << YAML::Value << spec_.rotor_failure.window_s;
      out << YAML::Key << "peak_translation_m" << YAML::Value << f.peak_translation_m;
      out << YAML::Key << "peak_attitude_rad" << YAML::Value << f.peak_attitude_rad;
      out << YAML::Key << "end_translation_m" << YAML::Value << f.end_translation_m;
      out << YAML::Key << "before_peak_translation_m" << YAML::Value << f.before_peak_translation_m;
      out << YAML::Key << "before_peak_attitude_rad" << YAML::Value << f.before_peak_attitude_rad;
      out << YAML::Key << "peak_estimate_error_n" << YAML::Value << f.peak_estimate_error_n;
      out << YAML::Key << "before_peak_estimate_error_n" << YAML::Value << f.before_peak_estimate_error_n;
      out << YAML::Key << "large_force_n" << YAML::Value << spec_.rotor_failure.large_force_n;
      out << YAML::Key << "estimate_error_above_s" << YAML::Value << f.estimate_error_above_s;
      out << YAML::Key << "model_error_change_n" << YAML::Value << f.model_error_change_n;
      out << YAML::EndMap;
    }
    std::filesystem::create_directories(results_dir_);
    const std::string base = results_dir_ + "/" + spec_.name;
    if (!spec_.mission.empty()) writeMission(out, base);
    force_eval_->stop();
    force_eval_->write(base, out);
    out << YAML::EndMap;
    recorder_->writeCsv(base + ".csv");  // the yaml last: its presence means the run is complete
    std::ofstream(base + ".yaml") << out.c_str() << "\n";
    ROS_INFO("experiment %s: %d samples, %ld missed steps, results in %s.yaml", spec_.name.c_str(), metrics.samples,
             missed_steps_, base.c_str());
    result_ = base + ".yaml";
  }

  // [s] The first report of step `name` on planner/status at or after after_s, and the next step's (the run's end
  // after the last); (-1, -1) if the planner never reported it.
  std::pair<double, double> stepWindow(const std::string& name, double after_s = 0.0) const {
    for (std::size_t i = 0; i < steps_.size(); ++i)
      if (steps_[i].second == name && steps_[i].first >= after_s)
        return {steps_[i].first, i + 1 < steps_.size() ? steps_[i + 1].first : spec_.duration_s};
    return {-1.0, -1.0};
  }

  // The mission's outcome (the planner's steps as it reported them) and, with an `evaluation:`, the contact
  // metrics of its path step (experiments/contact_metrics.h) under `contact:`; the tip's trace on the surface
  // goes to <name>_drawing.csv (t, u, v: the tip in the surface plane, x_t and y_t of the ideal attitude).
  void writeMission(YAML::Emitter& out, const std::string& base) {
    const std::string last = steps_.empty() ? "none" : steps_.back().second;
    out << YAML::Key << "mission" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "final_step" << YAML::Value << last;
    out << YAML::Key << "done" << YAML::Value << (last == "done" && !planner_aborted_ ? 1 : 0);
    out << YAML::Key << "steps" << YAML::Value << YAML::BeginSeq;
    for (const auto& [t, step] : steps_)
      out << YAML::Flow << YAML::BeginMap << YAML::Key << "t_s" << YAML::Value << t << YAML::Key << "step"
          << YAML::Value << step << YAML::EndMap;
    out << YAML::EndSeq << YAML::EndMap;
    if (spec_.has_servoing_evaluation) writeServoing(out);
    if (spec_.has_ndt_evaluation) writeNdt(out, base);
    if (!spec_.has_evaluation) return;
    // the drawing: the first path step, from its first report to the next step's
    const MissionStep* path = nullptr;
    for (const MissionStep& step : spec_.mission)
      if (step.kind == MissionStep::Kind::kPath && path == nullptr) path = &step;
    const auto [from, to] = stepWindow("path");
    out << YAML::Key << "contact" << YAML::Value << YAML::BeginMap;
    ContactEvaluationSpec eval;
    eval.surface_normal_W = spec_.surface_normal_W;
    eval.drawing_origin_W = spec_.drawing_origin_W;
    eval.path_T = path->path_T;
    eval.law_force_n = law_push_n_per_m_ * path->depth_m;
    out << YAML::Key << "law_force_n" << YAML::Value << eval.law_force_n;
    out << YAML::Key << "depth_m" << YAML::Value << path->depth_m;
    out << YAML::Key << "drawn" << YAML::Value << (from >= 0.0 ? 1 : 0);
    if (from < 0.0) {  // never reached the path step: the checks on the metrics below fail as missing
      out << YAML::EndMap;
      return;
    }
    const ContactMetrics m = computeContactMetrics(contact_samples_, from, to, eval, vehicle_);
    out << YAML::Key << "drawing_from_s" << YAML::Value << from;
    out << YAML::Key << "drawing_to_s" << YAML::Value << to;
    out << YAML::Key << "drawing_samples" << YAML::Value << m.samples;
    out << YAML::Key << "kept_fraction" << YAML::Value << m.kept_fraction;
    out << YAML::Key << "mean_normal_force_n" << YAML::Value << m.mean_normal_force_n;
    out << YAML::Key << "max_normal_force_n" << YAML::Value << m.max_normal_force_n;
    out << YAML::Key << "worst_attitude_axis_rad" << YAML::Value << YAML::Flow
        << std::vector<double>{m.worst_attitude_axis_rad.x(), m.worst_attitude_axis_rad.y(),
                               m.worst_attitude_axis_rad.z()};
    out << YAML::Key << "worst_attitude_rad" << YAML::Value << m.worst_attitude_rad;
    out << YAML::Key << "drawing_rms_m" << YAML::Value << m.drawing_rms_m;
    out << YAML::Key << "drawing_max_m" << YAML::Value << m.drawing_max_m;
    out << YAML::Key << "episodes" << YAML::Value << m.episodes;
    out << YAML::Key << "state_entries" << YAML::Value << contact_entries_;
    out << YAML::Key << "state_exits" << YAML::Value << contact_exits_;
    out << YAML::Key << "drawing_reference_t_m" << YAML::Value << YAML::BeginSeq;
    for (const Vector2& p : eval.path_T) out << YAML::Flow << std::vector<double>{p.x(), p.y()};
    out << YAML::EndSeq << YAML::EndMap;
    std::ofstream csv(base + "_drawing.csv");
    csv << "t,u,v\n";
    for (const Vector3& r : m.trace) csv << r.x() << ',' << r.y() << ',' << r.z() << '\n';
  }

  // The NDT mission (`ndt:`): the table of its points (experiments/ndt_metrics.h) with the law's push of each
  // point's contact step (m*_z K~_z d from the preset's and gains' numbers, or the step's force_n) and the scene
  // field's class at the planned point; the onboard map (ndt/map) as <name>_ndt_map.png.
  void writeNdt(YAML::Emitter& out, const std::string& base) {
    std::vector<double> law, expected;
    for (std::size_t i = 1; i < spec_.mission.size(); ++i)
      if (spec_.mission[i].kind == MissionStep::Kind::kMeasure) {
        const MissionStep& c = spec_.mission[i - 1];
        law.push_back(c.force_n > 0.0 ? c.force_n : law_push_n_per_m_ * c.depth_m);
      }
    for (const Vector3& p : spec_.ndt_points_W) expected.push_back(ndt_field_.potentialAt_mv(p));
    const NdtMetrics m = computeNdtMetrics(ndt_readings_, contact_samples_, spec_.ndt_points_W, law, expected,
                                           spec_.surface_normal_W, vehicle_);
    out << YAML::Key << "ndt" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "points" << YAML::Value << m.points;
    out << YAML::Key << "measured" << YAML::Value << m.measured;
    out << YAML::Key << "readings" << YAML::Value << ndt_readings_.size();
    out << YAML::Key << "classified_correctly" << YAML::Value << m.classified_correctly;
    out << YAML::Key << "misclassified" << YAML::Value << m.measured - m.classified_correctly;
    out << YAML::Key << "corroded_measured" << YAML::Value << m.corroded_measured;
    out << YAML::Key << "corroded_expected" << YAML::Value << m.corroded_expected;
    out << YAML::Key << "readings_without_contact" << YAML::Value << m.readings_without_contact;
    out << YAML::Key << "mean_true_force_n" << YAML::Value << m.mean_true_force_n;
    out << YAML::Key << "worst_force_rel_error" << YAML::Value << m.worst_force_rel_error;
    out << YAML::Key << "worst_along_face_error_m" << YAML::Value << m.worst_along_face_error_m;
    out << YAML::Key << "table" << YAML::Value << YAML::BeginSeq;
    for (const NdtPointResult& r : m.rows) {
      out << YAML::Flow << YAML::BeginMap << YAML::Key << "number" << YAML::Value << r.number;
      out << YAML::Key << "measured" << YAML::Value << r.measured;
      out << YAML::Key << "planned_m" << YAML::Value
          << std::vector<double>{r.planned_W.x(), r.planned_W.y(), r.planned_W.z()};
      if (r.measured) {
        out << YAML::Key << "t_s" << YAML::Value << r.reading.t_s;
        out << YAML::Key << "attempt" << YAML::Value << r.reading.attempt;
        out << YAML::Key << "position_m" << YAML::Value
            << std::vector<double>{r.true_point_W.x(), r.true_point_W.y(), r.true_point_W.z()};
        out << YAML::Key << "along_face_error_m" << YAML::Value << r.along_face_error_m;
        out << YAML::Key << "force_n" << YAML::Value << r.true_force_n;
        out << YAML::Key << "estimated_force_n" << YAML::Value << r.reading.estimated_force_n;
        out << YAML::Key << "tof_gap_m" << YAML::Value << r.reading.surface_gap_m;
        out << YAML::Key << "law_force_n" << YAML::Value << r.law_force_n;
        out << YAML::Key << "potential_mv" << YAML::Value << r.reading.potential_mv;
        out << YAML::Key << "resistance_kohm" << YAML::Value << r.reading.resistance_kohm;
        out << YAML::Key << "class" << YAML::Value << r.reading.corrosion_class;
      }
      out << YAML::Key << "expected_class" << YAML::Value << r.expected_class;
      out << YAML::Key << "class_correct" << YAML::Value << r.class_correct << YAML::EndMap;
    }
    out << YAML::EndSeq;
    std::string map_file = "none";
    if (ndt_map_) {
      map_file = base + "_ndt_map.png";
      writePng(cv_bridge::toCvCopy(ndt_map_, "bgr8")->image, map_file);
    }
    out << YAML::Key << "map_png" << YAML::Value << map_file;
    out << YAML::EndMap;
  }

  // ToF servoing (`servoing:`): the first slide step's line on the curved surface, z_t against its true normal,
  // and the stack's odometry against the truth at the first contact (the onboard estimator's drift).
  void writeServoing(YAML::Emitter& out) {
    const auto [from, to] = stepWindow("slide");
    out << YAML::Key << "servoing" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "slid" << YAML::Value << (from >= 0.0 ? 1 : 0);
    for (const MissionStep& step : spec_.mission)
      if (step.kind == MissionStep::Kind::kSlide) {  // the law's push for the first slide's depth
        out << YAML::Key << "law_force_n" << YAML::Value << law_push_n_per_m_ * step.depth_m;
        break;
      }
    double drift = -1.0;  // [m] at the first sample with a contact force
    for (const ContactSample& c : contact_samples_) {
      if (!(c.contact_force_T.norm() > 0.0)) continue;
      const auto it = stack_positions_.lower_bound(ros::Time(std::max(0.0, c.t_s - 1e-4)));  // the same stamp
      if (it != stack_positions_.end() && std::abs(it->first.toSec() - c.t_s) < 1e-3)
        drift = (it->second - c.p_W).norm();
      out << YAML::Key << "first_contact_s" << YAML::Value << c.t_s;
      break;
    }
    out << YAML::Key << "drift_at_contact_m" << YAML::Value << drift;
    writeNormalErrors(out);
    if (from < 0.0) {  // never reached the slide step: the checks on the metrics below fail as missing
      out << YAML::EndMap;
      return;
    }
    const ServoingMetrics m = computeServoingMetrics(contact_samples_, from, to, spec_.surface_cylinder, vehicle_);
    out << YAML::Key << "line_from_s" << YAML::Value << from;
    out << YAML::Key << "line_to_s" << YAML::Value << to;
    out << YAML::Key << "line_samples" << YAML::Value << m.samples;
    out << YAML::Key << "kept_fraction" << YAML::Value << m.kept_fraction;
    out << YAML::Key << "traced_m" << YAML::Value << m.traced_m;
    out << YAML::Key << "contact_time_s" << YAML::Value << m.contact_time_s;
    out << YAML::Key << "mean_speed_m_s" << YAML::Value << m.mean_speed_m_s;
    out << YAML::Key << "mean_normal_force_n" << YAML::Value << m.mean_normal_force_n;
    out << YAML::Key << "worst_normal_angle_deg" << YAML::Value << m.worst_normal_angle_rad * 180.0 / M_PI;
    out << YAML::Key << "mean_normal_angle_deg" << YAML::Value << m.mean_normal_angle_rad * 180.0 / M_PI;
    out << YAML::Key << "worst_angle_before_line_deg" << YAML::Value << m.worst_angle_before_line_rad * 180.0 / M_PI;
    out << YAML::Key << "worst_tilt_about_x_t_deg" << YAML::Value << m.worst_tilt_about_x_t_rad * 180.0 / M_PI;
    out << YAML::Key << "episodes" << YAML::Value << m.episodes;
    out << YAML::Key << "state_entries" << YAML::Value << contact_entries_;
    out << YAML::Key << "state_exits" << YAML::Value << contact_exits_;
    out << YAML::EndMap;
  }

  // The valid ToF estimates from the contact step to the retreat (the vault, not the floor of the approach),
  // each placed with the true pose of its stamp (the newest truth sample at most 20 ms older: the ToF frame is
  // stamped when it goes out, its pose measured one latency earlier) against the vault's normal there.
  void writeNormalErrors(YAML::Emitter& out) {
    const double from = stepWindow("contact").first;
    const double retreat = from >= 0.0 ? stepWindow("retreat", from).first : -1.0;
    const double to = retreat >= 0.0 ? retreat : spec_.duration_s;
    double sum = 0.0, worst = 0.0;
    int n = 0;
    // <name>_normals.csv: each estimate placed in the world (the report's vault figure)
    std::ofstream csv(results_dir_ + "/" + spec_.name + "_normals.csv");
    csv << "t,px,py,pz,nx,ny,nz,true_nx,true_ny,true_nz,error_deg\n" << std::setprecision(9);
    for (const SurfaceSeen& e : surface_estimates_) {
      if (from < 0.0 || e.t_s < from || e.t_s > to) continue;
      auto it = samples_.upper_bound(ros::Time(e.t_s));
      if (it == samples_.begin()) continue;
      --it;
      if (!it->second.have_odometry || e.t_s - it->first.toSec() > 0.02) continue;
      const auto& pose = it->second.odometry.pose.pose;
      const PlacedNormal placed = placeNormalEstimate(
          Vector3(pose.position.x, pose.position.y, pose.position.z),
          Quaternion(pose.orientation.w, pose.orientation.x, pose.orientation.y, pose.orientation.z).normalized(),
          e.normal_T, e.point_T, spec_.surface_cylinder, vehicle_);
      const Vector3 &p_W = placed.point_W, &n_W = placed.normal_W, &true_W = placed.true_W;
      const double err = placed.error_rad;
      csv << e.t_s << ',' << p_W.x() << ',' << p_W.y() << ',' << p_W.z() << ',' << n_W.x() << ',' << n_W.y() << ','
          << n_W.z() << ',' << true_W.x() << ',' << true_W.y() << ',' << true_W.z() << ',' << err * 180.0 / M_PI
          << '\n';
      sum += err;
      worst = std::max(worst, err);
      ++n;
    }
    out << YAML::Key << "normal_estimates" << YAML::Value << n;
    out << YAML::Key << "normal_error_mean_deg" << YAML::Value << (n > 0 ? sum / n * 180.0 / M_PI : -1.0);
    out << YAML::Key << "normal_error_worst_deg" << YAML::Value << (n > 0 ? worst * 180.0 / M_PI : -1.0);
  }

  VehicleModel vehicle_;
  ExperimentSpec spec_;
  ImpedancePreset preset_;
  Vector6 stiffness_B_ = Vector6::Zero();  // K~ [N/m; N m/rad]
  std::unique_ptr<ExperimentRecorder> recorder_;
  Quaternion reference_q_;
  std::string results_dir_;
  ros::Publisher pose_pub_;
  ros::Subscriber truth_sub_, external_sub_, estimate_sub_, setpoint_sub_, actuators_sub_, diag_sub_, disturbance_sub_,
      model_error_sub_, contact_wrench_sub_, contact_state_sub_, planner_status_sub_, stack_odometry_sub_, surface_sub_,
      ndt_points_sub_, ndt_map_sub_;
  std::unique_ptr<ForceEvalRecording> force_eval_;
  NdtField ndt_field_;
  std::vector<NdtReadingRecord> ndt_readings_;
  sensor_msgs::Image::ConstPtr ndt_map_;
  std::vector<ContactSample> contact_samples_;
  std::map<ros::Time, Vector3> stack_positions_;  // the stack's odometry (mission runs only)
  struct SurfaceSeen {
    double t_s;
    Vector3 normal_T, point_T;
  };
  double next_progress_s_ = 10.0;                      // [s] sim time of the next progress line
  std::vector<SurfaceSeen> surface_estimates_;         // valid ToF estimates (servoing runs only)
  std::vector<std::pair<double, std::string>> steps_;  // (stamp, step) at each change
  double law_push_n_per_m_ = 0.0;                      // [N/m] m*_z K~_z
  unsigned contact_entries_ = 0, contact_exits_ = 0;
  bool planner_aborted_ = false;
  std::map<ros::Time, Joined> samples_;
  ros::WallTime finish_wall_;
  long unmatched_ = 0, missing_odometry_ = 0, missing_external_ = 0, missing_estimate_ = 0;
  long missed_steps_ = 0;
  long surface_estimates_late_ = 0;  // the plant's: clouds whose surface estimate did not come in time
  long planner_late_ = 0;            // the plant's: samples whose planner/progress did not come in time
  double limit_since_ = -1.0, longest_limit_s_ = 0.0;
  bool done_ = false;
  std::string result_;
};

// In the manager, so the 250 Hz streams arrive by pointer and none is dropped however far the recording lags
// behind the lockstep chain. Publishes the results path on experiment/done (latched) when finished.
class ExperimentRecorderNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    done_pub_ = nh.advertise<std_msgs::String>("experiment/done", 1, true);
    try {
      recording_ = std::make_unique<ExperimentRecording>(nh, getPrivateNodeHandle());
    } catch (const std::exception& e) {
      NODELET_FATAL("experiment_recorder: %s", e.what());
      publishDone(std::string("error: ") + e.what());
      return;
    }
    timer_ = nh.createWallTimer(ros::WallDuration(0.05), [this](const ros::WallTimerEvent&) {
      if (published_) return;
      try {
        if (recording_->poll()) publishDone(recording_->result());
      } catch (const std::exception& e) {
        NODELET_FATAL("experiment_recorder: %s", e.what());
        publishDone(std::string("error: ") + e.what());
      }
    });
  }

  void publishDone(const std::string& text) {
    std_msgs::String m;
    m.data = text;
    done_pub_.publish(m);
    published_ = true;
  }

  std::unique_ptr<ExperimentRecording> recording_;
  ros::Publisher done_pub_;
  ros::WallTimer timer_;
  bool published_ = false;
};

}  // namespace omav_inspection

PLUGINLIB_EXPORT_CLASS(omav_inspection::ExperimentRecorderNodelet, nodelet::Nodelet)
