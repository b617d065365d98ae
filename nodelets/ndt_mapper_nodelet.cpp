// SPDX-License-Identifier: BSD-3-Clause
// NDT mapper nodelet (Section VI-E, Fig. 9 left): the inspection's result, made onboard. ndt/points (the planner's
// accepted readings) -> ndt/map (sensor_msgs/Image, bgr8, latched: the half-cell potential map over the face,
// inspection/potential_map.h), ndt/markers (rviz: a sphere per point coloured by its ASTM C876 class, its number)
// and, with ~map_path, the same map as a PNG rewritten after every point. A point measured again (same number)
// replaces the earlier one. The face's plane: the points' mean normal, the first point as origin. The drawing
// (inverse-distance weighting over every pixel, a PNG write) runs on the mapper's own thread, at most every
// kMinRedraw_s of wall time: never in the manager's worker threads that carry the control chain.
#include <cv_bridge/cv_bridge.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/image_encodings.h>
#include <visualization_msgs/MarkerArray.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "diagnostics_timer.h"
#include "omav_inspection/NdtPoint.h"
#include "omav_inspection/inspection/half_cell.h"
#include "omav_inspection/inspection/potential_map.h"
#include "param_loader.h"
#include "ros_conversions.h"

namespace omav_inspection {

class NdtMapperNodelet : public nodelet::Nodelet {
 public:
  ~NdtMapperNodelet() override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    if (worker_.joinable()) worker_.join();
  }

 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    diagnostics_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());
    diagnostics_->setHardwareID("ndt_mapper");
    diagnostics_->add("ndt_mapper", this, &NdtMapperNodelet::diagnose);
    try {  // ~map_path (optional: PNG), ~pixels_per_m [px/m]
      ParamLoader params(pnh);
      map_path_ = params.optional<std::string>("map_path", "");
      map_params_.pixels_per_m = params.optional("pixels_per_m", map_params_.pixels_per_m);
      params.throwIfProblems();
      map_params_.validate();
    } catch (const std::exception& e) {
      NODELET_FATAL("ndt_mapper: refusing to start: %s", e.what());
      refused_ = true;
      diagnostics_timer_ = createDiagnosticsTimer(nh, pnh, diagnostics_.get());  // reports the refusal
      return;
    }
    map_pub_ = nh.advertise<sensor_msgs::Image>("ndt/map", 1, /*latch=*/true);
    markers_pub_ = nh.advertise<visualization_msgs::MarkerArray>("ndt/markers", 1, /*latch=*/true);
    points_sub_ = nh.subscribe("ndt/points", 50, &NdtMapperNodelet::onPoint, this);
    worker_ = std::thread(&NdtMapperNodelet::drawLoop, this);
    NODELET_INFO("ndt_mapper: map %s", map_path_.empty() ? "on ndt/map only" : map_path_.c_str());
    // Only now: the manager's worker threads run this timer while onInit() still builds what diagnose() reads.
    diagnostics_timer_ = createDiagnosticsTimer(nh, pnh, diagnostics_.get());
  }

  void onPoint(const NdtPoint::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    const Vector3 p(msg->position.x, msg->position.y, msg->position.z);
    const Vector3 n(msg->normal.x, msg->normal.y, msg->normal.z);
    CorrosionClass c;
    if (msg->header.frame_id != kWorldFrame || msg->number == 0 || msg->number > kMaxNumber || !p.allFinite() ||
        !n.allFinite() || std::abs(n.norm() - 1.0) > 1e-3 || !std::isfinite(msg->potential_mv) ||
        !corrosionClassFromName(msg->corrosion_class, &c)) {
      ++invalid_;
      NODELET_WARN_THROTTLE(1.0, "ndt_mapper: dropped an NDT point (frame, number, position, normal or class)");
      return;
    }
    if (points_.size() >= kMaxPoints && points_.count(msg->number) == 0) {
      ++refused_full_;
      NODELET_WARN_THROTTLE(1.0, "ndt_mapper: %zu points mapped already: point %u not drawn", kMaxPoints, msg->number);
      return;
    }
    points_[msg->number] = *msg;
    stamp_ = msg->header.stamp;
    dirty_ = true;
    wake_.notify_all();
  }

  // The mapper's own thread: draws the newest set of points whenever one came, at most every kMinRedraw_s.
  void drawLoop() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      wake_.wait(lock, [&] { return stop_ || dirty_; });
      if (stop_) return;
      const std::map<unsigned, NdtPoint> points = points_;
      const ros::Time stamp = stamp_;
      dirty_ = false;
      lock.unlock();
      try {
        draw(points, stamp);
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> failed(mutex_);
        ++write_failures_;
        NODELET_ERROR("ndt_mapper: %s", e.what());
      }
      std::this_thread::sleep_for(std::chrono::duration<double>(kMinRedraw_s));
      lock.lock();
    }
  }

  void draw(const std::map<unsigned, NdtPoint>& points, const ros::Time& stamp) {
    Vector3 normal = Vector3::Zero();
    for (const auto& [number, p] : points) normal += Vector3(p.normal.x, p.normal.y, p.normal.z);
    normal.normalize();
    const auto& first = points.begin()->second.position;
    const Vector3 origin(first.x, first.y, first.z);
    std::vector<MapPoint> map;
    visualization_msgs::MarkerArray markers;
    for (const auto& [number, p] : points) {
      const Vector3 p_W(p.position.x, p.position.y, p.position.z);
      map.push_back({static_cast<int>(number), faceCoordinates(p_W, origin, normal), p.potential_mv});
      markers.markers.push_back(marker(p, stamp, false));
      markers.markers.push_back(marker(p, stamp, true));
    }
    const cv::Mat image = renderPotentialMap(map, map_params_);
    cv_bridge::CvImage out;
    out.header.stamp = stamp;
    out.header.frame_id = kWorldFrame;
    out.encoding = sensor_msgs::image_encodings::BGR8;
    out.image = image;
    if (!map_path_.empty()) writePng(image, map_path_);  // first: whoever sees the map finds the file
    map_pub_.publish(out.toImageMsg());
    markers_pub_.publish(markers);
  }

  // A sphere coloured by the class (green low, amber uncertain, red high), or the point's number above it.
  static visualization_msgs::Marker marker(const NdtPoint& p, const ros::Time& stamp, bool text) {
    visualization_msgs::Marker m;
    m.header.stamp = stamp;
    m.header.frame_id = kWorldFrame;
    m.ns = text ? "ndt_numbers" : "ndt_points";
    m.id = static_cast<int>(p.number);
    m.type = text ? visualization_msgs::Marker::TEXT_VIEW_FACING : visualization_msgs::Marker::SPHERE;
    m.pose.position = p.position;
    if (text) m.pose.position.z += 0.04, m.text = std::to_string(p.number);
    m.pose.orientation.w = 1.0;
    m.scale.x = m.scale.y = m.scale.z = text ? 0.03 : 0.025;
    m.color.a = 1.0;
    CorrosionClass c = CorrosionClass::kLow;
    corrosionClassFromName(p.corrosion_class, &c);
    m.color.r = text ? 1.0f : (c == CorrosionClass::kLow ? 0.1f : 1.0f);
    m.color.g = text ? 1.0f : (c == CorrosionClass::kHigh ? 0.1f : c == CorrosionClass::kUncertain ? 0.7f : 0.8f);
    m.color.b = text ? 1.0f : 0.1f;
    return m;
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (refused_)
      stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "refused its parameters: inert (see the FATAL log)");
    else if (write_failures_ > 0)
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "the map could not be drawn or written");
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, std::to_string(points_.size()) + " points mapped");
    stat.add("points", points_.size());
    stat.add("invalid_points", invalid_);
    stat.add("write_failures", write_failures_);
    stat.add("points_refused_full", refused_full_);
    stat.add("map_path", map_path_);
  }

  static constexpr unsigned kMaxNumber = 10000;   // a point number beyond this is not a mission's
  static constexpr std::size_t kMaxPoints = 200;  // [-] points mapped at most (the drawing is pixels x points)
  static constexpr double kMinRedraw_s = 0.5;     // [s] wall, between two drawings
  bool refused_ = false, stop_ = false, dirty_ = false;
  ros::Time stamp_;
  std::thread worker_;
  std::condition_variable wake_;
  unsigned long refused_full_ = 0;
  std::string map_path_;
  PotentialMapParams map_params_;
  std::map<unsigned, NdtPoint> points_;  // by number
  unsigned long invalid_ = 0, write_failures_ = 0;
  std::unique_ptr<diagnostic_updater::Updater> diagnostics_;
  ros::Timer diagnostics_timer_;
  ros::Publisher map_pub_, markers_pub_;
  ros::Subscriber points_sub_;
  std::mutex mutex_;
};

}  // namespace omav_inspection

PLUGINLIB_EXPORT_CLASS(omav_inspection::NdtMapperNodelet, nodelet::Nodelet)
