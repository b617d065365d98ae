// SPDX-License-Identifier: BSD-3-Clause
// Nodelets loaded while the clock runs (test/rostest_load_race.test): each load succeeds, every nodelet reports
// its diagnostics, and the manager survives. This node loads them through the manager's load_nodelet service, one
// after another from a second thread, while its main thread moves /clock on by 1 ms every 0.1 ms of wall time,
// so the 1 ms diagnostics timers of the nodelets already loaded, and of the one loading, fire during every onInit().
#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <nodelet/NodeletList.h>
#include <nodelet/NodeletLoad.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace {

std::string g_manager;
std::vector<std::pair<std::string, std::string>> g_nodelets;  // <type>_<copy>, its class

// The nodelets the manager runs, or an empty list when its `list` service does not answer.
std::vector<std::string> listed() {
  nodelet::NodeletList srv;
  if (!ros::service::call("/" + g_manager + "/list", srv)) return {};
  return srv.response.nodelets;
}

TEST(LoadRace, EveryNodeletLoadsAndReportsWhileTheClockRuns) {
  ros::NodeHandle nh;
  ros::Publisher clock_pub = nh.advertise<rosgraph_msgs::Clock>("/clock", 100);
  std::map<std::string, std::string> reports;  // nodelet -> the message of its latest diagnostics status
  ros::Subscriber sub = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 1000, [&](const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
        for (const diagnostic_msgs::DiagnosticStatus& s : m->status)  // "<nodelet>: <task>"
          reports[s.name.substr(0, s.name.find(':'))] = s.message;
      });
  ASSERT_TRUE(ros::service::waitForService("/" + g_manager + "/load_nodelet", ros::Duration(30.0)));

  std::int64_t t_ns = 100'000'000'000;
  const auto tick = [&] {  // 1 ms of ROS time
    t_ns += 1'000'000;
    rosgraph_msgs::Clock c;
    c.clock.fromNSec(static_cast<std::uint64_t>(t_ns));
    clock_pub.publish(c);
    ros::spinOnce();
    ros::WallDuration(0.0001).sleep();
  };
  for (int i = 0; i < 500; ++i) tick();  // the manager is on this clock before the first load

  std::mutex mutex;
  std::vector<std::string> load_failures;
  std::atomic<bool> loading{true};
  std::thread loader([&] {
    for (const auto& [name, type] : g_nodelets) {
      nodelet::NodeletLoad srv;
      srv.request.name = "/" + name;
      srv.request.type = type;
      if (!ros::service::call("/" + g_manager + "/load_nodelet", srv) || !srv.response.success) {
        const std::lock_guard<std::mutex> lock(mutex);
        load_failures.push_back(name);
      }
    }
    loading = false;
  });
  const auto allReported = [&] {
    return std::all_of(g_nodelets.begin(), g_nodelets.end(), [&](const auto& n) { return reports.count(n.first); });
  };
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(90.0);
  while (ros::ok() && ros::WallTime::now() < end && (loading || !allReported())) tick();
  const std::int64_t loaded_ns = t_ns;
  for (int i = 0; i < 2000; ++i) tick();  // 2 s more of reports from every nodelet
  loader.join();

  EXPECT_TRUE(load_failures.empty()) << load_failures.size() << " loads failed, the first " << load_failures[0];
  for (const auto& [name, type] : g_nodelets) {
    ASSERT_TRUE(reports.count(name)) << name << " never reported diagnostics";
    EXPECT_EQ(reports[name].find("refused"), std::string::npos) << name << " refused its parameters: " << reports[name];
  }
  const std::vector<std::string> after = listed();
  ASSERT_FALSE(after.empty()) << "the manager's list service no longer answers";
  for (const auto& [name, type] : g_nodelets)
    EXPECT_NE(std::find(after.begin(), after.end(), "/" + name), after.end()) << name << " is not running";
  std::printf("load race: %zu nodelets loaded and reporting after %.3f s of ROS time\n", g_nodelets.size(),
              static_cast<double>(loaded_ns - 100'000'000'000) * 1e-9);
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "rostest_load_race");
  ros::NodeHandle pnh("~");
  std::map<std::string, std::string> types;  // <type> -> its nodelet class
  std::vector<std::string> copies;
  pnh.param<std::string>("manager", g_manager, "race_manager");
  pnh.getParam("types", types);
  pnh.getParam("copies", copies);
  for (const std::string& c : copies)
    for (const auto& [type, cls] : types) g_nodelets.emplace_back(type + "_" + c, cls);
  if (g_nodelets.empty()) {
    std::fprintf(stderr, "rostest_load_race: ~types and ~copies name no nodelet\n");
    return 2;
  }
  return RUN_ALL_TESTS();
}
