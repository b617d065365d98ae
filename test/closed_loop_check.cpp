// SPDX-License-Identifier: BSD-3-Clause
// Checks one closed-loop experiment (test/closed_loop.test.in): waits for the experiment recorder's
// experiment/done, then evaluates every check its file states (config/experiments/<name>.yaml, `checks:`) and
// the universal ones (zero missed lockstep steps) on results/<name>.{yaml,csv}, one gtest per check. The
// bounds are the paper's statements, the law and the issues' tolerances, written in the experiment file; no
// check is chosen here.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <std_msgs/String.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "omav_inspection/common/yaml_reader.h"
#include "omav_inspection/experiments/checks.h"

namespace {

using omav_inspection::Check;
using omav_inspection::ExperimentResults;

std::string g_done;  // the recorder's verdict: its results path, or "error: ..."
// [s] wall time for the lockstep plant's first sample (the stack loads, every nodelet wires up: ~5 s here)
constexpr double kClockStartLimit_s = 120.0;
void onDone(const std_msgs::String::ConstPtr& m) { g_done = m->data; }

// Waits (wall time, the run itself is on sim time) for the recorder to finish this run: at most timeout_s, and
// at most grace_s once the sim clock is past the run's end (a recorder that died, a nodelet that was unloaded:
// the plant runs on and the test fails in seconds, not at its time limit), at most kClockStartLimit_s for the
// clock to start (a plant that never loaded). *why says which ended the wait.
bool waitForDone(double timeout_s, double run_end_s, double grace_s, std::string* why) {
  ros::NodeHandle nh;
  const ros::Subscriber done = nh.subscribe("experiment/done", 1, onDone);
  const ros::WallTime start = ros::WallTime::now(), end = start + ros::WallDuration(timeout_s);
  std::optional<ros::WallTime> past_end;  // when the clock was first seen past the run's end
  char text[160];
  while (ros::ok() && g_done.empty() && ros::WallTime::now() < end) {
    ros::spinOnce();
    const double now_s = ros::Time::now().toSec();
    if (now_s == 0.0 && (ros::WallTime::now() - start).toSec() > kClockStartLimit_s) {
      std::snprintf(text, sizeof(text), "no sim clock after %.0f s (wall): the plant never started",
                    kClockStartLimit_s);
      *why = text;
      return false;
    }
    if (!past_end && now_s > run_end_s) past_end = ros::WallTime::now();
    if (past_end && (ros::WallTime::now() - *past_end).toSec() > grace_s) {
      std::snprintf(text, sizeof(text), "the sim clock passed the run's end (%.1f s) %.0f s (wall) ago", run_end_s,
                    grace_s);
      *why = text;
      return false;
    }
    ros::WallDuration(0.1).sleep();
  }
  std::snprintf(text, sizeof(text), "none within %.0f s (wall)", timeout_s);
  if (g_done.empty()) *why = text;
  return !g_done.empty();
}

class CheckTest : public ::testing::Test {
 public:
  CheckTest(Check check, std::shared_ptr<const ExperimentResults> own, std::string results_dir,
            std::string experiments_dir)
      : check_(std::move(check)),
        own_(std::move(own)),
        results_dir_(std::move(results_dir)),
        experiments_dir_(std::move(experiments_dir)) {}

  void TestBody() override {
    std::map<std::string, std::unique_ptr<ExperimentResults>> others;
    auto other = [&](const std::string& name) -> const ExperimentResults* {
      try {
        if (!others.count(name)) {
          // Results older than their experiment file belong to another version of it (ctest also clears the
          // results directory before the closed-loop tests and runs `name` first, as a fixture).
          const std::string results = results_dir_ + "/" + name + ".yaml";
          const std::string file = omav_inspection::resolveConfigPath(name, experiments_dir_);
          if (std::filesystem::exists(results) && std::filesystem::exists(file) &&
              std::filesystem::last_write_time(results) < std::filesystem::last_write_time(file))
            throw std::invalid_argument(results + " is older than " + file + ": run " + name + " again");
          others[name] =
              std::make_unique<ExperimentResults>(omav_inspection::loadExperimentResults(results_dir_, name));
        }
        return others[name].get();
      } catch (const std::exception& e) {
        ADD_FAILURE() << e.what();
        return nullptr;
      }
    };
    const auto outcomes = omav_inspection::evaluateCheck(check_, *own_, other);
    ASSERT_FALSE(outcomes.empty()) << check_.describe();
    for (const auto& o : outcomes) EXPECT_TRUE(o.passed) << o.what << ": " << o.detail;
  }

 private:
  Check check_;
  std::shared_ptr<const ExperimentResults> own_;
  std::string results_dir_;
  std::string experiments_dir_;
};

// A gtest name from a check: its quantity, letters, digits and underscores only.
std::string testName(std::size_t index, const Check& c) {
  std::string name = std::to_string(index) + "_" + c.quantity.describe();
  for (char& ch : name)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return name;
}

void registerFailure(const std::string& name, const std::string& why) {
  ::testing::RegisterTest("ClosedLoop", name.c_str(), nullptr, nullptr, __FILE__, __LINE__,
                          [why]() -> ::testing::Test* {
                            struct Failure : ::testing::Test {
                              explicit Failure(std::string w) : why(std::move(w)) {}
                              void TestBody() override { FAIL() << why; }
                              std::string why;
                            };
                            return new Failure(why);
                          });
}

// Runs scripts/<analysis>.py <results_dir> <name> (it adds its section to the results), echoing what it prints
// (the tables beside the paper's); false, with its output and exit status in *why, if it fails.
bool runAnalysis(const std::string& scripts_dir, const std::string& analysis, const std::string& results_dir,
                 const std::string& name, std::string* why) {
  const std::string command =
      "/usr/bin/python3 '" + scripts_dir + "/" + analysis + ".py' '" + results_dir + "' '" + name + "' 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) {
    *why = "cannot run " + command;
    return false;
  }
  std::string output;
  char buffer[512];
  while (std::fgets(buffer, sizeof(buffer), pipe) != nullptr) output += buffer;
  const int status = pclose(pipe);
  std::printf("%s", output.c_str());
  if (status != 0) {
    *why = command + " failed (status " + std::to_string(status) + "): " + output;
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "closed_loop_check");
  ros::NodeHandle pnh("~");
  std::string name, experiments_dir, results_dir;
  pnh.getParam("experiment", name);
  pnh.getParam("experiments_dir", experiments_dir);
  pnh.getParam("results_dir", results_dir);

  std::string scripts_dir;
  pnh.getParam("scripts_dir", scripts_dir);

  std::vector<Check> checks = omav_inspection::universalChecks();
  double duration_s = 0.0;
  std::string analysis;  // the offline analysis the file names (`analysis:`), run on the results before the checks
  try {
    const std::string path = omav_inspection::resolveConfigPath(name, experiments_dir);
    omav_inspection::YamlReader reader = omav_inspection::YamlReader::fromFile(path, "experiment");
    duration_s = reader.number("duration_s");
    if (reader.has("analysis")) analysis = reader.text("analysis");
    const std::vector<Check> stated = omav_inspection::checksFromYaml(reader);
    reader.throwIfProblems();
    if (stated.empty()) throw std::invalid_argument(path + " states no checks: an experiment must assert something");
    checks.insert(checks.end(), stated.begin(), stated.end());
  } catch (const std::exception& e) {
    registerFailure("ExperimentFile", e.what());
    return RUN_ALL_TESTS();
  }

  // 30 s of wall time past the run's end: the recorder writes its files in about one.
  std::string why;
  if (!waitForDone(540.0, duration_s, 30.0, &why)) {
    registerFailure("Results", "no experiment/done from the recorder for " + name + ": " + why);
  } else if (g_done.rfind("error", 0) == 0) {
    registerFailure("Results", "the experiment recorder failed: " + g_done);
  } else if (!analysis.empty() && !runAnalysis(scripts_dir, analysis, results_dir, name, &why)) {
    registerFailure("Analysis", why);
  } else {
    try {
      auto own = std::make_shared<const ExperimentResults>(omav_inspection::loadExperimentResults(results_dir, name));
      for (std::size_t i = 0; i < checks.size(); ++i) {
        const Check c = checks[i];
        ::testing::RegisterTest("ClosedLoop", testName(i, c).c_str(), nullptr, c.describe().c_str(), __FILE__, __LINE__,
                                [c, own, results_dir, experiments_dir]() -> ::testing::Test* {
                                  return new CheckTest(c, own, results_dir, experiments_dir);
                                });
      }
    } catch (const std::exception& e) {
      registerFailure("Results", e.what());
    }
  }
  return RUN_ALL_TESTS();
}
