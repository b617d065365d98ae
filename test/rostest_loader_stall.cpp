// SPDX-License-Identifier: BSD-3-Clause
// A stalled loader process must not take its nodelet with it (test/rostest_loader_stall.test). Each `nodelet
// load` process of the stack is found through this test's own master (lookupNode, then the node's getPid: never
// a process of another test on the machine), stopped with SIGSTOP for 15 s, and continued; the manager must still
// list every nodelet. With bonds (4 s heartbeat, 10 s connect timeout) the manager unloads the nodelets whose
// loaders went silent: this test failed so, and a loaded CI machine did it to a push-and-slide run in contact.
#include <gtest/gtest.h>
#include <nodelet/NodeletList.h>
#include <ros/ros.h>
#include <signal.h>
#include <xmlrpcpp/XmlRpc.h>

#include <algorithm>
#include <string>
#include <vector>

#include "ros_test_helpers.h"

namespace {

namespace test = omav_inspection::test;

std::string g_manager;
std::vector<std::string> g_nodelets;

// The nodelets the manager runs, or an empty list when its `list` service does not answer.
std::vector<std::string> listed() {
  nodelet::NodeletList srv;
  if (!ros::service::call("/" + g_manager + "/list", srv)) return {};
  return srv.response.nodelets;
}

bool isListed(const std::vector<std::string>& nodelets, const std::string& name) {
  return std::find(nodelets.begin(), nodelets.end(), "/" + name) != nodelets.end();
}

// The pid of the process behind ROS node `name` (its slave API's getPid), or -1.
int pidOf(const std::string& name) {
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  args[1] = "/" + name;
  if (!ros::master::execute("lookupNode", args, result, payload, false)) return -1;
  const std::string uri = static_cast<std::string>(payload);  // http://host:port/
  const std::string::size_type host_start = uri.find("//") + 2, colon = uri.rfind(':');
  if (host_start == std::string::npos + 2 || colon == std::string::npos || colon < host_start) return -1;
  const std::string host = uri.substr(host_start, colon - host_start);
  const int port = std::stoi(uri.substr(colon + 1));
  XmlRpc::XmlRpcClient client(host.c_str(), port, "/");
  XmlRpc::XmlRpcValue pid_args, pid_result;
  pid_args[0] = ros::this_node::getName();
  if (!client.execute("getPid", pid_args, pid_result) || pid_result.getType() != XmlRpc::XmlRpcValue::TypeArray ||
      pid_result.size() < 3 || static_cast<int>(pid_result[0]) != 1)
    return -1;
  return static_cast<int>(pid_result[2]);
}

// SIGSTOPs the given processes; SIGCONTs them when it goes out of scope (a failed assertion included).
class Stopped {
 public:
  explicit Stopped(std::vector<int> pids) : pids_(std::move(pids)) {
    for (int pid : pids_) kill(pid, SIGSTOP);
  }
  ~Stopped() {
    for (int pid : pids_) kill(pid, SIGCONT);
  }
  Stopped(const Stopped&) = delete;
  Stopped& operator=(const Stopped&) = delete;

 private:
  std::vector<int> pids_;
};

TEST(LoaderStall, EveryNodeletOutlivesItsStalledLoader) {
  // All seven loaded (their loaders exit only if a load fails).
  std::vector<std::string> before;
  test::waitFor(
      [&] {
        before = listed();
        return std::all_of(g_nodelets.begin(), g_nodelets.end(),
                           [&](const std::string& n) { return isListed(before, n); });
      },
      40.0, 0.2);
  for (const std::string& n : g_nodelets) ASSERT_TRUE(isListed(before, n)) << n << " never loaded";

  std::vector<int> pids;
  for (const std::string& n : g_nodelets) {
    const int pid = pidOf(n);
    ASSERT_GT(pid, 0) << "no pid for the loader of " << n;
    ASSERT_NE(pid, getpid());
    pids.push_back(pid);
  }
  {
    const Stopped stopped(pids);
    ros::WallDuration(15.0).sleep();  // a bond breaks within this (4 s heartbeat, 10 s connect timeout)
  }
  ros::WallDuration(1.0).sleep();
  const std::vector<std::string> after = listed();
  ASSERT_FALSE(after.empty()) << "the manager's list service did not answer";
  for (const std::string& n : g_nodelets)
    EXPECT_TRUE(isListed(after, n)) << n << " was unloaded while its loader stalled";
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "rostest_loader_stall");
  ros::NodeHandle pnh("~");
  pnh.param<std::string>("manager", g_manager, "stall_manager");
  pnh.getParam("nodelets", g_nodelets);  // service calls only: nothing to spin
  return RUN_ALL_TESTS();
}
