// SPDX-License-Identifier: BSD-3-Clause
// ChainProbe (bench only, bench/chain_latency.launch): the latency of the flight chain from odometry to the
// actuators, odometry -> WrenchEstimator -> ImpedanceController -> Allocator -> command/actuators, on wall time.
//
// A pacing thread publishes `odometry` (nav_msgs/Odometry, hover at 1 m, level, still; stamped ros::Time::now(),
// the run is realtime: no /clock) at ~rate_hz on steady_clock deadlines; `command/actuators` carries the stamp of
// the sample it answers, so its arrival time minus that sample's publish time (both steady_clock) is the chain's
// latency for it. Loaded into the chain's manager, the probe's own hops are in-process (a shared_ptr handed over,
// no serialisation), as any onboard driver nodelet's would be; standalone, every hop crosses TCP/loopback.
//
// The probe's command/actuators subscription is on the chain's queue (nodelets/chain_queue.h), as a motor driver
// nodelet's would be: the chain ends at the actuators. With ~serve_chain (default) the probe is the odometry source
// that drives the chain, as the lockstep plant is: it adopts the chain's queue and serves it on its own thread
// right after each publish (up to 5 ms), so no thread wakes up between odometry and actuators. Without, the chain's
// own thread serves it: one wake-up per sample (the odometry's arrival), as for a source that does not adopt.
//
// After ~warmup_samples (not measured: connections, first allocations) it sends ~samples more, waits 1 s for the
// last answers, and writes one JSON object to ~result_path (written to <path>.part, then renamed): what was
// sent, answered and never answered (dropped: under a flood the nodelets' queues of 10 drop the oldest), and
// the latency's p50/p90/p99/max/mean [us] over the answered. Parameters are refused at load with their names.
#include <nav_msgs/Odometry.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "../nodelets/chain_queue.h"
#include "../nodelets/param_loader.h"
#include "omav_inspection/Actuators.h"

namespace omav_inspection {

class ChainProbeNodelet : public nodelet::Nodelet {
 public:
  ~ChainProbeNodelet() override {
    stop_ = true;
    if (pacer_.joinable()) pacer_.join();
    actuators_sub_.shutdown();  // before the members its callback uses (chain_queue.h, "Lifetime")
  }

 private:
  using Clock = std::chrono::steady_clock;

  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    ParamLoader params(pnh);
    rate_hz_ = params.optional("rate_hz", 250.0);                        // [Hz] odometry rate (wall)
    const int samples = params.optional("samples", 10000);               // measured samples
    const int warmup = params.optional("warmup_samples", 500);           // unmeasured samples first
    const double start_delay_s = params.optional("start_delay_s", 2.0);  // [s] wall, after the subscriber connects
    label_ = params.optional<std::string>("label", getName());
    wait_for_ = params.optional<std::vector<std::string>>(
        "wait_for", {"wrench_estimator", "impedance_controller", "allocator"});  // nodelets that set ~wired
    result_path_ = params.required<std::string>("result_path", "JSON file the result is written to");
    serve_chain_ = params.optional("serve_chain", true);
    params.throwIfProblems();
    if (!(rate_hz_ > 0.0 && rate_hz_ <= 20000.0))
      params.refuse("rate_hz", "= " + std::to_string(rate_hz_) + ": needs 0 < rate <= 20000 Hz");
    if (samples < 1 || samples > 10000000) params.refuse("samples", "= " + std::to_string(samples) + ": needs 1..1e7");
    if (warmup < 0) params.refuse("warmup_samples", "= " + std::to_string(warmup) + ": needs >= 0");
    if (!(start_delay_s >= 0.0)) params.refuse("start_delay_s", "needs >= 0 s");
    params.throwIfProblems();  // a refused probe throws out of onInit: the manager reports it, nothing runs
    warmup_ = warmup;
    total_ = warmup + samples;
    sent_ns_.assign(static_cast<std::size_t>(total_), 0);
    stamp_ns_.assign(static_cast<std::size_t>(total_), 0);
    latency_ns_.assign(static_cast<std::size_t>(total_), -1);

    odometry_pub_ = nh.advertise<nav_msgs::Odometry>("odometry", 100);
    // Deep enough that the probe itself never drops an answer, even at the flood's rate.
    chain_ = ChainQueue::acquire(ChainQueue::kControl);
    if (serve_chain_) adoption_ = chain_->adopt();
    actuators_sub_ = chain_->handle(nh).subscribe("command/actuators", 10000, &ChainProbeNodelet::onActuators, this,
                                                  ros::TransportHints().tcpNoDelay());
    pacer_ = std::thread([this, start_delay_s] { run(start_delay_s); });
  }

  // Whether every nodelet of ~wait_for has set ~wired (all its topics connected: roscpp counts the subscribers
  // of one process as one, so the subscriber count cannot say it) and the probe hears the allocator.
  bool chainWired() const {
    if (odometry_pub_.getNumSubscribers() < 1 || actuators_sub_.getNumPublishers() < 1) return false;
    for (const std::string& name : wait_for_) {
      bool wired = false;
      if (!ros::param::get("/" + name + "/wired", wired) || !wired) return false;
    }
    return true;
  }

  // Waits for the chain, then paces the samples on steady_clock deadlines.
  void run(double start_delay_s) {
    while (!stop_ && ros::ok() && !chainWired()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const auto delay_end =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(start_delay_s));
    while (!stop_ && ros::ok() && Clock::now() < delay_end) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate_hz_));
    auto deadline = Clock::now();
    for (int k = 0; k < total_ && !stop_ && ros::ok(); ++k) {
      deadline += period;
      std::this_thread::sleep_until(deadline);
      auto m = boost::make_shared<nav_msgs::Odometry>();
      m->header.frame_id = "world";
      m->child_frame_id = "base_link";
      m->pose.pose.position.z = 1.0;
      m->pose.pose.orientation.w = 1.0;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        m->header.stamp = ros::Time::now();
        if (k > 0 && m->header.stamp.toNSec() <= static_cast<std::uint64_t>(stamp_ns_[k - 1]))
          m->header.stamp.fromNSec(static_cast<std::uint64_t>(stamp_ns_[k - 1]) + 1);  // stamps strictly increase
        stamp_ns_[k] = static_cast<std::int64_t>(m->header.stamp.toNSec());
        sent_ns_[k] = nowNs();
        sent_ = k + 1;
      }
      odometry_pub_.publish(nav_msgs::Odometry::ConstPtr(m));
      if (serve_chain_) serveUntilAnswered(k);
    }
    if (stop_ || !ros::ok()) return;
    std::this_thread::sleep_for(std::chrono::seconds(1));  // the last answers
    write();
  }

  // ~serve_chain: runs the chain on this thread until sample k's actuators are in (5 ms at most).
  void serveUntilAnswered(int k) {
    const auto until = Clock::now() + std::chrono::milliseconds(5);
    while (Clock::now() < until) {
      chain_->serve(ros::WallDuration(0.0005));
      std::lock_guard<std::mutex> lock(mutex_);
      if (latency_ns_[static_cast<std::size_t>(k)] >= 0) return;
    }
  }

  void onActuators(const Actuators::ConstPtr& msg) {
    const std::int64_t arrived = nowNs();
    const auto stamp = static_cast<std::int64_t>(msg->header.stamp.toNSec());
    std::lock_guard<std::mutex> lock(mutex_);
    const auto end = stamp_ns_.begin() + sent_;
    const auto it = std::lower_bound(stamp_ns_.begin(), end, stamp);
    if (it == end || *it != stamp) {
      ++unknown_;  // not a stamp the probe sent (another odometry source on the topic)
      return;
    }
    const std::size_t k = static_cast<std::size_t>(it - stamp_ns_.begin());
    if (latency_ns_[k] >= 0) {
      ++duplicates_;
      return;
    }
    latency_ns_[k] = arrived - sent_ns_[k];
  }

  void write() {
    std::vector<double> us;
    int dropped = 0, duplicates = 0, unknown = 0;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (int k = warmup_; k < total_; ++k) {
        if (latency_ns_[k] < 0)
          ++dropped;
        else
          us.push_back(1e-3 * static_cast<double>(latency_ns_[k]));
      }
      duplicates = duplicates_;
      unknown = unknown_;
    }
    std::sort(us.begin(), us.end());
    const auto quantile = [&us](double q) {
      if (us.empty()) return std::nan("");
      return us[std::min(us.size() - 1, static_cast<std::size_t>(std::ceil(q * static_cast<double>(us.size())) - 1))];
    };
    double mean = 0.0;
    for (double v : us) mean += v / static_cast<double>(us.size());
    const std::string part = result_path_ + ".part";
    {
      std::ofstream out(part);
      char line[1024];
      std::snprintf(line, sizeof line,
                    "{\"label\": \"%s\", \"rate_hz\": %.1f, \"samples\": %d, \"answered\": %zu, \"dropped\": %d, "
                    "\"serve_chain\": %s, \"duplicates\": %d, \"unknown\": %d, \"p50_us\": %.1f, \"p90_us\": %.1f, "
                    "\"p99_us\": %.1f, "
                    "\"max_us\": %.1f, \"mean_us\": %.1f}\n",
                    label_.c_str(), rate_hz_, total_ - warmup_, us.size(), dropped, serve_chain_ ? "true" : "false",
                    duplicates, unknown, quantile(0.5), quantile(0.9), quantile(0.99),
                    us.empty() ? std::nan("") : us.back(), us.empty() ? std::nan("") : mean);
      out << line;
      if (!out) {
        NODELET_ERROR("chain_probe: cannot write %s", part.c_str());
        return;
      }
    }
    if (std::rename(part.c_str(), result_path_.c_str()) != 0)
      NODELET_ERROR("chain_probe: cannot rename %s to %s", part.c_str(), result_path_.c_str());
    else
      NODELET_INFO("chain_probe: %s: %zu of %d answered, p99 %.1f us, written to %s", label_.c_str(), us.size(),
                   total_ - warmup_, quantile(0.99), result_path_.c_str());
  }

  static std::int64_t nowNs() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
  }

  double rate_hz_ = 250.0;
  int warmup_ = 0, total_ = 0;
  std::string label_, result_path_;
  std::vector<std::string> wait_for_;
  ros::Publisher odometry_pub_;
  bool serve_chain_ = true;
  std::shared_ptr<ChainQueue> chain_;  // before the subscriber on it
  std::unique_ptr<ChainQueue::Adoption> adoption_;
  ros::Subscriber actuators_sub_;
  std::thread pacer_;
  std::atomic<bool> stop_{false};

  std::mutex mutex_;  // the pacer's sends against the answers
  int sent_ = 0;
  std::vector<std::int64_t> stamp_ns_, sent_ns_, latency_ns_;  // per sample; latency -1 until answered
  int duplicates_ = 0, unknown_ = 0;
};

}  // namespace omav_inspection

PLUGINLIB_EXPORT_CLASS(omav_inspection::ChainProbeNodelet, nodelet::Nodelet)
