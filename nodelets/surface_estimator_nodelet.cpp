// SPDX-License-Identifier: BSD-3-Clause
// Surface estimator nodelet (Section IV-D): tof/points -> surface/estimate (tool frame, the cloud's stamp) at the
// camera rate, plus surface/markers (normal arrow from the contact point, contact point, distance text) and
// surface/points (A0_t) for rviz. A cloud that is mis-framed, wrongly sized or laid out (x, y, z must be float32
// fields inside the point; sizes are checked in 64 bits), unorganised, older than the last one, stale or ahead of
// the clock is dropped and counted; an empty or degenerate one gives an invalid estimate with its reason. A point
// with an infinite coordinate is "no return", as NaN (REP 117: +-Inf is out of range), and counted. After the
// clock went back (a bag loop, a sim restart) the stamp order starts over.
#include <diagnostic_updater/diagnostic_updater.h>
#include <nodelet/nodelet.h>
#include <pcl_conversions/pcl_conversions.h>
#include <pluginlib/class_list_macros.hpp>
#include <sensor_msgs/PointCloud2.h>
#include <visualization_msgs/MarkerArray.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <string>

#include "diagnostics_timer.h"
#include "omav_inspection/SurfaceEstimate.h"
#include "omav_inspection/common/yaml_reader.h"
#include "omav_inspection/perception/surface_estimator.h"
#include "omav_inspection/perception/surface_estimator_config.h"
#include "param_loader.h"
#include "ros_conversions.h"

namespace omav_inspection {
namespace {

constexpr int kReasons = 8;  // SurfaceFit::Reason values

}  // namespace

class SurfaceEstimatorNodelet : public nodelet::Nodelet {
 private:
  enum Drop { kFrame, kSize, kLayout, kOld, kLate, kFuture, kDrops };

  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    pnh.setParam("wired", false);  // a restarted nodelet is not wired until it subscribes again
    diagnostics_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());
    diagnostics_->setHardwareID("surface_estimator");
    diagnostics_->add("surface_estimator", this, &SurfaceEstimatorNodelet::diagnose);
    try {
      // ~vehicle_config, ~arm_pitch_deg (optional), ~perception_config (camera, surface_estimator, input)
      ParamLoader params(pnh);
      const std::string config = params.required<std::string>("perception_config", "path to perception.yaml");
      const VehicleModel vehicle = loadVehicle(params);
      replay_ = params.optional("replay", false);  // ~replay: clouds from a bag (replay.launch)
      config_ = surfaceEstimatorConfigFromYaml(loadYamlFile(config, "perception config"), vehicle, config);
      // A replayed cloud is judged by its order only: the player's clock runs on wall time, so a stall of this
      // process would make recorded clouds late and change the replay.
      if (replay_) config_.max_age_s = 1e6;
      estimator_ = std::make_unique<SurfaceEstimator>(config_.estimator, config_.camera);
    } catch (const std::exception& e) {
      NODELET_FATAL("surface_estimator: refusing to start: %s", e.what());
      refused_ = true;
      diagnostics_timer_ = createDiagnosticsTimer(nh, pnh, diagnostics_.get());  // reports the refusal
      return;
    }
    // In a replay as deep as the input: every cloud's estimate reaches the replay's reader (wrench_estimator).
    estimate_pub_ = nh.advertise<omav_inspection::SurfaceEstimate>("surface/estimate", replay_ ? 500 : 10);
    markers_pub_ = nh.advertise<visualization_msgs::MarkerArray>("surface/markers", 2);
    points_pub_ = nh.advertise<sensor_msgs::PointCloud2>("surface/points", 2);
    // The latest 2 clouds (a slow fit drops the oldest); in a replay 500 (11 s at 45 Hz): every cloud counts.
    cloud_sub_ = nh.subscribe("tof/points", replay_ ? 500 : 2, &SurfaceEstimatorNodelet::onCloud, this);
    markWired(pnh);
    NODELET_INFO("surface_estimator: %dx%d camera, tool tip at (%.3f, %.3f, %.3f) m in %s", config_.camera.width_px,
                 config_.camera.height_px, config_.camera.tool_tip_C_m.x(), config_.camera.tool_tip_C_m.y(),
                 config_.camera.tool_tip_C_m.z(), kTofFrame);
    // Only now: the manager's worker threads run this timer while onInit() still builds what diagnose() reads.
    diagnostics_timer_ = createDiagnosticsTimer(nh, pnh, diagnostics_.get());
  }

  // x, y and z as float32 scalars inside the point (what fromROSMsg reads; it only warns when one is missing).
  static bool layoutOk(const sensor_msgs::PointCloud2& msg) {
    for (const char* name : {"x", "y", "z"}) {
      bool found = false;
      for (const auto& f : msg.fields)
        if (f.name == name) {
          found = f.datatype == sensor_msgs::PointField::FLOAT32 && f.count == 1 &&
                  static_cast<std::uint64_t>(f.offset) + 4 <= msg.point_step;
          break;
        }
      if (!found) return false;
    }
    return true;
  }

  // The checks a message must pass before the estimator sees it; kDrops = admitted. Sizes in 64 bits: a
  // width * point_step that wraps in 32 bits must not pass.
  Drop check(const sensor_msgs::PointCloud2& msg) {
    if (msg.header.frame_id != kTofFrame) return kFrame;
    const std::uint64_t row = static_cast<std::uint64_t>(msg.width) * msg.point_step;
    if (static_cast<int>(msg.width) != config_.camera.width_px ||
        static_cast<int>(msg.height) != config_.camera.height_px || msg.row_step < row ||
        msg.data.size() < static_cast<std::uint64_t>(msg.row_step) * msg.height)
      return kSize;
    if (!layoutOk(msg)) return kLayout;
    const double t = msg.header.stamp.toSec(), now = ros::Time::now().toSec();
    if (have_last_ && now + config_.max_future_s < last_stamp_.toSec()) {  // the clock went back: a new timeline
      have_last_ = false;
      ++time_resets_;
    }
    if (msg.header.stamp.isZero() || t < now - config_.max_age_s) return kLate;
    if (t > now + config_.max_future_s) return kFuture;
    if (have_last_ && msg.header.stamp <= last_stamp_) return kOld;
    return kDrops;
  }

  void onCloud(const sensor_msgs::PointCloud2::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    Drop drop = check(*msg);
    if (drop == kDrops) {
      try {
        pcl::fromROSMsg(*msg, cloud_);  // layout checked above; a throw is still a drop
      } catch (const std::exception&) {
        drop = kSize;
      }
    }
    if (drop == kDrops && !cloud_.isOrganized()) drop = kSize;
    if (drop == kDrops)
      for (auto& p : cloud_.points)
        if (std::isinf(p.x) || std::isinf(p.y) || std::isinf(p.z)) {  // out of range: no return
          p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
          ++inf_points_;
        }
    if (drop != kDrops) {
      ++drops_[drop];
      NODELET_WARN_THROTTLE(1.0, "surface_estimator: dropped a cloud (%s)", dropName(drop));
      return;
    }
    have_last_ = true;
    last_stamp_ = msg->header.stamp;
    last_ = estimator_->estimate(cloud_);
    ++frames_;
    ++reasons_[static_cast<int>(last_.reason)];
    publish(last_, msg->header.stamp);
  }

  void publish(const SurfaceFit& e, const ros::Time& stamp) {
    auto out = boost::make_shared<omav_inspection::SurfaceEstimate>();
    out->header.stamp = stamp;
    out->header.frame_id = kToolFrame;
    out->valid = e.valid;
    out->reason = reasonName(e.reason);
    out->contact_point = toPoint(e.contact_point_T);
    out->mean_point = toPoint(e.mean_point_T);
    out->normal.x = e.normal_T.x(), out->normal.y = e.normal_T.y(), out->normal.z = e.normal_T.z();
    out->distance = e.distance_m;
    out->points = static_cast<uint32_t>(e.points);
    out->residual_rms = e.residual_rms_m;
    out->radius = e.radius_m;
    estimate_pub_.publish(out);
    if (markers_pub_.getNumSubscribers() > 0) markers_pub_.publish(markers(e, stamp));
    if (points_pub_.getNumSubscribers() > 0) {
      auto cloud = boost::make_shared<sensor_msgs::PointCloud2>();
      pcl::toROSMsg(estimator_->selected(), *cloud);
      cloud->header.stamp = stamp;
      cloud->header.frame_id = kTofFrame;
      points_pub_.publish(cloud);
    }
  }

  // In the tool frame: the normal as an arrow from the contact point, the contact point, the distance; green
  // when valid, red with the reason when not (the last valid pose is not shown as if current).
  static visualization_msgs::MarkerArray::Ptr markers(const SurfaceFit& e, const ros::Time& stamp) {
    auto array = boost::make_shared<visualization_msgs::MarkerArray>();
    visualization_msgs::Marker m;
    m.header.stamp = stamp;
    m.header.frame_id = kToolFrame;
    m.ns = "surface";
    m.pose.orientation.w = 1.0;
    m.color.a = 1.0;
    m.color.r = e.valid ? 0.1f : 0.9f;
    m.color.g = e.valid ? 0.9f : 0.1f;
    m.color.b = 0.1f;
    m.lifetime = ros::Duration(0.5);
    m.action = e.valid ? visualization_msgs::Marker::ADD : visualization_msgs::Marker::DELETE;
    m.id = 0;  // normal arrow: 0.15 m along n_t from the contact point
    m.type = visualization_msgs::Marker::ARROW;
    m.points = {toPoint(e.contact_point_T), toPoint(e.contact_point_T + 0.15 * e.normal_T)};
    m.scale.x = 0.01, m.scale.y = 0.02, m.scale.z = 0.03;
    array->markers.push_back(m);
    m.id = 1;  // contact point
    m.type = visualization_msgs::Marker::SPHERE;
    m.points.clear();
    m.pose.position = toPoint(e.contact_point_T);
    m.scale.x = m.scale.y = m.scale.z = 0.03;
    array->markers.push_back(m);
    m.id = 2;  // distance (or the reason) above the contact point
    m.type = visualization_msgs::Marker::TEXT_VIEW_FACING;
    m.action = visualization_msgs::Marker::ADD;
    m.pose.position = toPoint(e.valid ? Vector3(e.contact_point_T + Vector3(0, -0.08, 0)) : Vector3::Zero());
    m.scale.z = 0.05;
    char text[64];
    if (e.valid)
      std::snprintf(text, sizeof(text), "d %.3f m, %d pts", e.distance_m, e.points);
    else
      std::snprintf(text, sizeof(text), "no surface: %s", reasonName(e.reason));
    m.text = text;
    array->markers.push_back(m);
    return array;
  }

  static const char* dropName(Drop d) {
    static const std::array<const char*, kDrops> names = {"frame", "size", "layout", "old", "late", "future"};
    return d < kDrops ? names[d] : "?";
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (refused_) {
      stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "refused its parameters: inert (see the FATAL log)");
      return;
    }
    unsigned long dropped = 0;
    for (unsigned long d : drops_) dropped += d;
    if (frames_ == 0)
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no cloud yet");
    else if (!last_.valid)
      stat.summaryf(diagnostic_msgs::DiagnosticStatus::WARN, "no surface: %s", reasonName(last_.reason));
    else if (dropped > 0)
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "valid; dropped bad clouds");
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "valid");
    stat.add("frames", frames_);
    stat.add("inf_points", inf_points_);
    stat.add("time_resets", time_resets_);
    for (int d = 0; d < kDrops; ++d) stat.add(std::string("dropped_") + dropName(static_cast<Drop>(d)), drops_[d]);
    for (int r = 0; r < kReasons; ++r)
      stat.add(std::string("estimates_") + reasonName(static_cast<SurfaceFit::Reason>(r)), reasons_[r]);
    stat.add("distance_m", last_.distance_m);
    stat.add("points", last_.points);
    stat.add("residual_rms_m", last_.residual_rms_m);
    stat.add("radius_m", last_.radius_m);
  }

  bool refused_ = false;
  bool replay_ = false;  // clouds from a bag: a deep queue, no age check
  SurfaceEstimatorConfig config_;
  std::unique_ptr<SurfaceEstimator> estimator_;
  std::unique_ptr<diagnostic_updater::Updater> diagnostics_;
  ros::Timer diagnostics_timer_;
  ros::Publisher estimate_pub_, markers_pub_, points_pub_;
  ros::Subscriber cloud_sub_;
  std::mutex mutex_;
  pcl::PointCloud<pcl::PointXYZ> cloud_;  // reused: no allocation per frame once sized
  SurfaceFit last_;
  ros::Time last_stamp_;
  bool have_last_ = false;
  unsigned long frames_ = 0, inf_points_ = 0, time_resets_ = 0;
  std::array<unsigned long, kDrops> drops_{};
  std::array<unsigned long, kReasons> reasons_{};
};

}  // namespace omav_inspection

PLUGINLIB_EXPORT_CLASS(omav_inspection::SurfaceEstimatorNodelet, nodelet::Nodelet)
