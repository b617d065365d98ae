// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>
#include <stdlib.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "omav_inspection/experiments/experiment.h"
#include "test_helpers.h"

using omav_inspection::Check;
using omav_inspection::experimentFromYaml;
using omav_inspection::experimentPlantOverrides;
using omav_inspection::ExperimentSpec;
using omav_inspection::loadExperiment;
using omav_inspection::loadVehicleModel;
using omav_inspection::MissionStep;
using omav_inspection::ropeAnchor_W;
using omav_inspection::Vector3;
using omav_inspection::test::near;
using omav_inspection::test::refusal;
using omav_inspection::test::sourcePath;

namespace {

constexpr double kToolLength = 0.55;  // [m] config/vehicle.yaml
const std::string kDir = sourcePath("config/experiments");

// What a file says, typed in from it; pull starts laid out by hand from first_pull_s, ramp_s, hold_s, rest_s.
struct Expected {
  const char* name;
  const char* preset;
  double duration_s;
  std::vector<double> starts;  // [s]
  double ramp_s, hold_s;
  std::vector<Vector3> forces;  // [N] base_link; a yaw pull: (0, torque / 0.55, 0)
  std::vector<double> torques;  // [N m] yaw_torque_nm as written
};

// rope pulls 1-3: 8 (after the take-off); 8 + 0.5 + 5 + 0.5 + 5 = 19. Pulls 4, 5 add 19 + 11 = 30.
const std::vector<Expected> kFiles = {
    {"estimator_step", "rope_pull_5", 16.0, {8.0}, 0.0, 6.0, {Vector3(-10, 0, 0)}, {0.0}},
    {"robust_com_mass", "rope_pull_5", 33.0, {}, 0.0, 0.0, {}, {}},
    {"robust_delay_mass", "rope_pull_5", 30.0, {10.0}, 0.5, 5.0, {Vector3(-25, 0, 0)}, {0.0}},
    {"rope_pull_1", "rope_pull_1", 31.0, {8.0, 19.0}, 0.5, 5.0, {Vector3(5, 0, 0), Vector3(5, 0, 0)}, {0, 0}},
    {"rope_pull_2", "rope_pull_2", 31.0, {8.0, 19.0}, 0.5, 5.0, {Vector3(3, 0, 0), Vector3(3, 0, 0)}, {0, 0}},
    {"rope_pull_3", "rope_pull_3", 31.0, {8.0, 19.0}, 0.5, 5.0, {Vector3(25, 0, 0), Vector3(25, 0, 0)}, {0, 0}},
    // 1 N m / 0.55 m = 1.818182 N along +y_b
    {"rope_pull_4",
     "rope_pull_4",
     42.0,
     {8.0, 19.0, 30.0},
     0.5,
     5.0,
     {Vector3(0, 1.818182, 0), Vector3(0, 1.818182, 0), Vector3(0, 1.818182, 0)},
     {1, 1, 1}},
    // 3 N m / 0.55 m = 5.454545 N along +y_b
    {"rope_pull_5",
     "rope_pull_5",
     42.0,
     {8.0, 19.0, 30.0},
     0.5,
     5.0,
     {Vector3(0, 5.454545, 0), Vector3(0, 5.454545, 0), Vector3(8, 0, 0)},
     {3, 3, 0}},
};

// A valid experiment as YAML text, for the refusals below to spoil.
const char* kValid = R"(
name: test_pull
scene: free_flight
arm_pitch_deg: 90.0
preset: rope_pull_3
estimation: external
duration_s: 10.0
reference: {position_m: [0.5, -1.0, 2.0], yaw_deg: 90.0}
pulls:
  first_pull_s: 4.0
  ramp_s: 0.5
  hold_s: 5.0
  rest_s: 5.0
  sequence:
    - {force_n: [-25.0, 0.0, 0.0]}
)";

ExperimentSpec fromText(const std::string& text, double tool_length_m = kToolLength) {
  return experimentFromYaml(YAML::Load(text), "my_file.yaml", tool_length_m);
}

// A fresh directory under /tmp, removed with the object.
class TempDir {
 public:
  TempDir() {
    char name[] = "/tmp/omav_test_experiment_XXXXXX";
    path_ = mkdtemp(name) ? name : "";
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  const std::string& path() const { return path_; }
  std::string write(const std::string& file, const std::string& text) const {
    std::ofstream(path_ + "/" + file) << text;
    return path_ + "/" + file;
  }

 private:
  std::string path_;
};

}  // namespace

TEST(Experiment, EveryFileReadsBackAsWritten) {
  for (const Expected& x : kFiles) {
    SCOPED_TRACE(x.name);
    const ExperimentSpec e = loadExperiment(x.name, kDir, kToolLength);
    EXPECT_EQ(e.name, x.name);
    EXPECT_EQ(e.scene, "free_flight");
    EXPECT_EQ(e.preset, x.preset);
    EXPECT_EQ(e.estimation, "external");
    EXPECT_FALSE(e.description.empty());
    EXPECT_DOUBLE_EQ(e.arm_pitch_deg, 90.0);
    EXPECT_DOUBLE_EQ(e.duration_s, x.duration_s);
    EXPECT_TRUE(near(e.reference_position_W, Vector3(0, 0, 1), 0.0));
    EXPECT_DOUBLE_EQ(e.reference_yaw_rad, 0.0);
    // one Check per entry of the file's checks: list (counted on the raw YAML, so a new check needs no edit here)
    EXPECT_EQ(e.checks.size(), YAML::LoadFile(kDir + "/" + x.name + ".yaml")["checks"].size());
    EXPECT_FALSE(e.checks.empty());
    ASSERT_EQ(e.pulls.size(), x.starts.size());
    for (std::size_t i = 0; i < e.pulls.size(); ++i) {
      SCOPED_TRACE(i);
      EXPECT_NEAR(e.pulls[i].start_s, x.starts[i], 1e-12);
      EXPECT_DOUBLE_EQ(e.pulls[i].ramp_s, x.ramp_s);
      EXPECT_DOUBLE_EQ(e.pulls[i].hold_s, x.hold_s);
      EXPECT_TRUE(near(e.pulls[i].force_B_n, x.forces[i], 1e-6));
      EXPECT_DOUBLE_EQ(e.pulls[i].yaw_torque_nm, x.torques[i]);
    }
  }
}

// Any file in the directory, known above or not, loads under its own name with at least one check.
TEST(Experiment, EveryFileInTheDirectoryLoads) {
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kDir)) {
    if (entry.path().extension() != ".yaml") continue;
    ++files;
    const std::string stem = entry.path().stem().string();
    SCOPED_TRACE(stem);
    ExperimentSpec e;
    ASSERT_NO_THROW(e = loadExperiment(entry.path().string(), "", kToolLength));
    EXPECT_EQ(e.name, stem);
    EXPECT_FALSE(e.checks.empty());
  }
  EXPECT_GE(files, static_cast<int>(kFiles.size()));
}

TEST(Experiment, PullTimesAndChecksOfOneFile) {
  const ExperimentSpec e = loadExperiment(sourcePath("config/experiments/rope_pull_3.yaml"), "", kToolLength);
  ASSERT_EQ(e.pulls.size(), 2u);
  // 8 + 0.5 + 5 = 13.5 end of hold, + 0.5 = 14 end; + 5 rest = 19; then 24.5 and 25.
  EXPECT_DOUBLE_EQ(e.pulls[0].holdEnd_s(), 13.5);
  EXPECT_DOUBLE_EQ(e.pulls[0].end_s(), 14.0);
  EXPECT_DOUBLE_EQ(e.pulls[1].holdEnd_s(), 24.5);
  EXPECT_DOUBLE_EQ(e.pulls[1].end_s(), 25.0);
  EXPECT_EQ(e.start, ExperimentSpec::Start::kGround);
  EXPECT_DOUBLE_EQ(e.measure_from_s, 6.0);
  EXPECT_EQ(loadExperiment("law_tool_frame", kDir, kToolLength).start, ExperimentSpec::Start::kHover);
  ASSERT_EQ(e.checks.size(), 3u);
  EXPECT_EQ(e.checks[0].quantity.path, "pulls[*].end_hold_along_pull_m");
  EXPECT_EQ(e.checks[0].relation, Check::Relation::kNear);
  EXPECT_EQ(e.checks[0].operand.path, "pulls[*].law_end_hold_along_pull_m");
  EXPECT_DOUBLE_EQ(e.checks[0].rel_tol, 0.15);
  EXPECT_EQ(e.checks[2].quantity.path, "pulls[*].peak_translation_m");
  EXPECT_EQ(e.checks[2].relation, Check::Relation::kLess);
  ASSERT_TRUE(e.checks[2].number.has_value());
  EXPECT_DOUBLE_EQ(*e.checks[2].number, 0.3);
  // The time-series check of estimator_step.
  const ExperimentSpec step = loadExperiment("estimator_step", kDir, kToolLength);
  ASSERT_EQ(step.checks.size(), 2u);
  EXPECT_EQ(step.checks[0].quantity.column, "est_fx");
  EXPECT_EQ(step.checks[0].quantity.divided_by, "gt_fx");
  EXPECT_DOUBLE_EQ(step.checks[0].quantity.at_s, 9.0);
  EXPECT_DOUBLE_EQ(*step.checks[0].number, 0.6321206);
}

TEST(Experiment, ReferenceYawInRadiansAndTorqueOverToolLength) {
  const ExperimentSpec e = fromText(kValid);
  EXPECT_TRUE(near(e.reference_position_W, Vector3(0.5, -1.0, 2.0), 0.0));
  EXPECT_NEAR(e.reference_yaw_rad, M_PI / 2.0, 1e-12);
  EXPECT_TRUE(e.description.empty());  // optional
  // A yaw pull with another tool length: 2 N m / 0.4 m = 5 N along +y_b; -1 N m -> -2.5 N.
  YAML::Node root = YAML::Load(kValid);
  root["duration_s"] = 30.0;
  root["pulls"]["sequence"][0] = YAML::Load("{yaw_torque_nm: 2.0}");
  root["pulls"]["sequence"].push_back(YAML::Load("{yaw_torque_nm: -1.0}"));
  const ExperimentSpec yaw = experimentFromYaml(root, "yaw.yaml", 0.4);
  ASSERT_EQ(yaw.pulls.size(), 2u);
  EXPECT_TRUE(near(yaw.pulls[0].force_B_n, Vector3(0, 5.0, 0), 1e-12));
  EXPECT_TRUE(near(yaw.pulls[1].force_B_n, Vector3(0, -2.5, 0), 1e-12));
  EXPECT_DOUBLE_EQ(yaw.pulls[1].yaw_torque_nm, -1.0);
  EXPECT_DOUBLE_EQ(yaw.pulls[1].start_s, 15.0);  // 4 + 0.5 + 5 + 0.5 + 5
}

// The realistic rope pulls: a rope from a world point 3 m beyond the tip along the pull, at the reference pose.
TEST(Experiment, RopePullsAndTheirAnchor) {
  for (int n = 1; n <= 5; ++n) {
    const ExperimentSpec e = loadExperiment("rope_pull_" + std::to_string(n), kDir, kToolLength);
    for (const auto& p : e.pulls) {
      EXPECT_TRUE(p.rope) << n;
      EXPECT_DOUBLE_EQ(p.rope_length_m, 3.0);
      EXPECT_DOUBLE_EQ(p.tremor_rms_n, 0.3);
    }
  }
  for (const char* law : {"law_body_translation", "law_body_rotation", "law_tool_frame"})
    for (const auto& p : loadExperiment(law, kDir, kToolLength).pulls) EXPECT_FALSE(p.rope) << law;
  // by hand: reference (0.5, -1, 2) at yaw 90 deg, tip 0.55 x_b -> (0.5, -0.45, 2); -x_b -> -y_W, 2 m of rope
  YAML::Node root = YAML::Load(kValid);
  root["pulls"]["rope"] = YAML::Load("{length_m: 2.0, tremor_rms_n: 0.5}");
  root["measure_from_s"] = 3.0;
  const ExperimentSpec e = experimentFromYaml(root, "rope.yaml", kToolLength);
  ASSERT_EQ(e.pulls.size(), 1u);
  EXPECT_DOUBLE_EQ(e.measure_from_s, 3.0);
  EXPECT_DOUBLE_EQ(e.pulls[0].tremor_rms_n, 0.5);
  const auto vehicle = loadVehicleModel(sourcePath("config/vehicle.yaml"));
  EXPECT_TRUE(near(ropeAnchor_W(e, e.pulls[0], vehicle), Vector3(0.5, -0.45 - 2.0, 2.0), 1e-12));
  // refusals: a short rope, an absurd tremor, measuring after the first pull started
  root["pulls"]["rope"] = YAML::Load("{length_m: 0.1, tremor_rms_n: 50.0}");
  const std::string msg = refusal([&] { experimentFromYaml(root, "rope.yaml", kToolLength); });
  EXPECT_NE(msg.find("rope.length_m"), std::string::npos) << msg;
  EXPECT_NE(msg.find("rope.tremor_rms_n"), std::string::npos) << msg;
  root["pulls"]["rope"] = YAML::Load("{length_m: 2.0, tremor_rms_n: 0.5}");
  root["measure_from_s"] = 5.0;
  EXPECT_NE(refusal([&] { experimentFromYaml(root, "rope.yaml", kToolLength); }).find("measure_from_s"),
            std::string::npos);
}

TEST(Experiment, ReportsEveryProblemAtOnceNamingTheFile) {
  const std::string msg = refusal([] {
    fromText(R"(
name: broken
arm_pitch_deg: ninety
preset: rope_pull_3
estimation: sideways
duration_s: 10.0
reference: {position_m: [0.0, 1.0], yaw_deg: 0.0}
pulls:
  first_pull_s: 1.0
  ramp_s: 0.5
  rest_s: 1.0
  sequence:
    - {force_n: [-5.0, 0.0, 0.0]}
    - {force: [1.0, 0.0, 0.0]}
checks:
  - {quantity: x, lt: 1, gt: 0}
)");
  });
  EXPECT_NE(msg.find("my_file.yaml"), std::string::npos) << msg;
  for (const char* key : {"scene", "arm_pitch_deg", "estimation", "reference.position_m", "pulls.hold_s",
                          "pulls.sequence[1].force_n", "checks[0].quantity"})
    EXPECT_NE(msg.find(key), std::string::npos) << key << " not in: " << msg;
  EXPECT_EQ(msg.find("pulls.sequence[0]"), std::string::npos) << msg;  // the good pull is not reported
  // The valid text is accepted (so the refusal above is about the spoiled keys).
  EXPECT_EQ(refusal([] { fromText(kValid); }), "");
}

TEST(Experiment, RefusesImpossibleDurationAndPullTiming) {
  auto with = [](const std::string& key, const std::string& value) {
    YAML::Node root = YAML::Load(kValid);
    if (key.rfind("pulls.", 0) == 0)
      root["pulls"][key.substr(6)] = YAML::Load(value);
    else
      root[key] = YAML::Load(value);
    return refusal([&] { experimentFromYaml(root, "my_file.yaml", kToolLength); });
  };
  EXPECT_NE(with("duration_s", "0.0").find("duration_s must be > 0"), std::string::npos);
  EXPECT_NE(with("duration_s", "-3").find("my_file.yaml"), std::string::npos);
  // The pull ends at 4 + 0.5 + 5 + 0.5 = 10 s: 10 s of run is enough, 9.9 s is not.
  EXPECT_EQ(with("duration_s", "10.0"), "");
  EXPECT_NE(with("duration_s", "9.9").find("the last pull ends after duration_s"), std::string::npos);
  // Each impossible timing is refused naming its own key and value.
  for (const auto& [key, value, shown] :
       std::vector<std::tuple<std::string, std::string, std::string>>{{"pulls.ramp_s", "-0.1", "-0.1"},
                                                                      {"pulls.hold_s", "0.0", "0"},
                                                                      {"pulls.rest_s", "-1.0", "-1"},
                                                                      {"pulls.first_pull_s", "-1", "-1"}})
    EXPECT_NE(with(key, value).find(key + " (= " + shown + " must be"), std::string::npos) << with(key, value);
  // A yaw-torque pull is a pure yaw torque only with the arm at 90 deg: refused elsewhere.
  YAML::Node yaw_at_30 = YAML::Load(kValid);
  yaw_at_30["arm_pitch_deg"] = 30.0;
  yaw_at_30["pulls"]["sequence"][0] = YAML::Load("{yaw_torque_nm: 1.0}");
  const std::string refused = refusal([&] { experimentFromYaml(yaw_at_30, "my_file.yaml", kToolLength); });
  EXPECT_NE(refused.find("pulls.sequence[0].yaw_torque_nm (needs arm_pitch_deg = 90"), std::string::npos) << refused;
  yaw_at_30["arm_pitch_deg"] = 90.0;  // the same pull with the arm at 90 deg is accepted
  EXPECT_EQ(refusal([&] { experimentFromYaml(yaw_at_30, "my_file.yaml", kToolLength); }), "");
  EXPECT_NE(with("pulls.sequence", "[]").find("pulls.sequence (missing or empty)"), std::string::npos);
  EXPECT_NE(with("pulls.sequence", "{a: 1}").find("pulls.sequence"), std::string::npos);
  // A step (ramp 0) and no rest are allowed.
  EXPECT_EQ(with("pulls.ramp_s", "0.0"), "");
  EXPECT_EQ(with("pulls.rest_s", "0.0"), "");
}

// A contact experiment: the planner's mission (its YAML handed on as written) and what it is evaluated against.
TEST(Experiment, MissionAndEvaluationReadBackAndAreRefusedWhenWrong) {
  const std::string mission =
      "[{step: approach, position_m: [0, 0, 1.2], yaw_deg: 0, standoff_m: 0.3}, {step: contact, depth_m: 0.1},"
      " {step: path, depth_m: 0.1, speed_m_s: 0.1, points_t_m: [[0, 0], [0, 0.2]]}, {step: retreat}]";
  YAML::Node root = YAML::Load(kValid);
  root["mission"] = YAML::Load(mission);
  root["mission_start_s"] = 2.0;
  root["evaluation"] = YAML::Load("{surface_normal: [-1, 0, 0], drawing_origin_m: [1.0, 0.0, 1.2]}");
  const ExperimentSpec e = experimentFromYaml(root, "my_file.yaml", kToolLength);
  ASSERT_EQ(e.mission.size(), 4u);
  EXPECT_EQ(e.mission[2].kind, MissionStep::Kind::kPath);
  ASSERT_EQ(e.mission[2].path_T.size(), 2u);
  EXPECT_DOUBLE_EQ(e.mission[2].path_T[1].y(), 0.2);
  EXPECT_DOUBLE_EQ(e.mission_start_s, 2.0);
  EXPECT_TRUE(e.has_evaluation);
  EXPECT_TRUE(e.surface_normal_W.isApprox(-Vector3::UnitX()));
  EXPECT_TRUE(e.drawing_origin_W.isApprox(Vector3(1.0, 0.0, 1.2)));
  // the YAML the planner gets is the same mission
  const ExperimentSpec again = [&] {
    YAML::Node r = YAML::Load(kValid);
    r["mission"] = YAML::Load(e.mission_yaml);
    return experimentFromYaml(r, "again.yaml", kToolLength);
  }();
  ASSERT_EQ(again.mission.size(), 4u);
  EXPECT_DOUBLE_EQ(again.mission[2].speed_m_s, 0.1);

  const auto refused = [&](const std::function<void(YAML::Node&)>& edit) {
    YAML::Node r = YAML::Clone(root);
    edit(r);
    return refusal([&] { experimentFromYaml(r, "my_file.yaml", kToolLength); });
  };
  // a malformed step is refused by the mission loader, naming the file and the step
  std::string why = refused([](YAML::Node& r) { r["mission"][1]["depth_m"] = "deep"; });
  EXPECT_NE(why.find("my_file.yaml"), std::string::npos) << why;
  EXPECT_NE(why.find("step 1 (contact).depth_m"), std::string::npos) << why;
  why = refused([](YAML::Node& r) { r["evaluation"]["surface_normal"] = YAML::Load("[-2, 0, 0]"); });
  EXPECT_NE(why.find("evaluation.surface_normal (must be a unit vector"), std::string::npos) << why;
  why = refused([](YAML::Node& r) { r["mission"] = YAML::Load("[{step: approach, position_m: [0, 0, 1]}]"); });
  EXPECT_NE(why.find("needs a mission with a path step"), std::string::npos) << why;
  why = refused([](YAML::Node& r) { r["mission_start_s"] = 99.0; });
  EXPECT_NE(why.find("mission_start_s must be in [0, duration_s)"), std::string::npos) << why;
}

// evaluation.ndt: one planned point per measure step, in the order of the steps.
TEST(Experiment, NdtEvaluationNeedsOnePointPerMeasureStep) {
  YAML::Node root = YAML::Load(kValid);
  root["mission"] = YAML::Load(
      "[{step: approach, position_m: [0.25, 0, 1.2]}, {step: contact, depth_m: 0.1}, {step: measure},"
      " {step: retreat}, {step: approach, position_m: [0.25, 0.05, 1.2]}, {step: contact, force_n: 2.5},"
      " {step: measure}, {step: retreat}]");
  root["evaluation"] = YAML::Load(
      "{ndt: {surface_normal: [-1, 0, 0], points: [{position_m: [1.0, 0.0, 1.2]}, {position_m: [1.0, 0.05, 1.2]}]}}");
  const ExperimentSpec e = experimentFromYaml(root, "ndt.yaml", kToolLength);
  EXPECT_TRUE(e.has_ndt_evaluation);
  EXPECT_FALSE(e.has_evaluation);
  ASSERT_EQ(e.ndt_points_W.size(), 2u);
  EXPECT_TRUE(e.ndt_points_W[1].isApprox(Vector3(1.0, 0.05, 1.2)));
  EXPECT_DOUBLE_EQ(e.mission[5].force_n, 2.5);
  YAML::Node one = YAML::Clone(root);
  one["evaluation"]["ndt"]["points"] = YAML::Load("[{position_m: [1.0, 0.0, 1.2]}]");
  const std::string why = refusal([&] { experimentFromYaml(one, "ndt.yaml", kToolLength); });
  EXPECT_NE(why.find("needs one point per measure step of the mission (1 points, 2 measure steps)"), std::string::npos)
      << why;
  YAML::Node bad = YAML::Clone(root);
  bad["evaluation"]["ndt"]["points"][0]["position_m"] = YAML::Load("[1.0, 0.0]");
  EXPECT_NE(refusal([&] { experimentFromYaml(bad, "ndt.yaml", kToolLength); }).find("evaluation.ndt.points[0]"),
            std::string::npos);
}

TEST(Experiment, UnreadableFileIsRefusedNamingIt) {
  const std::string msg = refusal([] { loadExperiment("no_such_experiment", kDir, kToolLength); });
  EXPECT_NE(msg.find("no_such_experiment.yaml"), std::string::npos) << msg;
  EXPECT_NE(refusal([] { experimentPlantOverrides("no_such_experiment", kDir); }), "");
}

TEST(Experiment, PlantOverridesAreTheFilesPlantSection) {
  const YAML::Node delay = YAML::Load(experimentPlantOverrides("robust_delay_mass", kDir));
  EXPECT_DOUBLE_EQ(delay["actuators"]["command_delay_s"].as<double>(), 0.008);
  EXPECT_DOUBLE_EQ(delay["model_errors"]["mass_error"].as<double>(), 0.20);
  EXPECT_DOUBLE_EQ(delay["model_errors"]["thrust_coefficient_error"].as<double>(), 0.0);
  const YAML::Node com = YAML::Load(experimentPlantOverrides("robust_com_mass", kDir));
  EXPECT_EQ(com["model_errors"]["com_offset_m"].as<std::vector<double>>(), (std::vector<double>{0.0, 0.02, 0.0}));
  EXPECT_DOUBLE_EQ(com["model_errors"]["mass_error"].as<double>(), 0.05);
  EXPECT_FALSE(com["actuators"]);
  // No plant section: "". A name is looked up in the given directory.
  TempDir dir;
  ASSERT_FALSE(dir.path().empty());
  dir.write("bare.yaml", kValid);
  dir.write("delayed.yaml", std::string(kValid) + "plant: {actuators: {command_delay_s: 0.012}}\n");
  EXPECT_EQ(experimentPlantOverrides("bare", dir.path()), "");
  const YAML::Node delayed = YAML::Load(experimentPlantOverrides("delayed", dir.path()));
  EXPECT_DOUBLE_EQ(delayed["actuators"]["command_delay_s"].as<double>(), 0.012);
  EXPECT_EQ(loadExperiment("delayed", dir.path(), kToolLength).name, "test_pull");
}

// The plant and the recorder refuse an experiment made for another arm than the one the stack was given.
TEST(Experiment, ArmPitchMustBeTheVehicles) {
  const ExperimentSpec e = loadExperiment("rope_pull_3", kDir, kToolLength);  // arm_pitch_deg: 90.0
  omav_inspection::VehicleModel at90;
  at90.tool_pitch_rad = 1.5707963267948966;
  EXPECT_EQ(refusal([&] { omav_inspection::checkArmPitch(e, at90); }), "");
  omav_inspection::VehicleModel at30 = at90;
  at30.tool_pitch_rad = 0.5235987755982988;
  const std::string what = refusal([&] { omav_inspection::checkArmPitch(e, at30); });
  EXPECT_NE(what.find("arm_pitch_deg = 90"), std::string::npos) << what;
  EXPECT_NE(what.find("at 30 deg"), std::string::npos) << what;
}

// `estimator:` names the wrench estimator's K_I (default the paper's; the nodelet refuses an unknown name) and
// `analysis:` an offline analysis the test and make demo run on the results: only known ones are accepted.
TEST(Experiment, EstimatorAndAnalysis) {
  const ExperimentSpec plain = fromText(kValid);
  EXPECT_EQ(plain.estimator, "paper");
  EXPECT_EQ(plain.analysis, "");
  const ExperimentSpec fast = fromText(std::string(kValid) + "estimator: fast\nanalysis: force_eval\n");
  EXPECT_EQ(fast.estimator, "fast");
  EXPECT_EQ(fast.analysis, "force_eval");
  const std::string refused = refusal([&] { fromText(std::string(kValid) + "analysis: rm_rf\n"); });
  EXPECT_NE(refused.find("analysis"), std::string::npos) << refused;
  EXPECT_NE(refused.find("rm_rf"), std::string::npos) << refused;
}

// rotor_failure: (issue 16) reads back as written in rotor_out_hover.yaml, defaults where the block is silent, and
// every impossible value is refused naming its key.
TEST(Experiment, RotorFailureReadsBackAndIsRefusedWhenWrong) {
  const ExperimentSpec hover = loadExperiment("rotor_out_hover", kDir, kToolLength);
  EXPECT_EQ(hover.rotor_failure.rotor, 2);
  EXPECT_DOUBLE_EQ(hover.rotor_failure.at_s, 10.0);
  EXPECT_DOUBLE_EQ(hover.rotor_failure.declared_at_s, 10.05);
  EXPECT_DOUBLE_EQ(hover.rotor_failure.window_s, 3.0);
  EXPECT_EQ(fromText(kValid).rotor_failure.rotor, -1) << "no block: no failure";
  const ExperimentSpec minimal =
      fromText(std::string(kValid) + "rotor_failure: {rotor: 11, at_s: 1, declared_at_s: 1}\n");
  EXPECT_EQ(minimal.rotor_failure.rotor, 11);
  EXPECT_DOUBLE_EQ(minimal.rotor_failure.window_s, 3.0);
  EXPECT_DOUBLE_EQ(minimal.rotor_failure.large_force_n, 1.0);
  for (const auto& [block, key] : std::vector<std::pair<std::string, std::string>>{
           {"{rotor: 12, at_s: 1, declared_at_s: 1}", "rotor_failure.rotor"},
           {"{rotor: 1.5, at_s: 1, declared_at_s: 1}", "rotor_failure.rotor"},
           {"{rotor: -1, at_s: 1, declared_at_s: 1}", "rotor_failure.rotor"},
           {"{rotor: 2, at_s: -1, declared_at_s: 1}", "rotor_failure.at_s"},
           {"{rotor: 2, at_s: 2, declared_at_s: 1.9}", "rotor_failure.declared_at_s"},
           {"{rotor: 2, at_s: 2, declared_at_s: 2, window_s: 0}", "rotor_failure.window_s"},
           {"{rotor: 2, at_s: 2, declared_at_s: 2, large_force_n: -1}", "rotor_failure.large_force_n"},
           {"{rotor: 2, at_s: 8, declared_at_s: 8}", "window_s is after duration_s"},
           {"{rotor: 2, declared_at_s: 8}", "rotor_failure.at_s"}}) {
    const std::string msg = refusal([&] { fromText(std::string(kValid) + "rotor_failure: " + block + "\n"); });
    EXPECT_NE(msg.find(key), std::string::npos) << block << ": " << msg;
  }
}
