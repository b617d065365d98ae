// SPDX-License-Identifier: BSD-3-Clause
// ContactDetector against hand-made wrench sequences, and the YAML loaders of the planner: controller.yaml's
// `surface_planner` and `contact` blocks and a mission. Known answers only; z_t from the geometry of
// config/vehicle.yaml (z_t declined by phi_t from -z_b toward +x_b).
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "omav_inspection/common/vehicle_model.h"
#include "omav_inspection/planning/mission.h"
#include "test_helpers.h"

namespace {

using omav_inspection::ContactDetector;
using omav_inspection::ContactDetectorParams;
using omav_inspection::MissionStep;
using omav_inspection::Quaternion;
using omav_inspection::SurfacePlannerParams;
using omav_inspection::Vector2;
using omav_inspection::Vector3;
using omav_inspection::Wrench;
using omav_inspection::test::near;
using omav_inspection::test::refusal;
using omav_inspection::test::sourcePath;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const Vector3 kZt90(1.0, 0.0, 0.0);  // z_t at phi_t = 90 deg: along +x_b

// The estimate of a surface pushing back with `push_n` against the tool axis z_t: f = -push z_t.
Wrench pushing(double push_n, const Vector3& z_t_B) {
  Wrench w = Wrench::Zero();
  w.head<3>() = -push_n * z_t_B;
  return w;
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// Feeds `n` estimates of `push_n` along z_t = +x_b and returns the state after the last.
bool feed(ContactDetector* d, double push_n, int n) {
  bool state = d->inContact();
  for (int i = 0; i < n; ++i) state = d->update(pushing(push_n, kZt90), kZt90);
  return state;
}

// The thresholds the hand-made sequences below are written for (not the defaults: those may be retuned).
ContactDetectorParams handParams() {
  ContactDetectorParams p;
  p.on_force_n = 1.5, p.off_force_n = 0.5, p.on_samples = 5, p.off_samples = 25;
  return p;
}

TEST(ContactDetector, PushRampEntersAfterOnSamplesAboveTheThreshold) {
  ContactDetector d(handParams());  // on 1.5 N for 5 samples
  // push 0.25 k: 1.5 N (k = 6) is not above, k = 7..11 are the five above: contact at k = 11.
  for (int k = 0; k <= 14; ++k) {
    const bool state = d.update(pushing(0.25 * k, kZt90), kZt90);
    EXPECT_EQ(state, k >= 11) << "k = " << k;
    EXPECT_DOUBLE_EQ(d.pushForce_n(), 0.25 * k);
  }
  EXPECT_EQ(d.entries(), 1u);
  EXPECT_EQ(d.exits(), 0u);
}

TEST(ContactDetector, AShortPushIsNotContactAndABreakRestartsTheRun) {
  ContactDetector d(handParams());
  EXPECT_FALSE(feed(&d, 2.0, 4));  // four above
  EXPECT_FALSE(feed(&d, 1.0, 1));  // inside the band: the run restarts
  EXPECT_FALSE(feed(&d, 2.0, 4));
  EXPECT_TRUE(feed(&d, 2.0, 1));
  EXPECT_EQ(d.entries(), 1u);
}

TEST(ContactDetector, ChatterShorterThanOffSamplesIsNotAnExit) {
  ContactDetector d(handParams());  // off 0.5 N for 25 samples
  ASSERT_TRUE(feed(&d, 2.0, 5));
  for (int bounce = 0; bounce < 10; ++bounce) {
    EXPECT_TRUE(feed(&d, 0.2, 24)) << bounce;  // a slide's chatter: 24 below, then one push
    EXPECT_TRUE(feed(&d, 2.0, 1)) << bounce;
  }
  EXPECT_TRUE(feed(&d, 1.0, 500));  // inside the band: kept however long
  EXPECT_TRUE(feed(&d, 0.2, 24));
  EXPECT_FALSE(feed(&d, 0.2, 1));  // the 25th in a row
  EXPECT_EQ(d.entries(), 1u);
  EXPECT_EQ(d.exits(), 1u);
}

TEST(ContactDetector, APullAwayFromTheSurfaceIsNotContact) {
  ContactDetector d(handParams());
  // The external force along +z_t (a rope pulling the tool away): push = -f . z_t = -3 N.
  Wrench pull = Wrench::Zero();
  pull.head<3>() = 3.0 * kZt90;
  for (int i = 0; i < 100; ++i) EXPECT_FALSE(d.update(pull, kZt90));
  EXPECT_DOUBLE_EQ(d.pushForce_n(), -3.0);
  // A force across z_t (along y_b, z_b) and a torque push nothing.
  EXPECT_FALSE(feed(&d, 0.0, 1));
  for (int i = 0; i < 100; ++i) EXPECT_FALSE(d.update(omav_inspection::test::wrench(0, 5, -5, 2, 2, 2), kZt90));
  EXPECT_DOUBLE_EQ(d.pushForce_n(), 0.0);
  EXPECT_EQ(d.entries(), 0u);
}

TEST(ContactDetector, NonFiniteEstimatesChangeNothing) {
  ContactDetector d(handParams());
  Wrench bad = pushing(2.0, kZt90);
  bad[0] = kNaN;
  EXPECT_FALSE(feed(&d, 2.0, 4));
  EXPECT_FALSE(d.update(bad, kZt90));                                // neither counted nor a break of the run
  EXPECT_FALSE(d.update(pushing(2.0, kZt90), Vector3(kNaN, 0, 0)));  // a non-finite axis
  EXPECT_FALSE(d.update(pushing(2.0, kZt90), Vector3::Zero()));      // a degenerate one
  EXPECT_DOUBLE_EQ(d.pushForce_n(), 2.0);
  EXPECT_TRUE(feed(&d, 2.0, 1));  // the fifth finite estimate above
  bad[0] = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 100; ++i) EXPECT_TRUE(d.update(bad, kZt90));
  EXPECT_DOUBLE_EQ(d.pushForce_n(), 2.0);  // the last finite estimate
  EXPECT_EQ(d.entries(), 1u);
  EXPECT_EQ(d.exits(), 0u);
}

TEST(ContactDetector, EntriesAndExitsAreCountedAndResetClearsThem) {
  ContactDetectorParams p;
  p.on_samples = 1;
  p.off_samples = 1;
  ContactDetector d(p);
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(feed(&d, 2.0, 1));
    EXPECT_FALSE(feed(&d, 0.1, 1));
  }
  EXPECT_EQ(d.entries(), 3u);
  EXPECT_EQ(d.exits(), 3u);
  EXPECT_TRUE(feed(&d, 2.0, 1));
  d.reset();
  EXPECT_FALSE(d.inContact());
  EXPECT_EQ(d.entries(), 0u);
  EXPECT_EQ(d.exits(), 0u);
  EXPECT_EQ(d.pushForce_n(), 0.0);
}

TEST(ContactDetector, ToolAxisAtThirtyDegreesFromVehicleYaml) {
  omav_inspection::VehicleModel v = omav_inspection::loadVehicleModel(sourcePath("config/vehicle.yaml"));
  v.tool_pitch_rad = 30.0 * M_PI / 180.0;
  // By hand: z_t = cos(phi_t) (-z_b) + sin(phi_t) x_b = (0.5, 0, -sqrt(3)/2).
  const Vector3 z_t(0.5, 0.0, -std::sqrt(3.0) / 2.0);
  EXPECT_TRUE(near(v.R_BT().col(2), z_t, 1e-12));
  ContactDetector d(handParams());
  // The surface pushes the tip back with 2 N along -z_t: f_B = (-1, 0, sqrt(3)).
  EXPECT_FALSE(d.update(omav_inspection::test::wrench(-1.0, 0.0, std::sqrt(3.0), 0, 0, 0), z_t));
  EXPECT_NEAR(d.pushForce_n(), 2.0, 1e-12);
  // 2 N against x_b alone pushes 2 sin(30 deg) = 1 N along z_t: not enough.
  EXPECT_FALSE(feed(&d, 0.0, 1));
  for (int i = 0; i < 10; ++i) EXPECT_FALSE(d.update(omav_inspection::test::wrench(-2, 0, 0, 0, 0, 0), z_t));
  EXPECT_NEAR(d.pushForce_n(), 1.0, 1e-12);
  // A 4 N push against x_b is 2 N along z_t: contact after on_samples.
  for (int i = 0; i < 5; ++i) d.update(omav_inspection::test::wrench(-4, 0, 0, 0, 0, 0), z_t);
  EXPECT_TRUE(d.inContact());
}

TEST(ContactDetector, ValidateNamesTheFieldAndValue) {
  EXPECT_NO_THROW(ContactDetectorParams{}.validate());
  const auto refused = [](const ContactDetectorParams& p) { return refusal([&] { ContactDetector d(p); }); };
  ContactDetectorParams p;
  p.off_force_n = p.on_force_n;  // no band
  EXPECT_TRUE(contains(refused(p), "contact.off_force_n = 1 must be < on_force_n")) << refused(p);
  p = {};
  p.off_force_n = 2.0;
  EXPECT_TRUE(contains(refused(p), "contact.off_force_n = 2")) << refused(p);
  p = {};
  p.off_force_n = 0.0;
  EXPECT_TRUE(contains(refused(p), "contact.off_force_n = 0 must be finite and > 0")) << refused(p);
  p = {};
  p.on_force_n = kNaN;
  EXPECT_TRUE(contains(refused(p), "contact.on_force_n = nan must be finite and > 0")) << refused(p);
  p = {};
  p.on_force_n = -1.0;
  EXPECT_TRUE(contains(refused(p), "contact.on_force_n = -1")) << refused(p);
  p = {};
  p.on_samples = 0;
  EXPECT_TRUE(contains(refused(p), "contact.on_samples = 0 must be in [1, 1000]")) << refused(p);
  p = {};
  p.off_samples = 1001;
  EXPECT_TRUE(contains(refused(p), "contact.off_samples = 1001 must be in [1, 1000]")) << refused(p);
  p.on_samples = 1000;  // the bounds themselves are fine
  p.off_samples = 1;
  EXPECT_EQ(refused(p), "");
}

// --- controller.yaml ---

TEST(PlannerParamsFromYaml, TheRealControllerYamlHoldsTheHeaderDefaults) {
  const YAML::Node root = YAML::LoadFile(sourcePath("config/controller.yaml"));
  const SurfacePlannerParams p = omav_inspection::surfacePlannerParamsFromYaml(root, "config/controller.yaml");
  const SurfacePlannerParams d;
  EXPECT_EQ(p.horizon_s, d.horizon_s);
  EXPECT_EQ(p.knot_dt_s, d.knot_dt_s);
  EXPECT_EQ(p.max_speed_m_s, d.max_speed_m_s);
  EXPECT_EQ(p.max_acceleration_m_s2, d.max_acceleration_m_s2);
  EXPECT_EQ(p.max_rotation_rate_rad_s, d.max_rotation_rate_rad_s);
  EXPECT_EQ(p.blend_s, d.blend_s);
  EXPECT_EQ(p.max_depth_m, d.max_depth_m);
  EXPECT_EQ(p.stable_normal_deg, d.stable_normal_deg);
  EXPECT_EQ(p.stable_distance_m, d.stable_distance_m);
  EXPECT_EQ(p.stable_updates, d.stable_updates);
  EXPECT_EQ(p.max_estimate_age_s, d.max_estimate_age_s);
  EXPECT_EQ(p.lost_hold_s, d.lost_hold_s);
  EXPECT_EQ(p.lost_retreat_s, d.lost_retreat_s);
  EXPECT_EQ(p.reached_m, d.reached_m);
  EXPECT_EQ(p.vertical_deg, d.vertical_deg);
  EXPECT_EQ(p.max_push_fraction, d.max_push_fraction);
  const ContactDetectorParams c = omav_inspection::contactDetectorParamsFromYaml(root, "config/controller.yaml");
  const ContactDetectorParams e;
  EXPECT_EQ(c.on_force_n, e.on_force_n);
  EXPECT_EQ(c.off_force_n, e.off_force_n);
  EXPECT_EQ(c.on_samples, e.on_samples);
  EXPECT_EQ(c.off_samples, e.off_samples);
}

TEST(PlannerParamsFromYaml, EveryProblemAtOnceNamingTheSource) {
  YAML::Node root = YAML::LoadFile(sourcePath("config/controller.yaml"));
  root["surface_planner"].remove("blend_s");
  root["surface_planner"]["max_depth"] = 0.8;  // a typo would be a setting silently ignored
  root["surface_planner"]["stable_updates"] = 2.5;
  const std::string msg = refusal([&] { omav_inspection::surfacePlannerParamsFromYaml(root, "c.yaml"); });
  EXPECT_TRUE(contains(msg, "controller config (c.yaml): missing or malformed keys:")) << msg;
  EXPECT_TRUE(contains(msg, "surface_planner.blend_s (missing or not a number)")) << msg;
  EXPECT_TRUE(contains(msg, "surface_planner.max_depth (unknown key")) << msg;
  EXPECT_TRUE(contains(msg, "surface_planner.stable_updates (must be a whole number)")) << msg;

  root = YAML::LoadFile(sourcePath("config/controller.yaml"));
  root["surface_planner"]["max_depth_m"] = 0.5;  // validate()'s refusal, with the source
  const std::string depth = refusal([&] { omav_inspection::surfacePlannerParamsFromYaml(root, "c.yaml"); });
  EXPECT_TRUE(contains(depth, "controller config (c.yaml): surface_planner.max_depth_m = 0.5")) << depth;

  root["contact"]["off_force_n"] = 3.0;
  root["contact"]["on_samples"] = "five";
  const std::string contact = refusal([&] { omav_inspection::contactDetectorParamsFromYaml(root, "c.yaml"); });
  EXPECT_TRUE(contains(contact, "controller config (c.yaml): missing or malformed keys:")) << contact;
  EXPECT_TRUE(contains(contact, "contact.on_samples (not a number: 'five')")) << contact;
  root["contact"]["on_samples"] = 5;
  const std::string band = refusal([&] { omav_inspection::contactDetectorParamsFromYaml(root, "c.yaml"); });
  EXPECT_TRUE(contains(band, "controller config (c.yaml): contact.off_force_n = 3")) << band;
  EXPECT_NE(refusal([] { omav_inspection::contactDetectorParamsFromYaml(YAML::Load("{}"), "e.yaml"); }), "");
}

// --- missions ---

std::vector<MissionStep> mission(const std::string& yaml) {
  return omav_inspection::missionFromYaml(YAML::Load(yaml), "m.yaml");
}
std::string missionRefusal(const std::string& yaml) {
  return refusal([&] { mission(yaml); });
}

const char* kFullMission = R"(
- {step: approach, position_m: [1, 2, 1.2], yaw_deg: 45, attitude_rpy_deg: [0, 30, 90], standoff_m: 0.4}
- {step: contact, depth_m: 0.12}
- {step: slide, depth_m: 0.1, direction_t: [0, 1], speed_m_s: 0.15, length_m: 0.5}
- {step: path, depth_m: 0.08, speed_m_s: 0.1, points_t_m: [[0, 0], [0, 0.2], [0.2, 0.2]]}
- {step: dwell, duration_s: 2.5}
- {step: retreat, standoff_m: 0.35}
- {step: land, height_m: 0.3}
- {step: contact, force_n: 2.5, speed_m_s: 0.05}
- {step: measure, timeout_s: 4, attempts: 3}
)";

TEST(MissionFromYaml, EveryStepKindParsed) {
  const std::vector<MissionStep> m = mission(kFullMission);
  ASSERT_EQ(m.size(), 9u);
  const MissionStep defaults;
  using K = MissionStep::Kind;
  EXPECT_EQ(m[0].kind, K::kApproach);
  EXPECT_TRUE(near(m[0].position_W, Vector3(1, 2, 1.2), 0.0));
  // attitude_rpy_deg overrides yaw_deg: Rz(90) Ry(30) takes x_b to (0, cos 30, -sin 30), y_b to -x_W.
  EXPECT_TRUE(near(m[0].attitude_WB * Vector3::UnitX(), Vector3(0, std::sqrt(3.0) / 2.0, -0.5), 1e-12));
  EXPECT_TRUE(near(m[0].attitude_WB * Vector3::UnitY(), Vector3(-1, 0, 0), 1e-12));
  EXPECT_EQ(m[0].standoff_m, 0.4);
  EXPECT_EQ(m[0].depth_m, defaults.depth_m);  // omitted: the default
  EXPECT_EQ(m[1].kind, K::kContact);
  EXPECT_EQ(m[1].depth_m, 0.12);
  EXPECT_EQ(m[1].speed_m_s, defaults.speed_m_s);
  EXPECT_EQ(m[2].kind, K::kSlide);
  EXPECT_EQ(m[2].depth_m, 0.1);
  EXPECT_TRUE(near(m[2].direction_T, Vector2(0, 1), 0.0));
  EXPECT_EQ(m[2].speed_m_s, 0.15);
  EXPECT_EQ(m[2].length_m, 0.5);
  EXPECT_EQ(m[3].kind, K::kPath);
  EXPECT_EQ(m[3].depth_m, 0.08);
  EXPECT_EQ(m[3].speed_m_s, 0.1);
  ASSERT_EQ(m[3].path_T.size(), 3u);
  EXPECT_TRUE(near(m[3].path_T[1], Vector2(0, 0.2), 0.0));
  EXPECT_TRUE(near(m[3].path_T[2], Vector2(0.2, 0.2), 0.0));
  EXPECT_EQ(m[4].kind, K::kDwell);
  EXPECT_EQ(m[4].duration_s, 2.5);
  EXPECT_EQ(m[5].kind, K::kRetreat);
  EXPECT_EQ(m[5].standoff_m, 0.35);
  EXPECT_EQ(m[6].kind, K::kLand);
  EXPECT_EQ(m[6].land_height_m, 0.3);
  EXPECT_EQ(m[7].kind, K::kContact);
  EXPECT_EQ(m[7].force_n, 2.5);
  EXPECT_EQ(m[1].force_n, 0.0) << "no force_n: the depth counts";
  EXPECT_EQ(m[8].kind, K::kMeasure);
  EXPECT_EQ(m[8].timeout_s, 4.0);
  EXPECT_EQ(m[8].attempts, 3);
  EXPECT_TRUE(mission("[]").empty());
}

TEST(MissionFromYaml, YawAloneAndOmittedFields) {
  const std::vector<MissionStep> m = mission("[{step: approach, yaw_deg: 90}, {step: slide}]");
  ASSERT_EQ(m.size(), 2u);
  EXPECT_TRUE(near(m[0].attitude_WB * Vector3::UnitX(), Vector3(0, 1, 0), 1e-12));
  EXPECT_TRUE(near(m[0].position_W, Vector3::Zero(), 0.0));
  EXPECT_TRUE(near(m[1].direction_T, MissionStep().direction_T, 0.0));
  EXPECT_EQ(m[1].length_m, MissionStep().length_m);
}

TEST(MissionFromYaml, TheLoadedMissionIsAcceptedAndRangesAreLeftToSetMission) {
  const omav_inspection::VehicleModel v = omav_inspection::loadVehicleModel(sourcePath("config/vehicle.yaml"));
  // the contact law of contact_ndt (0.25 x 72 N/m): the force_n step needs one
  omav_inspection::SurfacePlanner planner(v, SurfacePlannerParams{}, omav_inspection::ContactLaw{18.0, 55.0});
  EXPECT_EQ(refusal([&] { planner.setMission(mission(kFullMission), omav_inspection::ControlReference(), 0.0); }), "");
  // Too deep for max_depth_m = 0.6: structurally fine, so loaded; setMission refuses it.
  const std::vector<MissionStep> deep = mission("[{step: approach}, {step: contact, depth_m: 0.9}]");
  const std::string msg = refusal([&] { planner.setMission(deep, omav_inspection::ControlReference(), 0.0); });
  EXPECT_TRUE(contains(msg, "mission step 1 (contact): depth_m = 0.9")) << msg;
}

TEST(MissionFromYaml, EachRefusalNamesSourceStepKindKeyAndValue) {
  struct Case {
    const char* yaml;
    const char* expected;
  };
  const Case cases[] = {
      {"[{step: dwell}, {step: teleport}]", "step 1 (teleport).step (= teleport: unknown step (one of approach |"},
      {"[{depth_m: 0.1}]", "step 0 (?).step (= (absent): unknown step"},
      {"[{step: dwell}, {step: dwell}, 5]", "step 2 (= 5: must be a map with `step: approach |"},
      {"[{step: contact, length_m: 0.1}]",
       "step 0 (contact).length_m (= 0.1: unknown key (contact takes depth_m, force_n, speed_m_s, tare_s))"},
      {"[{step: contact, force_n: lots}]", "step 0 (contact).force_n (= lots: not a finite number)"},
      {"[{step: contact}, {step: measure, attempts: 1.5}]",
       "step 1 (measure).attempts (= 1.500000: must be a whole number)"},
      {"[{step: contact}, {step: measure, duration_s: 2}]",
       "step 1 (measure).duration_s (= 2: unknown key (measure takes timeout_s, attempts))"},
      {"[{step: dwell, duration_s: long}]", "step 0 (dwell).duration_s (= long: not a finite number)"},
      {"[{step: dwell, duration_s: '2'}]", "step 0 (dwell).duration_s (= 2: not a finite number)"},
      {"[{step: contact, depth_m: .nan}]", "step 0 (contact).depth_m (= .nan: not a finite number)"},
      {"[{step: land, height_m: [0.3]}]", "step 0 (land).height_m (= [0.3]: not a finite number)"},
      {"[{step: slide, direction_t: [0, 1, 0]}]",
       "step 0 (slide).direction_t (= [0, 1, 0]: needs a list of 2 finite numbers)"},
      {"[{step: approach, position_m: [0, x, 1]}]",
       "step 0 (approach).position_m (= [0, x, 1]: needs a list of 3 finite numbers)"},
      {"[{step: approach, attitude_rpy_deg: 30}]",
       "step 0 (approach).attitude_rpy_deg (= 30: needs a list of 3 finite numbers)"},
      {"[{step: path, points_t_m: [[0, 0], [1]]}]", "step 0 (path).points_t_m[1] (= [1]: needs a list of 2"},
      {"[{step: path, points_t_m: 3}]", "step 0 (path).points_t_m (= 3: needs a list of [x_t, y_t] points)"},
  };
  for (const Case& c : cases) {
    const std::string msg = missionRefusal(c.yaml);
    EXPECT_TRUE(contains(msg, "mission (m.yaml): missing or malformed keys: ")) << c.yaml << " -> " << msg;
    EXPECT_TRUE(contains(msg, c.expected)) << c.yaml << " -> " << msg;
  }
  const std::string top = missionRefusal("{step: dwell}");
  EXPECT_TRUE(contains(top, "mission (m.yaml): = {step: dwell}: must be a list of steps")) << top;
}

TEST(MissionFromYaml, EveryProblemAtOnce) {
  const std::string msg =
      missionRefusal("[{step: dwell, duration_s: x}, {step: contact}, {step: retreat, standof_m: 0.3}, {step: fly}]");
  EXPECT_TRUE(contains(msg, "step 0 (dwell).duration_s (= x")) << msg;
  EXPECT_TRUE(contains(msg, "step 2 (retreat).standof_m (= 0.3: unknown key (retreat takes standoff_m))")) << msg;
  EXPECT_TRUE(contains(msg, "step 3 (fly).step")) << msg;
  EXPECT_FALSE(contains(msg, "step 1")) << msg;
}

}  // namespace
