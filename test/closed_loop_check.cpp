// SPDX-License-Identifier: BSD-3-Clause
// Checks one closed-loop experiment recorded by the experiment_recorder nodelet (results/<name>.yaml and .csv) against the
// paper's numbers (Section VI-B) and the impedance law's steady state. Every experiment asserts zero missed
// lockstep steps. The bounds are the paper's statements and the tolerances, not fitted to our runs.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <std_msgs/String.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

std::string g_name, g_results_dir;

// The recorder's verdict: its results path, or "error: ..." (then there is no point waiting).
std::string g_done;
void onDone(const std_msgs::String::ConstPtr& m) { g_done = m->data; }

YAML::Node waitForResults() {
  const std::string path = g_results_dir + "/" + g_name + ".yaml";
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(540.0);
  while (ros::WallTime::now() < end) {
    ros::spinOnce();
    if (g_done.rfind("error", 0) == 0) {
      ADD_FAILURE() << "the experiment recorder failed: " << g_done;
      return YAML::Node();
    }
    std::ifstream f(path);
    if (f.good()) {
      ros::WallDuration(0.2).sleep();  // the recorder writes the csv, then the yaml; let the write finish
      return YAML::LoadFile(path);
    }
    ros::WallDuration(0.2).sleep();
  }
  return YAML::Node();
}

int pulledAxis(const YAML::Node& pull) {  // the force axis of a force pull, tz for a torque pull
  if (pull["yaw_torque_nm"].as<double>() != 0.0) return 5;
  const auto f = pull["force_n"].as<std::vector<double>>();
  int axis = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(f[i]) > std::abs(f[axis])) axis = i;
  return axis;
}

// (t, estimate fx, ground truth fx) from the csv.
std::vector<std::array<double, 3>> readForceX(const std::string& path) {
  std::ifstream f(path);
  std::string line;
  std::getline(f, line);  // header: t, 7 pose, 7 reference, 6 estimate, 6 truth
  std::vector<std::array<double, 3>> out;
  while (std::getline(f, line)) {
    std::stringstream ss(line);
    std::vector<double> v;
    std::string cell;
    while (std::getline(ss, cell, ',')) v.push_back(std::stod(cell));
    if (v.size() >= 27) out.push_back({v[0], v[15], v[21]});
  }
  return out;
}

class ClosedLoop : public ::testing::Test {
 protected:
  void SetUp() override {
    r_ = waitForResults();
    ASSERT_TRUE(r_) << "no results from the experiment recorder for " << g_name << " in " << g_results_dir;
  }
  YAML::Node r_;
};

// Every experiment.
TEST_F(ClosedLoop, NoMissedLockstepSteps) {
  EXPECT_EQ(r_["missed_lockstep_steps"].as<long>(), 0);
}

// The law (issue 4): end-of-hold displacement per newton = 1 / (m* K~) and yaw per N m = 1 / (I*_zz K~_yaw),
// within 15 %; the runner writes the law's value next to ours.
TEST_F(ClosedLoop, RopePullEndOfHoldFollowsTheImpedanceLaw) {
  for (const auto& p : r_["pulls"]) {
    if (p["yaw_torque_nm"].as<double>() != 0.0) {
      const double law = p["law_end_hold_yaw_rad"].as<double>();
      EXPECT_NEAR(p["end_hold_yaw_rad"].as<double>(), law, 0.15 * law) << "yaw pull";
    } else {
      const double law = p["law_end_hold_along_pull_m"].as<double>();
      EXPECT_NEAR(p["end_hold_along_pull_m"].as<double>(), law, 0.15 * law) << "force pull";
    }
  }
}

// The estimator: in every pull, on the pulled axis, the end-of-hold mean is within 5 % of ground truth.
TEST_F(ClosedLoop, PullEstimateMatchesGroundTruthAtEndOfHold) {
  ASSERT_GT(r_["pulls"].size(), 0u);
  for (const auto& p : r_["pulls"]) {
    const int axis = pulledAxis(p);
    const double truth = p["end_hold_truth"][axis].as<double>();
    EXPECT_NEAR(p["end_hold_estimate"][axis].as<double>(), truth, 0.05 * std::abs(truth)) << "axis " << axis;
  }
}

// The paper's statements, Section VI-B.
TEST_F(ClosedLoop, RopePull3PeakBelow30cmUnder25N) {
  for (const auto& p : r_["pulls"]) EXPECT_LT(p["peak_translation_m"].as<double>(), 0.3);
}

TEST_F(ClosedLoop, RopePull4YawYieldsTranslationRejected) {
  for (const auto& p : r_["pulls"]) {
    EXPECT_GT(p["end_hold_yaw_rad"].as<double>(), 0.5) << "the yaw yields to 1 N m (I*_zz = 0.25)";
    EXPECT_LT(p["peak_translation_m"].as<double>(), 0.05) << "while translation is rejected";
  }
}

TEST_F(ClosedLoop, RopePull5YawAndForceRejected) {
  for (const auto& p : r_["pulls"]) {
    if (p["yaw_torque_nm"].as<double>() != 0.0)
      EXPECT_LE(p["peak_yaw_rad"].as<double>(), 0.5) << "yaw reduced to 0.5 rad under 3 N m";
    else
      EXPECT_LT(p["peak_translation_m"].as<double>(), 0.1) << "< 0.1 m under 8 N";
  }
}

// Eq. (3): under a step the estimate reaches 1 - 1/e = 63 % of the ground truth after 1/K_I (1 s), within 15 %.
TEST_F(ClosedLoop, EstimatorStepReaches63PercentAfterOneTimeConstant) {
  const double t_step = 4.0, time_constant = 1.0;  // config/experiments/estimator_step.yaml, controller.yaml K_I
  const auto series = readForceX(g_results_dir + "/" + g_name + ".csv");
  ASSERT_FALSE(series.empty());
  const std::array<double, 3>* at = nullptr;
  for (const auto& s : series)
    if (s[0] >= t_step + time_constant - 1e-9) {
      at = &s;
      break;
    }
  ASSERT_NE(at, nullptr);
  const double ratio = (*at)[1] / (*at)[2];
  EXPECT_NEAR(ratio, 1.0 - std::exp(-1.0), 0.15 * (1.0 - std::exp(-1.0))) << "estimate/truth at t = " << (*at)[0];
}

// Robustness (issue 4): a 2 cm COM offset and +5 % mass hover within 0.07 rad and 0.05 m after 5 s;
// twice the delay and +20 % mass stay stable through a 25 N pull.
TEST_F(ClosedLoop, RobustComMassHoversWithinBounds) {
  EXPECT_LT(r_["settled_attitude_error_rad"].as<double>(), 0.07);
  EXPECT_LT(r_["settled_position_error_m"].as<double>(), 0.05);
}

TEST_F(ClosedLoop, RobustDelayMassStableThroughA25NPull) {
  ASSERT_EQ(r_["pulls"].size(), 1u);
  EXPECT_LT(r_["pulls"][0]["peak_translation_m"].as<double>(), 0.4);
  EXPECT_LT(r_["max_attitude_error_rad"].as<double>(), 0.1);
  EXPECT_LE(r_["longest_actuator_limit_s"].as<double>(), 0.5);
}

// Which checks apply to which experiment (the rest are not run, rather than skipped).
std::string filterFor(const std::string& name) {
  std::string f = "ClosedLoop.NoMissedLockstepSteps";
  if (name.rfind("rope_pull_", 0) == 0)
    f += ":ClosedLoop.RopePullEndOfHoldFollowsTheImpedanceLaw:ClosedLoop.PullEstimateMatchesGroundTruthAtEndOfHold";
  if (name == "rope_pull_3") f += ":ClosedLoop.RopePull3*";
  if (name == "rope_pull_4") f += ":ClosedLoop.RopePull4*";
  if (name == "rope_pull_5") f += ":ClosedLoop.RopePull5*";
  if (name == "estimator_step") f += ":ClosedLoop.EstimatorStep*:ClosedLoop.PullEstimateMatchesGroundTruthAtEndOfHold";
  if (name == "robust_com_mass") f += ":ClosedLoop.RobustComMass*";
  if (name == "robust_delay_mass") f += ":ClosedLoop.RobustDelayMass*:ClosedLoop.PullEstimateMatchesGroundTruthAtEndOfHold";
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "closed_loop_check");
  ros::NodeHandle pnh("~");
  pnh.getParam("experiment", g_name);
  pnh.getParam("results_dir", g_results_dir);
  ::testing::GTEST_FLAG(filter) = filterFor(g_name);
  ros::NodeHandle nh;
  const ros::Subscriber done = nh.subscribe("experiment/done", 1, onDone);
  return RUN_ALL_TESTS();
}
