// SPDX-License-Identifier: BSD-3-Clause
// The MuJoCo plant as a nodelet: publishes /clock, odometry, ToF points and ground truth, applies
// command/actuators. In lockstep mode it waits, after each odometry sample, for the actuators stamped for it.
#include <diagnostic_updater/diagnostic_updater.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <rosgraph_msgs/Clock.h>
#include <yaml-cpp/yaml.h>

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>

#include "omav_inspection/ApplyDisturbance.h"
#include "omav_inspection/common/yaml_reader.h"
#include "omav_inspection/experiments/experiment.h"
#include "omav_inspection/sim/plant_sim.h"
#include "omav_inspection/sim/scene.h"
#include "omav_inspection/sim/tof_raycaster.h"
#include "param_loader.h"
#include "plant_publishers.h"
#include "ros_conversions.h"

namespace omav_inspection {

class PlantSimNodelet : public nodelet::Nodelet {
 public:
  ~PlantSimNodelet() override {
    running_ = false;
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
  }

 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    diagnostics_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());
    diagnostics_->setHardwareID("plant_sim");
    diagnostics_->add("plant", this, &PlantSimNodelet::diagnose);
    diagnostics_timer_ =
        nh.createWallTimer(ros::WallDuration(0.5), [this](const ros::WallTimerEvent&) { diagnostics_->update(); });
    try {
      loadParams(pnh);
    } catch (const std::exception& e) {
      NODELET_FATAL("plant_sim: refusing to start: %s", e.what());
      refused_ = true;
      return;
    }
    clock_pub_ = nh.advertise<rosgraph_msgs::Clock>("/clock", 1);
    publishers_ = std::make_unique<PlantPublishers>(nh);
    actuators_sub_ =
        nh.subscribe("command/actuators", 1, &PlantSimNodelet::onActuators, this, ros::TransportHints().tcpNoDelay());
    disturbance_srv_ = nh.advertiseService("apply_disturbance", &PlantSimNodelet::onApplyDisturbance, this);
    running_ = true;
    thread_ = std::thread(&PlantSimNodelet::run, this);
    NODELET_INFO("plant_sim: scene '%s', %s mode, %.0f Hz odometry, physics dt %.4f s", scene_name_.c_str(),
                 lockstep_ ? "lockstep" : "realtime", sim_->params().odometry_rate_hz, sim_->physicsDt());
  }

  // ~vehicle_config, ~arm_pitch_deg (optional), ~plant_config, ~scene and ~scenes_dir, ~experiment and
  // ~experiments_dir (optional: scene, estimation, model errors and the pinned pulls), ~mode, ~estimation,
  // ~seed, ~lockstep_timeout_s, ~publish_tof, ~min_truth_subscribers (defaults in sim.launch).
  void loadParams(ros::NodeHandle& pnh) {
    ParamLoader params(pnh);
    const std::string plant_config = params.required<std::string>("plant_config", "path to plant.yaml");
    std::string scene = params.optional<std::string>("scene", "");
    const std::string scenes_dir = params.optional<std::string>("scenes_dir", ".");
    const std::string experiment = params.optional<std::string>("experiment", "");
    const std::string experiments_dir = params.optional<std::string>("experiments_dir", ".");
    const std::string mode = params.optional<std::string>("mode", "lockstep");
    std::string estimation = params.optional<std::string>("estimation", "");
    lockstep_timeout_s_ = params.optional("lockstep_timeout_s", 5.0);
    publish_tof_ = params.optional("publish_tof", true);
    min_truth_subscribers_ = params.optional("min_truth_subscribers", 0);  // experiments: wait for the recorder
    const bool seed_given = params.has("seed");
    const int seed = params.optional("seed", 0);
    if (mode != "lockstep" && mode != "realtime") params.refuse("mode", "= '" + mode + "' (lockstep|realtime)");
    if (!(lockstep_timeout_s_ > 0.0)) params.refuse("lockstep_timeout_s", "must be > 0");
    const VehicleModel vehicle =
        loadVehicle(params, /*reads_experiment=*/true);  // throws the parameter problems collected so far
    lockstep_ = (mode == "lockstep");
    std::unique_ptr<ExperimentSpec> spec;
    if (!experiment.empty()) {  // an experiment names its scene and estimation mode
      spec = std::make_unique<ExperimentSpec>(loadExperiment(experiment, experiments_dir, vehicle.tool_length_m));
      checkArmPitch(*spec, vehicle);
      scene = spec->scene;
    }
    if (scene.empty()) throw std::invalid_argument("parameter ~scene is missing (and no ~experiment names one)");

    YAML::Node plant_yaml = loadYamlFile(plant_config, "plant config");
    if (!experiment.empty()) {
      const std::string overrides = experimentPlantOverrides(experiment, experiments_dir);
      if (!overrides.empty()) mergeYamlInto(plant_yaml, YAML::Load(overrides));
    }
    if (estimation.empty() && spec) estimation = spec->estimation;
    if (!estimation.empty()) plant_yaml["odometry"]["mode"] = estimation;
    if (seed_given) plant_yaml["physics"]["seed"] = seed;
    const PlantParams plant =
        plantParamsFromYaml(plant_yaml, plant_config + (experiment.empty() ? "" : " + " + experiment));
    const Scene scene_spec = loadScene(resolveConfigPath(scene, scenes_dir));
    scene_name_ = scene_spec.name;
    sim_ = std::make_unique<PlantSim>(vehicle, plant, scene_spec);
    tof_ = std::make_unique<TofRaycaster>(plant.tof, plant.seed + 17);
    if (spec) {
      for (const PullSpec& p : spec->pulls) {
        Disturbance d;
        d.force = p.force_B_n;
        d.at_tool_tip = true;
        d.frame = Disturbance::kBody;
        d.start_s = p.start_s;
        d.ramp_s = p.ramp_s;
        d.hold_s = p.hold_s;
        scripted_.push_back(d);
      }
    }
    for (const Disturbance& d : scripted_) sim_->addDisturbance(d);
  }

  void onActuators(const Actuators::ConstPtr& msg) {
    ActuatorState command;
    std::string why;
    if (!fromMsg(*msg, &command, &why)) {
      ++dropped_actuators_;
      NODELET_WARN_THROTTLE(1.0, "plant_sim: dropped actuator command: %s", why.c_str());
      return;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      pending_ = command;
      pending_stamp_ = msg->header.stamp;
      have_pending_ = true;
    }
    cv_.notify_all();
  }

  bool onApplyDisturbance(ApplyDisturbance::Request& req, ApplyDisturbance::Response& res) {
    Disturbance d;
    d.force = Vector3(req.force.x, req.force.y, req.force.z);
    d.torque = Vector3(req.torque.x, req.torque.y, req.torque.z);
    d.at_tool_tip = req.at_tool_tip;
    d.point_B = Vector3(req.point.x, req.point.y, req.point.z);
    d.frame = req.frame == kWorldFrame ? Disturbance::kWorld : Disturbance::kBody;
    d.ramp_s = req.ramp_s;
    d.hold_s = req.duration_s;
    if ((req.frame != kWorldFrame && req.frame != kBodyFrame) || !d.force.allFinite() || !d.torque.allFinite() ||
        !d.point_B.allFinite() || !(req.ramp_s >= 0.0) || !(req.duration_s > 0.0) || !(req.start_delay_s >= 0.0)) {
      res.success = false;
      res.message =
          "refused: frame must be base_link|world, values finite, ramp_s >= 0, duration_s > 0, start_delay_s >= 0";
      return true;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    d.start_s = sim_time_s_.load() + req.start_delay_s;
    requested_.push_back(d);
    res.success = true;
    res.message = "scheduled at t = " + std::to_string(d.start_s) + " s";
    return true;
  }

  // One odometry sample: publish everything for time t, then get the command for it, then step.
  void run() {
    const double sample_s = 1.0 / sim_->params().odometry_rate_hz;
    sim_->step(sample_s);  // first sample at t = one period: ROS treats time 0 as "unset"
    const ros::WallTime wall_start = ros::WallTime::now();
    const double t_start = sim_->time();
    double next_tof_s = 0.0;
    bool first = true;
    while (running_ && ros::ok()) {
      const ros::Time stamp(sim_->time());
      rosgraph_msgs::Clock clock;
      clock.clock = stamp;
      clock_pub_.publish(clock);
      addRequestedDisturbances();
      publishers_->publishState(*sim_, stamp);
      if (publish_tof_ && sim_->time() >= next_tof_s) {
        Vector3 p_WC;
        Matrix3 R_WC;
        sim_->tofPose_W(p_WC, R_WC);
        tof_->cast(sim_->model(), sim_->data(), sim_->vehicleBodyId(), p_WC, R_WC);
        publishers_->publishTof(*tof_, stamp);
        next_tof_s = sim_->time() + 1.0 / sim_->params().tof.rate_hz;
      }
      if (lockstep_) {
        if (!waitForCommand(stamp, first)) continue;  // startup: keep re-publishing the first sample
        if (first && publishers_->truthSubscribers() < min_truth_subscribers_) {
          ros::WallDuration(0.01).sleep();  // a recorder is still loading: do not start without it
          continue;
        }
      } else {
        std::lock_guard<std::mutex> lock(mutex_);
        if (have_pending_) sim_->setCommand(pending_);
        have_pending_ = false;
        ros::WallTime::sleepUntil(wall_start + ros::WallDuration(sim_->time() - t_start));
      }
      first = false;
      sim_->step(sample_s);
      sim_time_s_ = sim_->time();
      ++samples_;
    }
  }

  // Lockstep: the actuators stamped `stamp`. At startup the stack may not be up yet: wait (re-publishing)
  // without counting misses; afterwards a timeout is a missed step and the previous command stays.
  bool waitForCommand(const ros::Time& stamp, bool startup) {
    std::unique_lock<std::mutex> lock(mutex_);
    const double timeout_s = startup ? 0.5 : lockstep_timeout_s_;
    const bool got = cv_.wait_for(lock, std::chrono::duration<double>(timeout_s),
                                  [&] { return !running_ || (have_pending_ && pending_stamp_ == stamp); });
    if (!running_) return false;
    if (got) {
      sim_->setCommand(pending_);
      have_pending_ = false;
      return true;
    }
    if (startup) return false;
    ++missed_steps_;
    NODELET_ERROR_THROTTLE(1.0, "plant_sim: lockstep: no actuators for t = %.3f s within %.1f s (%lu missed)",
                           stamp.toSec(), lockstep_timeout_s_, missed_steps_.load());
    return true;
  }

  void addRequestedDisturbances() {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const Disturbance& d : requested_) sim_->addDisturbance(d);
    requested_.clear();
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    if (!sim_) {
      if (refused_)
        stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "refused its parameters: inert (see the FATAL log)");
      else
        stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "starting: loading parameters");
      return;
    }
    if (missed_steps_ > 0)
      stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "lockstep steps missed");
    else if (dropped_actuators_ > 0)
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "dropped bad actuator commands");
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "ok");
    stat.add("missed_steps", missed_steps_.load());
    stat.add("dropped_actuators", dropped_actuators_.load());
    stat.add("samples", samples_.load());
    stat.add("mode", lockstep_ ? "lockstep" : "realtime");
  }

  std::atomic<bool> refused_{false};  // parameters refused at load: inert
  std::unique_ptr<PlantSim> sim_;
  std::unique_ptr<TofRaycaster> tof_;
  std::unique_ptr<PlantPublishers> publishers_;
  std::unique_ptr<diagnostic_updater::Updater> diagnostics_;
  ros::WallTimer diagnostics_timer_;
  ros::Publisher clock_pub_;
  ros::Subscriber actuators_sub_;
  ros::ServiceServer disturbance_srv_;
  std::string scene_name_;
  bool lockstep_ = true;
  bool publish_tof_ = true;
  double lockstep_timeout_s_ = 5.0;
  int min_truth_subscribers_ = 0;
  std::vector<Disturbance> scripted_, requested_;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<double> sim_time_s_{0.0};  // [s] for the service thread; PlantSim itself is used by run() only
  std::mutex mutex_;
  std::condition_variable cv_;
  ActuatorState pending_;
  ros::Time pending_stamp_;
  bool have_pending_ = false;
  std::atomic<unsigned long> missed_steps_{0}, dropped_actuators_{0}, samples_{0};
};

}  // namespace omav_inspection

PLUGINLIB_EXPORT_CLASS(omav_inspection::PlantSimNodelet, nodelet::Nodelet)
