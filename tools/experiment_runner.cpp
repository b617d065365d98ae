// SPDX-License-Identifier: BSD-3-Clause
// Ends an experiment run: waits for the recorder nodelet's experiment/done, prints where the results are and
// exits (0 on success, 1 on a recorder error). experiment.launch marks it required, so the run ends with it.
#include <ros/ros.h>
#include <std_msgs/String.h>

#include <string>

int main(int argc, char** argv) {
  ros::init(argc, argv, "experiment_runner");
  ros::NodeHandle nh;
  std::string result;
  const ros::Subscriber sub = nh.subscribe<std_msgs::String>(
      "experiment/done", 1, [&](const std_msgs::String::ConstPtr& m) { result = m->data; });
  while (ros::ok() && result.empty()) {
    ros::spinOnce();
    ros::WallDuration(0.05).sleep();
  }
  if (result.rfind("error", 0) == 0) {
    ROS_FATAL("experiment_runner: the recorder failed: %s", result.c_str());
    return 1;
  }
  ROS_INFO("experiment_runner: results in %s", result.c_str());
  return 0;
}
