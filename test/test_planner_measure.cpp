// SPDX-License-Identifier: BSD-3-Clause
// SurfacePlanner's NDT steps (Section VI-E): a contact asked as a force, and the measure step that holds the
// contact until a reading is reported, repeats the contact or skips the point. The wall of the whiteboard
// scene (face x = 1.0 m, normal -x_W), a perfect follower (the reference is the vehicle), updates at 5 Hz. The
// expected depths come from the impedance law by hand (m*_z K~_z = 0.25 x 72 N/m = 18 N/m), not from the planner.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "omav_inspection/common/vehicle_model.h"
#include "omav_inspection/planning/surface_planner.h"

namespace omav_inspection {
namespace {

constexpr double kUpdate_s = 0.2;
constexpr double kTipRadius_m = 0.02;  // vehicle.yaml tool.tip_radius_m
constexpr double kLawN_per_m = 18.0;   // contact_ndt: m*_z 0.25 x K~_z 72 N/m
const Vector3 kWallPoint(1.0, 0.0, 1.2), kWallNormal(-1.0, 0.0, 0.0);

VehicleModel vehicle() {
  VehicleModel v = loadVehicleModel(std::string(OMAV_SOURCE_DIR) + "/config/vehicle.yaml");
  v.tool_pitch_rad = M_PI / 2.0;
  return v;
}

MissionStep step(MissionStep::Kind kind) {
  MissionStep s;
  s.kind = kind;
  return s;
}

// approach at (0.25, y, 1.2) with a 0.15 m stand-off, contact (depth or force), measure, retreat.
std::vector<MissionStep> point(double y, double depth_m, double force_n, double timeout_s = 3.0, int attempts = 2) {
  MissionStep approach = step(MissionStep::Kind::kApproach);
  approach.position_W = Vector3(0.25, y, 1.2);
  approach.standoff_m = 0.15;
  MissionStep contact = step(MissionStep::Kind::kContact);
  contact.depth_m = depth_m;
  contact.force_n = force_n;
  contact.speed_m_s = 0.08;
  MissionStep measure = step(MissionStep::Kind::kMeasure);
  measure.timeout_s = timeout_s;
  measure.attempts = attempts;
  MissionStep retreat = step(MissionStep::Kind::kRetreat);
  retreat.standoff_m = 0.15;
  return {approach, contact, measure, retreat};
}

ControlReference hover() {
  ControlReference r;
  r.p_W = Vector3(0.0, 0.0, 1.2);
  return r;
}

// The loop: `contact(t, tip_depth)` says whether the tool is in contact (default: the sphere 5 mm into the wall),
// `report(t, planner)` may report a reading. Returns the steps seen at each update.
struct Flown {
  std::vector<double> t;
  std::vector<std::string> step;
  std::vector<double> tip_distance;  // [m] tip sphere centre to the wall plane (> 0 in front)
  std::vector<std::string> events;
};
Flown fly(SurfacePlanner& planner, const std::vector<MissionStep>& mission, double max_s,
          const std::function<bool(double, double)>& contact = nullptr,
          const std::function<void(double, SurfacePlanner&)>& report = nullptr) {
  const VehicleModel v = vehicle();
  planner.setMission(mission, hover(), 0.0);
  Flown out;
  std::string last_event;
  for (double t = 0.0; t < max_s && planner.active(); t += kUpdate_s) {
    const ControlReference now = planner.reference(t);
    const Vector3 tip = now.p_W + now.q_WB * v.toolTip_B(), z_t = now.q_WB * v.R_BT().col(2);
    const double distance = (tip - kWallPoint).dot(kWallNormal);
    SurfaceObservation o;
    o.t_s = t;
    o.valid = z_t.dot(kWallNormal) < -0.1;
    o.point_W = tip + z_t * (-distance / z_t.dot(kWallNormal));
    o.normal_W = kWallNormal;
    const bool touching = contact ? contact(t, distance) : distance < kTipRadius_m - 0.005;
    if (report && planner.stepName() == "measure") report(t, planner);
    planner.update(t, o, touching);
    out.t.push_back(t);
    out.step.push_back(planner.stepName());
    out.tip_distance.push_back(distance);
    if (planner.lastEvent() != last_event) out.events.push_back(last_event = planner.lastEvent());
  }
  return out;
}

bool hasEvent(const Flown& r, const std::string& text) {
  for (const auto& e : r.events)
    if (e.find(text) != std::string::npos) return true;
  return false;
}

// A force request: the set point goes F / (m*_z K~_z) = 2.5 / 18 = 0.1389 m behind the wall, so the sphere's centre
// rests 0.1389 - 0.02 = 0.1189 m behind it; the expected push is the request.
TEST(PlannerForceRequest, TheForceBecomesTheLawsDepth) {
  SurfacePlanner planner(vehicle(), SurfacePlannerParams(), ContactLaw{kLawN_per_m, 55.0});
  const Flown run = fly(planner, point(0.0, 0.1, 2.5), 60.0, nullptr, [](double, SurfacePlanner& p) {
    p.reportMeasurement();  // at once: the measure step ends at this update
  });
  ASSERT_FALSE(planner.active()) << planner.stepName();
  EXPECT_FALSE(planner.aborted());
  double at_measure = NAN;
  for (std::size_t i = 0; i < run.t.size(); ++i)
    if (run.step[i] == "measure" && std::isnan(at_measure))
      at_measure = run.tip_distance[i + 1 < run.t.size() ? i + 1 : i];
  ASSERT_FALSE(std::isnan(at_measure)) << "never measured";
  EXPECT_NEAR(at_measure, kTipRadius_m - 2.5 / kLawN_per_m, 0.011);  // reached_m
  SurfacePlanner check(vehicle(), SurfacePlannerParams(), ContactLaw{kLawN_per_m, 55.0});
  check.setMission(point(0.0, 0.1, 2.5), hover(), 0.0);
  EXPECT_DOUBLE_EQ(check.expectedForce_n(1), 2.5);
  EXPECT_DOUBLE_EQ(check.expectedForce_n(2), 2.5) << "the measure step holds its contact's push";
  check.setMission(point(0.0, 0.1, 0.0), hover(), 0.0);
  EXPECT_NEAR(check.expectedForce_n(1), 1.8, 1e-12) << "a depth's push: 18 N/m x 0.1 m";
  EXPECT_DOUBLE_EQ(check.expectedForce_n(0), 0.0) << "an approach pushes nothing";
}

TEST(PlannerForceRequest, ImpossibleForcesAreRefusedNamingTheStep) {
  const auto refusal = [](const ContactLaw& law, double depth, double force) -> std::string {
    SurfacePlanner planner(vehicle(), SurfacePlannerParams(), law);
    try {
      planner.setMission(point(0.0, depth, force), hover(), 0.0);
    } catch (const std::invalid_argument& e) {
      EXPECT_FALSE(planner.active()) << "a refused mission is not taken";
      return e.what();
    }
    return "accepted";
  };
  // 12 N / 18 N/m = 0.667 m > max_depth_m 0.6
  EXPECT_NE(refusal({kLawN_per_m, 55.0}, 0.1, 12.0).find("step 1 (contact): force_n = 12 N needs a set point 0.666"),
            std::string::npos);
  // no law: a force cannot be turned into a depth
  EXPECT_NE(refusal({0.0, 0.0}, 0.1, 2.5).find("force_n = 2.5 needs the impedance law"), std::string::npos);
  // the vehicle adds at most 10 N along z_t: 0.7 x 10 = 7 N; 7.2 N (0.4 m) is refused, as is a 0.4 m depth (7.2 N)
  EXPECT_NE(refusal({kLawN_per_m, 10.0}, 0.1, 7.2).find("a push of 7.2 N along z_t is more than"), std::string::npos);
  EXPECT_NE(refusal({kLawN_per_m, 10.0}, 0.4, 0.0).find("max_push_fraction"), std::string::npos);
  EXPECT_EQ(refusal({kLawN_per_m, 10.0}, 0.1, 6.9), "accepted");
  EXPECT_NE(refusal({kLawN_per_m, 55.0}, 0.1, -1.0).find("force_n = -1"), std::string::npos);
  // only a contact step asks for a force
  SurfacePlanner planner(vehicle(), SurfacePlannerParams(), ContactLaw{kLawN_per_m, 55.0});
  std::vector<MissionStep> mission = point(0.0, 0.1, 0.0);
  mission[3].force_n = 1.0;  // the retreat
  try {
    planner.setMission(mission, hover(), 0.0);
    ADD_FAILURE() << "a retreat's force_n accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("step 3 (retreat): force_n = 1 only a contact step"), std::string::npos)
        << e.what();
  }
}

TEST(PlannerMeasure, AReportedReadingEndsThePoint) {
  SurfacePlanner planner(vehicle(), SurfacePlannerParams(), ContactLaw{kLawN_per_m, 55.0});
  double measure_from = NAN, reported_at = NAN;
  const Flown run = fly(planner, point(0.0, 0.1, 0.0), 60.0, nullptr, [&](double t, SurfacePlanner& p) {
    if (std::isnan(measure_from)) measure_from = t;
    EXPECT_EQ(p.measurePoint(), 1);
    EXPECT_EQ(p.measureAttempt(), 1);
    if (t - measure_from >= 1.0 - 1e-9 && std::isnan(reported_at)) p.reportMeasurement(), reported_at = t;
  });
  ASSERT_FALSE(planner.active());
  EXPECT_FALSE(planner.aborted());
  EXPECT_TRUE(hasEvent(run, "point 1 measured (attempt 1): retreat"));
  EXPECT_EQ(planner.refusals(SurfacePlanner::Refusal::kPointRepeated), 0u);
  EXPECT_EQ(planner.refusals(SurfacePlanner::Refusal::kPointSkipped), 0u);
  // held in contact until the report, the update of the report ends it
  for (std::size_t i = 0; i < run.t.size(); ++i)
    if (run.t[i] < reported_at - 1e-9 && run.t[i] > measure_from + 1e-9) {
      EXPECT_EQ(run.step[i], "measure") << "t = " << run.t[i];
      EXPECT_LT(run.tip_distance[i], 0.0) << "held behind the surface";
    }
}

// No reading within timeout_s: the contact step again (no second tare, the reference already there), then skip.
TEST(PlannerMeasure, NoReadingRepeatsTheContactThenSkipsThePoint) {
  SurfacePlanner planner(vehicle(), SurfacePlannerParams(), ContactLaw{kLawN_per_m, 55.0});
  int attempts_seen = 0;
  const Flown run = fly(planner, point(0.0, 0.1, 0.0, 2.0, 2), 60.0, nullptr, [&](double, SurfacePlanner& p) {
    attempts_seen = std::max(attempts_seen, p.measureAttempt());
  });
  ASSERT_FALSE(planner.active());
  EXPECT_FALSE(planner.aborted()) << "a skipped point is not an aborted mission";
  EXPECT_EQ(attempts_seen, 2);
  EXPECT_EQ(planner.refusals(SurfacePlanner::Refusal::kPointRepeated), 1u);
  EXPECT_EQ(planner.refusals(SurfacePlanner::Refusal::kPointSkipped), 1u);
  EXPECT_TRUE(hasEvent(run, "point 1: no reading in 2"));
  EXPECT_TRUE(hasEvent(run, "contact again (attempt 2 of 2)"));
  EXPECT_TRUE(hasEvent(run, "skipped after 2 attempts"));
  // the order: measure, contact (repeat), measure, retreat
  std::vector<std::string> order;
  for (const auto& s : run.step)
    if (order.empty() || order.back() != s) order.push_back(s);
  const std::vector<std::string> expected = {"approach", "contact", "measure", "contact", "measure", "retreat", "done"};
  EXPECT_EQ(order, expected);
  // the repeat is a new touch: out to the approach's 0.15 m stand-off (the sphere's centre 0.17 m) and in again
  double farthest_in_repeat = -1.0;
  int measures = 0;
  for (std::size_t i = 1; i < run.step.size(); ++i) {
    measures += run.step[i] == "measure" && run.step[i - 1] != "measure";
    if (measures == 1 && run.step[i] == "contact")
      farthest_in_repeat = std::max(farthest_in_repeat, run.tip_distance[i]);
  }
  EXPECT_NEAR(farthest_in_repeat, 0.15 + kTipRadius_m, 0.011);
  EXPECT_TRUE(hasEvent(run, "backed off to the stand-off: going in again"));
}

// Contact lost for two updates while measuring: the contact is made again; a reading reported then counts.
TEST(PlannerMeasure, ContactLostDuringTheDwellRepeatsThePoint) {
  SurfacePlanner planner(vehicle(), SurfacePlannerParams(), ContactLaw{kLawN_per_m, 55.0});
  double measure_from = NAN;
  bool lost_done = false;
  const Flown run = fly(
      planner, point(0.0, 0.1, 0.0, 5.0, 3), 60.0,
      [&](double t, double distance) {
        const bool lost = !std::isnan(measure_from) && !lost_done && t > measure_from + 0.3 && t < measure_from + 0.9;
        if (!std::isnan(measure_from) && t >= measure_from + 0.9) lost_done = true;
        return !lost && distance < kTipRadius_m - 0.005;
      },
      [&](double t, SurfacePlanner& p) {
        if (std::isnan(measure_from)) measure_from = t;
        if (p.measureAttempt() == 2) p.reportMeasurement();
      });
  ASSERT_FALSE(planner.active());
  EXPECT_EQ(planner.refusals(SurfacePlanner::Refusal::kPointRepeated), 1u);
  EXPECT_EQ(planner.refusals(SurfacePlanner::Refusal::kPointSkipped), 0u);
  EXPECT_TRUE(hasEvent(run, "point 1: no contact for two updates: contact again (attempt 2 of 3)"));
  EXPECT_TRUE(hasEvent(run, "point 1 measured (attempt 2)"));
}

TEST(PlannerMeasure, PointsAreNumberedByTheirMeasureSteps) {
  SurfacePlanner planner(vehicle(), SurfacePlannerParams(), ContactLaw{kLawN_per_m, 55.0});
  std::vector<MissionStep> mission = point(-0.05, 0.1, 0.0);
  for (const MissionStep& s : point(0.05, 0.1, 0.0)) mission.push_back(s);
  std::vector<int> numbers;
  fly(planner, mission, 120.0, nullptr, [&](double, SurfacePlanner& p) {
    if (numbers.empty() || numbers.back() != p.measurePoint()) numbers.push_back(p.measurePoint());
    p.reportMeasurement();
  });
  ASSERT_FALSE(planner.active());
  EXPECT_EQ(numbers, (std::vector<int>{1, 2}));
  EXPECT_EQ(planner.measurePoint(), 0) << "done: no measure step";
}

TEST(PlannerMeasure, AMeasureStepNeedsAContactBeforeIt) {
  SurfacePlanner planner(vehicle(), SurfacePlannerParams(), ContactLaw{kLawN_per_m, 55.0});
  std::vector<MissionStep> mission = point(0.0, 0.1, 0.0);
  std::swap(mission[1], mission[2]);  // measure before the contact
  try {
    planner.setMission(mission, hover(), 0.0);
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("step 1 (measure): step = 1 a measure step must follow a contact step"),
              std::string::npos)
        << e.what();
  }
  for (const int attempts : {0, 11}) {
    mission = point(0.0, 0.1, 0.0, 3.0, attempts);
    EXPECT_THROW(planner.setMission(mission, hover(), 0.0), std::invalid_argument) << attempts;
  }
  mission = point(0.0, 0.1, 0.0, 0.1, 2);
  EXPECT_THROW(planner.setMission(mission, hover(), 0.0), std::invalid_argument) << "timeout 0.1 s";
}

}  // namespace
}  // namespace omav_inspection
