// SPDX-License-Identifier: BSD-3-Clause
// Ends an experiment run: waits for the recorder nodelet's experiment/done, prints where the results are and
// exits 0; exits 1, naming the reason, when the run cannot run or did not finish:
//  - the recorder failed (experiment/done "error: ...");
//  - a nodelet refused its parameters: its FATAL "refusing to start" (on /rosout_agg, or in this run's
//    rosout.log when it came before this node listened), an ERROR "refused its parameters" on /diagnostics,
//    or one of ~wired_nodelets not wired within ~wired_timeout_s (the plant then waits for it forever);
//  - the run did not finish within ~max_wall_s of wall time, or was interrupted.
// experiment.launch marks it required, so the run ends with it. roslaunch itself exits 0 whatever a required
// node returns: ~status_file (optional) gets one line, "ok <results yaml>" or "failed: <reason>", for scripts.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>
#include <std_msgs/String.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

namespace {

// What went wrong, first reason first; FATAL messages of the run, for the reason of a refusal.
struct Findings {
  std::vector<std::string> failures;
  std::vector<std::string> fatals;
  void fatal(const std::string& text) {
    for (const std::string& f : fatals)
      if (f == text) return;
    fatals.push_back(text);
    if (text.find("refusing to start") != std::string::npos) failures.push_back("refused its parameters: " + text);
  }
};

// This run's rosout.log (<ROS_LOG_DIR | ROS_HOME/log | ~/.ros/log>/<run_id>/rosout.log): the FATAL messages
// published before this node subscribed to /rosout_agg are only there.
std::string rosoutLogPath() {
  std::string run_id;
  if (!ros::param::get("/run_id", run_id) || run_id.empty()) return "";
  std::string dir;
  if (const char* d = std::getenv("ROS_LOG_DIR"))
    dir = d;
  else if (const char* h = std::getenv("ROS_HOME"))
    dir = std::string(h) + "/log";
  else if (const char* home = std::getenv("HOME"))
    dir = std::string(home) + "/.ros/log";
  return dir.empty() ? "" : dir + "/" + run_id + "/rosout.log";
}

// Reads the lines added to `path` since `*offset`: a line "<stamp> FATAL <node> [...] [topics: ...] <message>".
void scanRosoutLog(const std::string& path, std::streamoff* offset, Findings* findings) {
  if (path.empty()) return;
  std::ifstream in(path);
  if (!in) return;
  in.seekg(*offset);
  std::string line;
  while (std::getline(in, line)) {
    if (in.eof()) break;  // a line still being written: read it next time
    *offset = in.tellg();
    if (line.find(" FATAL ") == std::string::npos ||
        line.find(" FATAL " + ros::this_node::getName() + " ") != std::string::npos)
      continue;  // not a FATAL, or this node's own
    const std::size_t topics = line.find("] [topics:");
    const std::size_t end = topics == std::string::npos ? std::string::npos : line.find("] ", topics + 2);
    findings->fatal(end == std::string::npos ? line : line.substr(end + 2));
  }
}

std::string seconds(double s) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g s", s);
  return text;
}

int finish(const std::string& status_file, const Findings& f, const std::string& results) {
  std::string status;
  if (f.failures.empty()) {
    ROS_INFO("experiment_runner: results in %s", results.c_str());
    status = "ok " + results;
  } else {
    status = "failed: " + f.failures.front();
    for (std::size_t i = 1; i < f.failures.size(); ++i) status += "; " + f.failures[i];
    ROS_FATAL("experiment_runner: the run FAILED: %s", status.substr(8).c_str());
    for (const std::string& fatal : f.fatals) ROS_FATAL("experiment_runner:   FATAL of the run: %s", fatal.c_str());
  }
  if (!status_file.empty()) std::ofstream(status_file) << status << "\n";
  return f.failures.empty() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "experiment_runner");
  ros::NodeHandle nh, pnh("~");
  const double max_wall_s = pnh.param("max_wall_s", 600.0);           // [s] wall: the whole run
  const double wired_timeout_s = pnh.param("wired_timeout_s", 60.0);  // [s] wall: the stack's start-up
  const std::string status_file = pnh.param<std::string>("status_file", "");
  std::vector<std::string> wired_nodelets;  // default: what the lockstep plant waits for
  if (!pnh.getParam("wired_nodelets", wired_nodelets)) nh.getParam("plant_sim/lockstep_waits_for", wired_nodelets);
  if (!status_file.empty()) std::ofstream(status_file) << "running\n";

  Findings findings;
  std::string result;
  const ros::Subscriber done_sub = nh.subscribe<std_msgs::String>(
      "experiment/done", 1, [&](const std_msgs::String::ConstPtr& m) { result = m->data; });
  const ros::Subscriber log_sub =
      nh.subscribe<rosgraph_msgs::Log>("/rosout_agg", 100, [&](const rosgraph_msgs::Log::ConstPtr& m) {
        if (m->level == rosgraph_msgs::Log::FATAL) findings.fatal(m->msg);
      });
  const ros::Subscriber diag_sub = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 100, [&](const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
        for (const auto& s : m->status)
          if (s.level == diagnostic_msgs::DiagnosticStatus::ERROR &&
              s.message.find("refused its parameters") != std::string::npos)
            findings.failures.push_back(s.name + ": " + s.message);
      });

  const std::string log_path = rosoutLogPath();
  std::streamoff log_offset = 0;
  const ros::WallTime start = ros::WallTime::now();
  ros::WallTime next_scan = start;
  bool wired_checked = false;
  while (findings.failures.empty() && result.empty()) {
    if (!ros::ok()) {
      findings.failures.push_back("interrupted before the run finished");
      break;
    }
    ros::spinOnce();
    const ros::WallTime now = ros::WallTime::now();
    if (now >= next_scan) {
      scanRosoutLog(log_path, &log_offset, &findings);
      next_scan = now + ros::WallDuration(1.0);
    }
    const double elapsed_s = (now - start).toSec();
    if (!wired_checked && elapsed_s > wired_timeout_s) {
      wired_checked = true;
      for (const std::string& name : wired_nodelets) {
        bool wired = false;
        if (!nh.getParam(name + "/wired", wired) || !wired)
          findings.failures.push_back(name + ": not wired after " + seconds(wired_timeout_s) +
                                      " (refused its parameters or never loaded; see its FATAL)");
      }
    }
    if (elapsed_s > max_wall_s)
      findings.failures.push_back("not finished within ~max_wall_s = " + seconds(max_wall_s) + " of wall time");
    ros::WallDuration(0.05).sleep();
  }
  if (result.rfind("error", 0) == 0) findings.failures.insert(findings.failures.begin(), "the recorder: " + result);
  scanRosoutLog(log_path, &log_offset, &findings);  // the reason of a refusal, if it is there
  return finish(status_file, findings, result);
}
