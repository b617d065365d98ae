// SPDX-License-Identifier: BSD-3-Clause
// Flight recorder nodelet: a fixed topic set to a bag, from inside the stack's manager (launch/record.launch).
//
// Why not `rosbag record`: in another process it receives every topic over TCP, and in a lockstep run (5-7x real
// time, 250 Hz) it missed 15-40 % of the samples: the first ~0.4 s (its subscriptions connect after the plant has
// started) and bursts when its reader falls behind. In the manager every publisher of the stack hands its
// messages over in-process (serialised once, for this subscriber only), each topic has a deep queue of its own,
// and the lockstep plant waits for this nodelet's ~wired (every topic of ~wait_for connected) before the first
// sample. The diagnostics report the messages written per topic; test/test_record.py checks that a lockstep run's
// bag holds every sample the experiment recorder saw.
//
// The bag is written as <bag>.active and renamed to <bag> when the nodelet closes it (the manager's shutdown):
// a bag that still ends in .active was cut short (`rosbag reindex` recovers it). Messages are stamped with the
// ROS time of their arrival (sim time in simulation), like `rosbag record`; latched topics keep their latching in
// the connection header, so `rosbag play` latches them again.
//
// Parameters: ~bag (path; empty: omav_<YYYY-MM-DD-HH-MM-SS>.bag in $ROS_HOME, default ~/.ros), ~topics (list,
// required), ~wait_for (list, a subset of ~topics, default none), ~queue_size (messages per topic, default 10000).
#include <diagnostic_updater/diagnostic_updater.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/names.h>
#include <rosbag/bag.h>
#include <topic_tools/shape_shifter.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "diagnostics_timer.h"
#include "param_loader.h"

namespace omav_inspection {

class FlightRecorderNodelet : public nodelet::Nodelet {
 public:
  ~FlightRecorderNodelet() override { close(); }

 private:
  struct Topic {
    std::string name;  // resolved (a relative name in the manager's namespace): the bag's topic
    ros::Subscriber sub;
    unsigned long messages = 0;
    unsigned long long bytes = 0;
  };

  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    pnh.setParam("wired", false);
    diagnostics_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());
    diagnostics_->setHardwareID("flight_recorder");
    diagnostics_->add("flight_recorder", this, &FlightRecorderNodelet::diagnose);
    std::vector<std::string> topics, wait_for;
    int queue_size = 0;
    try {
      ParamLoader params(pnh);
      path_ = params.optional<std::string>("bag", "");
      topics = params.required<std::vector<std::string>>("topics", "the topics to record");
      wait_for = params.optional<std::vector<std::string>>("wait_for", {});
      queue_size = params.optional("queue_size", 10000);
      params.throwIfProblems();
      if (topics.empty()) params.refuse("topics", "is empty: nothing to record");
      if (queue_size < 1 || queue_size > 1000000)
        params.refuse("queue_size", "= " + std::to_string(queue_size) + " is not in [1, 1000000] messages");
      for (const std::string& t : topics) {
        std::string error;
        if (!ros::names::validate(t, error)) params.refuse("topics", "holds '" + t + "': " + error);
        if (std::count(topics.begin(), topics.end(), t) > 1) params.refuse("topics", "holds '" + t + "' twice");
      }
      for (const std::string& t : wait_for)
        if (std::find(topics.begin(), topics.end(), t) == topics.end())
          params.refuse("wait_for", "holds '" + t + "', which is not in ~topics");
      params.throwIfProblems();
      if (path_.empty()) path_ = defaultPath();
      if (path_.size() < 5 || path_.compare(path_.size() - 4, 4, ".bag") != 0)
        throw std::invalid_argument(pnh.resolveName("bag") + " = '" + path_ + "' does not end in .bag");
      bag_.open(path_ + ".active", rosbag::bagmode::Write);
    } catch (const std::exception& e) {  // std::invalid_argument, rosbag::BagException
      NODELET_FATAL("flight_recorder: refusing to start: %s", e.what());
      refused_ = true;
      diagnostics_timer_ = createDiagnosticsTimer(nh, pnh, diagnostics_.get());  // reports the refusal
      return;
    }
    open_ = true;
    topics_.reserve(topics.size());
    for (const std::string& t : topics) topics_.push_back(Topic{nh.resolveName(t), {}, 0, 0});
    for (std::size_t i = 0; i < topics_.size(); ++i) {
      boost::function<void(const ros::MessageEvent<const topic_tools::ShapeShifter>&)> callback =
          [this, i](const ros::MessageEvent<const topic_tools::ShapeShifter>& event) { onMessage(i, event); };
      topics_[i].sub =
          nh.subscribe<topic_tools::ShapeShifter>(topics_[i].name, static_cast<uint32_t>(queue_size), callback,
                                                  ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
    }
    for (const std::string& t : wait_for)
      for (std::size_t i = 0; i < topics_.size(); ++i)
        if (topics_[i].name == nh.resolveName(t)) wait_for_.push_back(i);
    // Wired once every ~wait_for topic has a publisher connected (a subscription made before its publisher
    // advertised connects only when the master tells this process): the lockstep plant waits for it.
    wired_timer_ = nh.createWallTimer(ros::WallDuration(0.02), [this](const ros::WallTimerEvent&) { checkWired(); });
    NODELET_INFO("flight_recorder: %zu topics to %s", topics_.size(), path_.c_str());
    // Only now: the manager's worker threads run this timer while onInit() still builds what diagnose() reads.
    diagnostics_timer_ = createDiagnosticsTimer(nh, pnh, diagnostics_.get());
  }

  static std::string defaultPath() {
    const char* home = std::getenv("ROS_HOME");
    std::string dir = home != nullptr ? home : std::string(std::getenv("HOME") ? std::getenv("HOME") : ".") + "/.ros";
    char name[64];
    const std::time_t now = std::time(nullptr);
    std::strftime(name, sizeof(name), "omav_%Y-%m-%d-%H-%M-%S.bag", std::localtime(&now));
    return dir + "/" + name;
  }

  void checkWired() {
    std::string waiting;
    for (std::size_t i : wait_for_)
      if (topics_[i].sub.getNumPublishers() == 0) waiting += (waiting.empty() ? "" : ", ") + topics_[i].name;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      waiting_ = waiting;
    }
    if (!waiting.empty()) return;
    wired_timer_.stop();
    markWired(getPrivateNodeHandle());
  }

  void onMessage(std::size_t i, const ros::MessageEvent<const topic_tools::ShapeShifter>& event) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!open_) return;
    // The time it entered this nodelet's queue, not the time the queue got to it: a queue that fell behind would
    // give a burst of samples one time, and a bag orders messages of one time by topic, not by arrival.
    ros::Time t = event.getReceiptTime();
    if (t < ros::TIME_MIN) t = ros::TIME_MIN;  // before the first /clock (a latched message): the bag's origin
    try {
      bag_.write(topics_[i].name, t, *event.getConstMessage(), event.getConnectionHeaderPtr());
      ++topics_[i].messages;
      topics_[i].bytes += event.getConstMessage()->size();
    } catch (const rosbag::BagException& e) {
      ++write_errors_;
      last_error_ = e.what();
      NODELET_ERROR_THROTTLE(1.0, "flight_recorder: %s: %s (%lu failed writes)", topics_[i].name.c_str(), e.what(),
                             write_errors_);
    }
  }

  // Every topic ends at once (no write after open_ is false), then the subscriptions go. The bag ends within one
  // sample of the chain: the last sample's messages may be partly in it (replay.py compares inside its inputs).
  void close() {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!open_) return;
    open_ = false;
    lock.unlock();
    for (Topic& t : topics_) t.sub.shutdown();
    lock.lock();
    bag_.close();
    if (std::rename((path_ + ".active").c_str(), path_.c_str()) != 0)
      std::fprintf(stderr, "flight_recorder: could not rename %s.active to %s\n", path_.c_str(), path_.c_str());
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (refused_) {
      stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "refused its parameters or the bag: not recording");
      return;
    }
    if (write_errors_ > 0)
      stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "bag writes failed: " + last_error_);
    else if (!waiting_.empty())
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "recording; no publisher yet on " + waiting_);
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "recording");
    stat.add("bag", path_ + ".active");
    unsigned long messages = 0;
    unsigned long long bytes = 0;
    for (const Topic& t : topics_) {
      stat.add(t.name, t.messages);
      messages += t.messages;
      bytes += t.bytes;
    }
    stat.add("messages", messages);
    stat.add("megabytes", static_cast<double>(bytes) / 1e6);
    stat.add("write_errors", write_errors_);
  }

  bool refused_ = false;
  bool open_ = false;
  std::string path_;
  rosbag::Bag bag_;
  std::vector<Topic> topics_;
  std::vector<std::size_t> wait_for_;
  std::string waiting_;
  unsigned long write_errors_ = 0;
  std::string last_error_;
  std::mutex mutex_;
  std::unique_ptr<diagnostic_updater::Updater> diagnostics_;
  ros::Timer diagnostics_timer_;
  ros::WallTimer wired_timer_;
};

}  // namespace omav_inspection

PLUGINLIB_EXPORT_CLASS(omav_inspection::FlightRecorderNodelet, nodelet::Nodelet)
