// SPDX-License-Identifier: BSD-3-Clause
// The MuJoCo plant as a nodelet: publishes /clock, odometry, ToF points and ground truth, applies
// command/actuators. In lockstep mode it waits, after each odometry sample, for the actuators stamped for it, and
// for what the nodelets beside the chain make (the surface estimate of each ToF cloud, the planner's progress
// through the odometry) before the samples that could use it.
#include <diagnostic_updater/diagnostic_updater.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <rosgraph_msgs/Clock.h>
#include <std_msgs/Header.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "chain_queue.h"
#include "omav_inspection/ApplyDisturbance.h"
#include "omav_inspection/NdtMeasurement.h"
#include "omav_inspection/SetRotorFailed.h"
#include "omav_inspection/SurfaceEstimate.h"
#include "omav_inspection/common/yaml_reader.h"
#include "omav_inspection/experiments/experiment.h"
#include "omav_inspection/sim/force_sensor.h"
#include "omav_inspection/sim/mjcf_builder.h"
#include "omav_inspection/sim/ndt_sensor.h"
#include "omav_inspection/sim/plant_sim.h"
#include "omav_inspection/sim/scene.h"
#include "omav_inspection/sim/tof_camera_thread.h"
#include "param_loader.h"
#include "plant_publishers.h"
#include "ros_conversions.h"

namespace omav_inspection {

class PlantSimNodelet : public nodelet::Nodelet {
 public:
  ~PlantSimNodelet() override {
    {
      std::lock_guard<std::mutex> lock(mutex_);  // a waiting run() cannot miss it between predicate and sleep
      running_ = false;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
    // Its chain-queue subscriptions before the members their callbacks use (chain_queue.h, "Lifetime"): nobody
    // serves the adopted queues once this thread is joined, but nothing else should depend on that.
    actuators_sub_.shutdown();
    surface_.sub.shutdown();
    planner_.sub.shutdown();
  }

 private:
  // Lockstep: a nodelet beside the chain whose answers the plant awaits (what it answers, in order: a cloud, an
  // odometry sample), and how late they may come.
  struct BesideTheChain {
    BesideTheChain(const char* what_, const char* param_, double wait_s_)
        : what(what_), param(param_), wait_s(wait_s_) {}
    const char* what;   // for the log
    const char* param;  // ~<param>: wait_s
    double wait_s;      // [s] of sim time
    ros::Subscriber sub;
    std::deque<std::pair<ros::Time, ros::Time>> awaiting;  // (published at, the stamp to be answered): run() only
    ros::Time newest;                                      // the newest answer, under mutex_
    std::optional<ros::Time> stalled_at;                   // timed out with `newest` this: under mutex_
    std::atomic<unsigned long> late{0};
  };

  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    diagnostics_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());
    diagnostics_->setHardwareID("plant_sim");
    diagnostics_->add("plant", this, &PlantSimNodelet::diagnose);
    try {
      loadParams(pnh);
    } catch (const std::exception& e) {
      NODELET_FATAL("plant_sim: refusing to start: %s", e.what());
      refused_ = true;
      startDiagnostics(nh);  // reports the refusal
      return;
    }
    // The real /clock, whatever this nodelet's loader or the process remap it to (stack.launch, sim.launch): a
    // handle's own remapping wins over the process's.
    clock_pub_ = ros::NodeHandle("", {{"/clock", "/clock"}}).advertise<rosgraph_msgs::Clock>("/clock", 1);
    // Whether roscpp's own clock update hears it (publishClock): it is resolved with the process's remappings.
    process_hears_clock_ = ros::names::resolve("/clock") == "/clock";
    publishers_ = std::make_unique<PlantPublishers>(nh);
    ndt_pub_ = nh.advertise<NdtMeasurement>("ndt/measurement", 20);
    force_pub_ = nh.advertise<geometry_msgs::WrenchStamped>("force_sensor/wrench", 100);
    if (lockstep_) {
      // The chain, and what runs beside it per sample, run on this plant's thread while it waits for each sample's
      // actuators and for the answers it awaits (chain_queue.h).
      chain_ = ChainQueue::acquire(ChainQueue::kControl);
      beside_ = ChainQueue::acquire(ChainQueue::kBeside);
      chain_adoption_ = chain_->adopt();
      beside_adoption_ = beside_->adopt();
      actuators_sub_ = chain_->handle(nh).subscribe("command/actuators", 1, &PlantSimNodelet::onActuators, this,
                                                    ros::TransportHints().tcpNoDelay());
    } else {
      actuators_sub_ =
          nh.subscribe("command/actuators", 1, &PlantSimNodelet::onActuators, this, ros::TransportHints().tcpNoDelay());
    }
    if (lockstep_ && publish_tof_)
      surface_.sub = beside_->handle(nh).subscribe<SurfaceEstimate>(
          "surface/estimate", 10, [this](const SurfaceEstimate::ConstPtr& m) { answered(surface_, m->header.stamp); },
          ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
    if (lockstep_)
      planner_.sub = beside_->handle(nh).subscribe<std_msgs::Header>(
          "planner/progress", 10, [this](const std_msgs::Header::ConstPtr& m) { answered(planner_, m->stamp); },
          ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
    disturbance_srv_ = nh.advertiseService("apply_disturbance", &PlantSimNodelet::onApplyDisturbance, this);
    rotor_srv_ = pnh.advertiseService("fail_rotor", &PlantSimNodelet::onFailRotor, this);
    running_ = true;
    thread_ = std::thread(&PlantSimNodelet::run, this);
    startDiagnostics(nh);  // only now: the timer's thread would read what onInit() still builds
    NODELET_INFO("plant_sim: scene '%s', %s start, %s mode, %.0f Hz odometry %.1f ms late, physics dt %.4f s",
                 scene_name_.c_str(), start_.c_str(), lockstep_ ? "lockstep" : "realtime",
                 sim_->params().odometry_rate_hz, 1e3 * static_cast<double>(latency_steps_) * sim_->physicsDt(),
                 sim_->physicsDt());
  }

  // ~vehicle_config, ~arm_pitch_deg (optional), ~plant_config, ~scene and ~scenes_dir, ~experiment and
  // ~experiments_dir (optional: scene, estimation, model errors and the pinned pulls), ~mode, ~estimation,
  // ~seed, ~lockstep_timeout_s, ~lockstep_surface_wait_s, ~lockstep_planner_wait_s (defaults here),
  // ~publish_tof, ~min_truth_subscribers, ~min_odometry_subscribers, ~lockstep_waits_for (defaults in sim.launch).
  void loadParams(ros::NodeHandle& pnh) {
    ParamLoader params(pnh);
    const std::string plant_config = params.required<std::string>("plant_config", "path to plant.yaml");
    std::string scene = params.optional<std::string>("scene", "");
    const std::string scenes_dir = params.optional<std::string>("scenes_dir", ".");
    const std::string experiment = params.optional<std::string>("experiment", "");
    const std::string experiments_dir = params.optional<std::string>("experiments_dir", ".");
    const std::string mode = params.optional<std::string>("mode", "lockstep");
    std::string start = params.optional<std::string>("start", "hover");  // an experiment's own `start` wins
    std::string estimation = params.optional<std::string>("estimation", "");
    lockstep_timeout_s_ = params.optional("lockstep_timeout_s", 5.0);
    // [-] lockstep at most this many times real time (0: as fast as the stack): a person watching rviz, whose
    // software rendering cannot follow a run at 30x (rviz_screenshot).
    lockstep_max_rtf_ = params.optional("lockstep_max_real_time_factor", 0.0);
    // [s] of sim time: lockstep, a cloud's surface estimate is awaited before anything is published this long
    // after the cloud. 0.04 s is within the planner's ~estimate_lag_s (0.05 s; odometry stamps are older still by
    // the latency), so the planner's update at t sees every estimate of a cloud up to t - 0.05 s however slow the
    // machine is; and the surface estimator never has more than two clouds waiting (its queue: none is dropped).
    surface_.wait_s = params.optional(surface_.param, surface_.wait_s);
    // [s] of sim time: lockstep, the planner's planner/progress for an odometry sample is awaited before anything
    // is published this long after the sample. 0.03 s is well within the planner's start_delay_s (0.1 s, the
    // odometry latency of 0.01 s less): the trajectory and tare of an update are in before the controller flies
    // them; and it keeps at most 8 samples waiting at the planner, below its odometry queue of 10 (none dropped).
    planner_.wait_s = params.optional(planner_.param, planner_.wait_s);
    publish_tof_ = params.optional("publish_tof", true);
    min_truth_subscribers_ = params.optional("min_truth_subscribers", 0);        // experiments: wait for the recorder
    min_odometry_subscribers_ = params.optional("min_odometry_subscribers", 0);  // lockstep: other processes
    lockstep_waits_for_ = params.optional("lockstep_waits_for", std::vector<std::string>{});  // nodelets
    const bool seed_given = params.has("seed");
    const int seed = params.optional("seed", 0);
    if (mode != "lockstep" && mode != "realtime") params.refuse("mode", "= '" + mode + "' (lockstep|realtime)");
    if (start != "hover" && start != "ground") params.refuse("start", "= '" + start + "' (hover|ground)");
    if (!(lockstep_timeout_s_ > 0.0)) params.refuse("lockstep_timeout_s", "must be > 0");
    if (!(lockstep_max_rtf_ >= 0.0 && std::isfinite(lockstep_max_rtf_)))
      params.refuse("lockstep_max_real_time_factor", "= " + std::to_string(lockstep_max_rtf_) + " must be >= 0");
    for (const auto* b : {&surface_, &planner_})
      if (!(b->wait_s >= 0.0 && b->wait_s <= 0.5))
        params.refuse(b->param, "= " + std::to_string(b->wait_s) + " is not in [0, 0.5] s");
    const VehicleModel vehicle =
        loadVehicle(params, /*reads_experiment=*/true);  // throws the parameter problems collected so far
    lockstep_ = (mode == "lockstep");
    std::unique_ptr<ExperimentSpec> spec;
    if (!experiment.empty()) {  // an experiment names its scene and estimation mode
      spec = std::make_unique<ExperimentSpec>(loadExperiment(experiment, experiments_dir, vehicle.tool_length_m));
      checkArmPitch(*spec, vehicle);
      scene = spec->scene;
      start = spec->start == ExperimentSpec::Start::kGround ? "ground" : "hover";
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
    if (start == "ground") {  // landed below the scene's start, rotors at idle, tilts 0
      if (!scene_spec.ground)
        throw std::invalid_argument("start = ground, but scene '" + scene_spec.name + "' has none");
      if (vehicle.toolTip_B().z() < -kLandingGearHeight_m)
        throw std::invalid_argument("start = ground: at this arm pitch the tool tip hangs below the landing gear");
      ActuatorState idle;
      idle.rotor_speed_rad_s.setConstant(vehicle.rotor_speed_min_rad_s);
      sim_->reset(Vector3(scene_spec.start_position_W_m.x(), scene_spec.start_position_W_m.y(), kLandingGearHeight_m),
                  scene_spec.start_yaw_rad, idle);
    }
    start_ = start;
    if (publish_tof_) tof_ = std::make_unique<TofCameraThread>(plant.tof, plant.seed + 17, sim_->model());
    if (!scene_spec.force_sensor.surface.empty()) {  // the wall's force sensor (the force evaluation)
      force_sensor_ = std::make_unique<ForceSensor>(scene_spec.force_sensor, sim_->physicsDt(), plant.seed + 31);
      force_surface_ = sim_->surfaceGeomId(scene_spec.force_sensor.surface);
    }
    if (scene_spec.ndt_field.present)  // the specimen's corrosion field under the tool's electrode
      ndt_ = std::make_unique<NdtSensor>(plant.ndt_sensor, scene_spec.ndt_field, plant.seed + 29);
    vehicle_ = vehicle;
    const double period_steps = 1.0 / (plant.odometry_rate_hz * sim_->physicsDt());
    period_steps_ = std::lround(period_steps);
    if (std::abs(period_steps - static_cast<double>(period_steps_)) > 1e-6 || period_steps_ < 1)
      throw std::invalid_argument("odometry.rate_hz = " + std::to_string(plant.odometry_rate_hz) +
                                  " is not a whole number of physics steps of " + std::to_string(sim_->physicsDt()) +
                                  " s");
    latency_steps_ = std::lround(plant.odometry_noise.latency_s() / sim_->physicsDt());
    in_flight_.reserve(static_cast<std::size_t>(latency_steps_ / period_steps_ + 2));
    if (spec) {
      for (std::size_t i = 0; i < spec->pulls.size(); ++i) {
        const PullSpec& p = spec->pulls[i];
        Disturbance d;
        d.at_tool_tip = true;
        if (p.rope) {  // a person with a rope, standing where the pull points at the reference pose
          d.frame = Disturbance::kRope;
          d.anchor_W = ropeAnchor_W(*spec, p, vehicle);
          d.tension_n = p.force_B_n.norm();
          d.tremor_rms_n = p.tremor_rms_n;
          d.tremor_seed = plant.seed * 1000 + i;  // one hand per pull, reproducible per run seed
        } else {                                  // the law checks: noise-free, fixed in base_link
          d.force = p.force_B_n;
          d.frame = Disturbance::kBody;
        }
        d.start_s = p.start_s;
        d.ramp_s = p.ramp_s;
        d.hold_s = p.hold_s;
        scripted_.push_back(d);
      }
    }
    for (const Disturbance& d : scripted_) sim_->addDisturbance(d);
    if (spec && spec->rotor_failure.rotor >= 0) {  // the experiment's rotor failure (the stack is told separately)
      sim_->failRotor(spec->rotor_failure.rotor, spec->rotor_failure.at_s);
      NODELET_INFO("plant_sim: rotor %d fails at t = %.3f s", spec->rotor_failure.rotor, spec->rotor_failure.at_s);
    }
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

  // Lockstep: what a nodelet beside the chain answered (the newest stamp: it covers every older one).
  void answered(BesideTheChain& b, const ros::Time& stamp) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      b.newest = std::max(b.newest, stamp);
    }
    cv_.notify_all();
  }

  // Lockstep: waits up to ~lockstep_timeout_s of wall time for `pred` (under mutex_, held by `lock`), serving on
  // this thread meanwhile the queue its answer comes through (`wait_on`, up to `slice` for a first callback each
  // round) and, if given, what has queued on `also` (chain_queue.h).
  template <typename Pred>
  bool waitServing(std::unique_lock<std::mutex>& lock, ChainQueue& wait_on, ros::WallDuration slice, ChainQueue* also,
                   Pred pred) {
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                               std::chrono::duration<double>(lockstep_timeout_s_));
    while (!pred()) {
      if (std::chrono::steady_clock::now() >= deadline) return false;
      lock.unlock();
      wait_on.serve(slice);
      if (also != nullptr) also->serve(ros::WallDuration(0.0));
      lock.lock();
    }
    return true;
  }

  // Lockstep, before the sample at `now` goes out: the answers to what went out at least b.wait_s before are in
  // (that of a stamp or of a later one: a surface estimator behind drops the oldest cloud), when that nodelet
  // runs. An answer that does not come within ~lockstep_timeout_s is counted (b.late, once per stall), and
  // nothing more is waited for from that nodelet until it answers again: a stalled nodelet costs one timeout,
  // not one per sample.
  void await(BesideTheChain& b, const ros::Time& now) {
    while (!b.awaiting.empty() && (now - b.awaiting.front().first).toSec() >= b.wait_s - 1e-9) {
      const ros::Time stamp = b.awaiting.front().second;
      b.awaiting.pop_front();
      if (b.sub.getNumPublishers() == 0) continue;  // not running (or it refused to start)
      std::unique_lock<std::mutex> lock(mutex_);
      if (b.stalled_at && b.newest == *b.stalled_at) continue;  // no answer since it stalled
      b.stalled_at.reset();
      if (waitServing(lock, *beside_, ros::WallDuration(0.001), nullptr,
                      [&] { return !running_ || !ros::ok() || b.newest >= stamp; }))
        continue;
      b.stalled_at = b.newest;
      ++b.late;
      NODELET_ERROR("plant_sim: lockstep: no %s for t = %.3f s within %.1f s: not waited for until it answers again",
                    b.what, stamp.toSec(), lockstep_timeout_s_);
    }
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

  // Lockstep start-up, the one place the chain's start is handled: the first sample goes out only once the
  // stack is wired — every nodelet named in ~lockstep_waits_for has set its ~wired parameter (after
  // subscribing to odometry, last of its topics), odometry has ~min_odometry_subscribers connections (other
  // processes: roscpp counts all subscribers of one process as one) — and the recorders listen. Every sample
  // is then published exactly once: the stack drops a repeated stamp.
  bool chainWired(std::string* waiting) {
    ros::NodeHandle nh = getNodeHandle();
    for (const std::string& name : lockstep_waits_for_) {
      bool wired = false;
      if (!nh.getParam(name + "/wired", wired) || !wired) {
        *waiting = name;
        return false;
      }
    }
    if (publishers_->odometrySubscribers() < min_odometry_subscribers_) {
      *waiting = "odometry subscribers";
      return false;
    }
    if (publishers_->truthSubscribers() < min_truth_subscribers_) {
      *waiting = "ground-truth subscribers";
      return false;
    }
    return true;
  }

  // The nodelets of this process check stamps against ros::Time::now(), which roscpp sets from /clock on its
  // internal queue's thread, a thread wake-up (and here a sleep) after each /clock: waiting for that was most of a
  // lockstep sample's wall time (bench/chain_bench.py). sim.launch therefore remaps the manager's own /clock
  // subscription away, and the plant sets the process's clock itself as it publishes /clock (the other processes
  // follow /clock). Where the process still hears /clock (a test's manager), the plant waits until the process's
  // clock shows the sample's time, as before (1 s of wall time at most, counted: clock_lags): roscpp's update sets
  // whatever it is given, so a late one for t landing after the plant's own t + 4 ms would turn time back.
  void publishClock(const ros::Time& now) {
    rosgraph_msgs::Clock clock;
    clock.clock = now;
    clock_pub_.publish(clock);
    if (!process_hears_clock_) {
      if (ros::Time::isSimTime()) ros::Time::setNow(now);  // setNow would turn a wall-clock process to sim time
      return;
    }
    const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(1.0);
    while (running_ && ros::Time::now() < now && ros::WallTime::now() < until) ros::WallDuration(2e-5).sleep();
    if (ros::Time::now() < now) ++clock_lags_;
  }

  bool waitForListeners() {
    const ros::WallTime start = ros::WallTime::now();
    ros::WallTime next_report = start + ros::WallDuration(5.0);
    std::string waiting;
    while (running_ && ros::ok()) {
      if (chainWired(&waiting)) return true;
      if (ros::WallTime::now() > next_report) {
        NODELET_WARN("plant_sim: lockstep waits for %s (%.0f s)", waiting.c_str(),
                     (ros::WallTime::now() - start).toSec());
        next_report += ros::WallDuration(5.0);
      }
      ros::WallDuration(0.005).sleep();
    }
    return false;
  }

  // Steps the plant to physics step `step` (>= the current one); with a force sensor one physics step at a time
  // (the same physics: PlantSim::step accumulates its target time), its samples kept for the next publish.
  void advanceTo(long step) {
    if (!force_sensor_) {
      if (step > sim_->stepCount()) sim_->step(static_cast<double>(step - sim_->stepCount()) * sim_->physicsDt());
      return;
    }
    while (sim_->stepCount() < step) {
      sim_->step(sim_->physicsDt());
      const auto sample = force_sensor_->afterStep(sim_->stepCount(), sim_->forceOnSurface_W(force_surface_));
      if (sample) force_samples_.push_back(*sample);
    }
  }

  // The force sensor's samples since the last sample went out, each stamped with its physics step's time, in the
  // sensor's axes (the world's: the wall is axis-aligned): the force the vehicle applies to the wall.
  void publishForceSamples() {
    for (const ForceSensor::Sample& f : force_samples_) {
      auto m = boost::make_shared<geometry_msgs::WrenchStamped>();
      m->header.stamp = ros::Time(f.t_s);
      m->header.frame_id = kWorldFrame;
      m->wrench.force.x = f.force_W.x(), m->wrench.force.y = f.force_W.y(), m->wrench.force.z = f.force_W.z();
      force_pub_.publish(m);
    }
    force_samples_.clear();
  }

  // The sample loop on whole physics steps. Odometry is measured every period (at step k P) and reaches the
  // stack the odometry latency later (at k P + L), stamped with its measurement time: at that moment the clock
  // shows k P + L, the plant publishes the sample, and (lockstep) waits for the actuators carrying the sample's
  // stamp before it steps on. Samples measured in between wait in a ring; with L = 0 each is published at once.
  void run() {
    const long period = period_steps_, latency = latency_steps_;
    advanceTo(period);  // first sample at t = one period: ROS treats time 0 as "unset"
    in_flight_.take(*sim_);
    long next_measure = 2 * period;
    if (!waitForListeners()) return;  // realtime too: never fly uncommanded while the stack loads
    wall_start_ = ros::WallTime::now();
    t_start_s_ = sim_->time();
    while (running_ && ros::ok()) {
      const long publish_at = in_flight_.empty() ? next_measure + latency : in_flight_.front().step + latency;
      advanceTo(std::min(next_measure, publish_at));
      if (sim_->stepCount() == next_measure) {
        in_flight_.take(*sim_);
        next_measure += period;
      }
      if (!in_flight_.empty() && sim_->stepCount() == in_flight_.front().step + latency) {
        publishSample(in_flight_.front().snapshot);
        in_flight_.pop();
      }
    }
  }

  // The clock shows now; the sample measured L ago goes out, then the command for it comes back.
  void publishSample(const PlantSnapshot& snap) {
    const ros::Time now(sim_->time());
    publishClock(now);
    addRequestedDisturbances();
    if (lockstep_) {
      await(surface_, now);
      await(planner_, now);
    }
    publishers_->publish(snap);
    if (lockstep_ && planner_.sub.getNumPublishers() > 0) planner_.awaiting.emplace_back(now, snap.stamp);
    if (ndt_) measureNdt(snap);
    if (force_sensor_) publishForceSamples();
    if (tof_) serveTof(now);
    if (lockstep_) {
      waitForCommand(snap.stamp);
      if (lockstep_max_rtf_ > 0.0)
        ros::WallTime::sleepUntil(wall_start_ + ros::WallDuration((sim_->time() - t_start_s_) / lockstep_max_rtf_));
    } else {
      std::lock_guard<std::mutex> lock(mutex_);
      if (have_pending_) sim_->setCommand(pending_);
      have_pending_ = false;
      ros::WallTime::sleepUntil(wall_start_ + ros::WallDuration(sim_->time() - t_start_s_));
    }
    sim_time_s_ = sim_->time();
    ++samples_;
  }

  // The ToF camera at the sample going out at `now` (the odometry first, as a camera's driver would): the frame in
  // flight once its latency has passed, then a new exposure when one is due (45 Hz on average, on samples), cast
  // on the camera's own thread meanwhile (tof_camera_thread.h); with latency_s 0 it goes out at once. Lockstep
  // awaits its surface estimate lockstep_surface_wait_s after the frame's stamp (its exposure), however late the
  // camera delivered it.
  void serveTof(const ros::Time& now) {
    if (tof_->inFlight() && sim_->time() >= tof_->dueAt_s() - 1e-9) deliverTof();
    if (!tof_->inFlight() && sim_->time() >= next_tof_s_) {
      Vector3 p_WC;
      Matrix3 R_WC;
      sim_->tofPose_W(p_WC, R_WC);
      tof_->expose(sim_->data(), sim_->vehicleBodyId(), p_WC, R_WC, now.toSec());
      next_tof_s_ = std::max(next_tof_s_ + 1.0 / tof_->params().rate_hz, sim_->time());
      if (tof_->params().latency_s <= 0.0) deliverTof();
    }
  }

  void deliverTof() {
    const ros::Time stamp(tof_->exposedAt_s());
    const bool sent = publishers_->publishTof(tof_->collect(), stamp);
    if (lockstep_ && sent && surface_.sub.getNumPublishers() > 0) surface_.awaiting.emplace_back(stamp, stamp);
  }

  // The NDT electrode at the sample's measurement time: where the tip sphere touches (its centre + its radius along
  // z_t, true pose) and the true normal force on it (-f_z of the tool's contact force). A reading, when the sensor
  // gives one, goes out on ndt/measurement stamped with that time.
  void measureNdt(const PlantSnapshot& snap) {
    const Matrix3 R_WB = snap.truth.q_WB.normalized().toRotationMatrix();
    const Vector3 z_W = R_WB * vehicle_.R_BT().col(2);
    const Vector3 tip_W = snap.truth.position_W + R_WB * vehicle_.toolTip_B() + vehicle_.tool_tip_radius_m * z_W;
    const std::optional<NdtReading> r = ndt_->update(snap.stamp.toSec(), tip_W, -snap.contact_T.z());
    if (!r) return;
    auto m = boost::make_shared<NdtMeasurement>();
    m->header.stamp = snap.stamp;
    m->header.frame_id = kToolFrame;
    m->potential_mv = r->potential_mv;
    m->resistance_kohm = r->resistance_kohm;
    ndt_pub_.publish(m);
    ++ndt_readings_;
  }

  // Lockstep: the actuators stamped `stamp`. A timeout is a missed step: the previous command stays.
  // The chain's callbacks (the estimator's, the controller's, the allocator's, then this plant's onActuators) run
  // here, on this thread, as each stage queues the next (chain_queue.h): no thread wakes up for a sample.
  void waitForCommand(const ros::Time& stamp) {
    std::unique_lock<std::mutex> lock(mutex_);
    waitServing(lock, *chain_, ros::WallDuration(0.005), beside_.get(),
                [&] { return !running_ || !ros::ok() || (have_pending_ && pending_stamp_ == stamp); });
    const bool got = have_pending_ && pending_stamp_ == stamp;
    if (!running_) return;
    if (got) {
      sim_->setCommand(pending_);
      have_pending_ = false;
      return;
    }
    ++missed_steps_;
    // Throttled on wall time: the *_THROTTLE macros count ROS time, which barely moves while the chain is stuck.
    const ros::WallTime now = ros::WallTime::now();
    if (missed_steps_ == 1 || now - last_missed_report_ > ros::WallDuration(1.0)) {
      last_missed_report_ = now;
      NODELET_ERROR("plant_sim: lockstep: no actuators for t = %.3f s within %.1f s (%lu missed)", stamp.toSec(),
                    lockstep_timeout_s_, missed_steps_.load());
    }
  }

  // ~fail_rotor: the rotor stops (failed) or follows its command again, from the next physics step on.
  bool onFailRotor(SetRotorFailed::Request& req, SetRotorFailed::Response& res) {
    if (req.rotor < 0 || req.rotor >= kNumRotors) {
      res.success = false;
      res.message = "refused: rotor = " + std::to_string(req.rotor) + " is not a rotor index (0..11, 2 g + r)";
      return true;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    rotor_requests_.emplace_back(req.rotor, req.failed);
    res.success = true;
    res.message = "rotor " + std::to_string(req.rotor) + (req.failed ? " fails" : " restarts") +
                  " at t = " + std::to_string(sim_time_s_.load()) + " s";
    return true;
  }

  void addRequestedDisturbances() {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const Disturbance& d : requested_) sim_->addDisturbance(d);
    requested_.clear();
    for (const auto& [rotor, failed] : rotor_requests_) {
      if (failed)
        sim_->failRotor(rotor, sim_->time());
      else
        sim_->restoreRotor(rotor);
      NODELET_WARN("plant_sim: rotor %d %s at t = %.3f s", rotor, failed ? "failed" : "restarted", sim_->time());
    }
    rotor_requests_.clear();
  }

  // Every 0.5 s of wall time: lockstep sim time can stand still while the plant waits for the stack.
  void startDiagnostics(ros::NodeHandle& nh) {
    diagnostics_timer_ =
        nh.createWallTimer(ros::WallDuration(0.5), [this](const ros::WallTimerEvent&) { diagnostics_->update(); });
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    if (refused_) {  // the timer starts after onInit(): refused or initialized
      stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "refused its parameters: inert (see the FATAL log)");
      return;
    }
    if (missed_steps_ > 0)
      stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "lockstep steps missed");
    else if (dropped_actuators_ > 0)
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "dropped bad actuator commands");
    else if (surface_.late + planner_.late > 0)
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN,
                   "lockstep went on without a cloud's surface estimate or the planner");
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "ok");
    stat.add("missed_steps", missed_steps_.load());
    stat.add("ndt_readings", ndt_readings_.load());
    stat.add("dropped_actuators", dropped_actuators_.load());
    stat.add("samples", samples_.load());
    stat.add("mode", lockstep_ ? "lockstep" : "realtime");
    stat.add("clock_lags", clock_lags_.load());
    stat.add("surface_estimates_late", surface_.late.load());
    stat.add("planner_late", planner_.late.load());
    stat.add("odometry_latency_s", static_cast<double>(latency_steps_) * sim_->physicsDt());
    if (tof_) {
      stat.add("tof_frames", tof_->framesCollected());
      stat.add("tof_latency_s", tof_->params().latency_s);
      // the camera's cast was not done when its frame was due: the plant waited for it (the cast on the critical
      // path), and for how long in all [s of wall time]
      stat.add("tof_waits", tof_->collectsThatWaited());
      stat.add("tof_wait_wall_s", tof_->collectWaitWall_s());
    }
  }

  std::atomic<bool> refused_{false};  // parameters refused at load: inert
  // Snapshots measured but not yet delivered (the odometry latency), oldest first; preallocated.
  class InFlight {
   public:
    struct Entry {
      long step = 0;  // physics step of the measurement
      PlantSnapshot snapshot;
    };
    void reserve(std::size_t n) { ring_.resize(n); }
    bool empty() const { return size_ == 0; }
    const Entry& front() const { return ring_[head_]; }
    void pop() { head_ = (head_ + 1) % ring_.size(), --size_; }
    void take(PlantSim& sim) {
      if (size_ == ring_.size()) throw std::logic_error("plant_sim: odometry ring overflow");
      Entry& e = ring_[(head_ + size_) % ring_.size()];
      e.step = sim.stepCount();
      e.snapshot.take(sim);
      ++size_;
    }

   private:
    std::vector<Entry> ring_;
    std::size_t head_ = 0, size_ = 0;
  };

  std::unique_ptr<PlantSim> sim_;
  std::unique_ptr<TofCameraThread> tof_;       // only with ~publish_tof
  std::unique_ptr<NdtSensor> ndt_;             // only in a scene with an ndt_field
  std::unique_ptr<ForceSensor> force_sensor_;  // only in a scene with a force_sensor
  int force_surface_ = -1;
  std::vector<ForceSensor::Sample> force_samples_;
  ros::Publisher force_pub_;
  VehicleModel vehicle_;
  ros::Publisher ndt_pub_;
  std::atomic<unsigned long> ndt_readings_{0};  // the run thread counts, diagnostics read
  std::unique_ptr<PlantPublishers> publishers_;
  std::unique_ptr<diagnostic_updater::Updater> diagnostics_;
  ros::WallTimer diagnostics_timer_;
  ros::Publisher clock_pub_;
  std::shared_ptr<ChainQueue> chain_;                      // lockstep; before the subscriber on it
  std::shared_ptr<ChainQueue> beside_;                     // lockstep; before the subscribers on it
  std::unique_ptr<ChainQueue::Adoption> chain_adoption_;   // lockstep: this plant's thread serves the chain
  std::unique_ptr<ChainQueue::Adoption> beside_adoption_;  // and what runs beside it
  ros::Subscriber actuators_sub_;
  ros::ServiceServer disturbance_srv_, rotor_srv_;
  std::string scene_name_;
  std::string start_ = "hover";
  bool lockstep_ = true;
  bool publish_tof_ = true;
  double lockstep_timeout_s_ = 5.0;
  double lockstep_max_rtf_ = 0.0;  // [-] 0: unpaced
  BesideTheChain surface_{"surface estimate of the cloud", "lockstep_surface_wait_s", 0.04};
  BesideTheChain planner_{"planner/progress of the odometry sample", "lockstep_planner_wait_s", 0.03};
  ros::WallTime last_missed_report_;  // the last missed-step ERROR
  int min_truth_subscribers_ = 0;
  int min_odometry_subscribers_ = 0;
  std::vector<std::string> lockstep_waits_for_;
  std::atomic<unsigned long> clock_lags_{0};  // samples published before the process clock showed their time
  bool process_hears_clock_ = true;  // roscpp's own /clock subscription is on /clock (else the plant sets the time)
  long period_steps_ = 8;            // [physics steps] odometry period
  long latency_steps_ = 0;           // [physics steps] odometry latency
  InFlight in_flight_;
  double next_tof_s_ = 0.0;  // [s] sim time of the next ToF frame
  ros::WallTime wall_start_;
  double t_start_s_ = 0.0;
  std::vector<Disturbance> scripted_, requested_;
  std::vector<std::pair<int, bool>> rotor_requests_;  // ~fail_rotor calls not yet applied (under mutex_)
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
