// SPDX-License-Identifier: BSD-3-Clause
// SurfacePlanner (Section IV-E) on surfaces of known geometry, with a controller that follows the reference
// exactly: the planner is updated every 0.2 s (5 Hz) and the reference is sampled at 250 Hz in between. The
// expected values come from the geometry (the wall's plane, the tool of vehicle.yaml: tip 0.55 m along z_t,
// z_t = x_b at phi_t = 90 deg, z_t declined 30 deg from -z_b toward x_b at phi_t = 30 deg), not from the
// planner's own functions, except where a test checks one of them against a hand computation first.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "omav_inspection/common/vehicle_model.h"
#include "omav_inspection/planning/surface_planner.h"

namespace omav_inspection {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kUpdate_s = 0.2;    // 5 Hz
constexpr double kSample_s = 0.004;  // 250 Hz
constexpr double kTool_m = 0.55;
constexpr double kTipRadius_m = 0.02;  // vehicle.yaml tool.tip_radius_m: depths and stand-offs are to its surface

VehicleModel vehicle(double pitch_deg = 90.0) {
  VehicleModel v = loadVehicleModel(std::string(OMAV_SOURCE_DIR) + "/config/vehicle.yaml");
  v.tool_pitch_rad = pitch_deg * kDeg;
  return v;
}

// A plane: a point on it and its unit normal toward the vehicle.
struct Plane {
  Vector3 point, normal;
  double signedDistance(const Vector3& x) const { return (x - point).dot(normal); }
};

// What the ToF would report: where z_t meets the plane (the tip's axis), the plane's normal.
SurfaceObservation observe(const Plane& plane, const Vector3& tip_W, const Vector3& z_t_W, double t_s) {
  SurfaceObservation o;
  o.t_s = t_s;
  const double along = z_t_W.dot(plane.normal);
  o.valid = along < -0.1;
  if (!o.valid) return o;
  o.point_W = tip_W + z_t_W * (-plane.signedDistance(tip_W) / along);
  o.normal_W = plane.normal;
  return o;
}

// The closed loop with a perfect follower: the reference is the vehicle.
struct Flight {
  std::vector<double> t;
  std::vector<ControlReference> r;
  std::vector<std::string> step;  // the planner's step at each sample
  std::vector<bool> contact;
};

class Loop {
 public:
  Loop(const VehicleModel& v, const SurfacePlannerParams& p = SurfacePlannerParams()) : v_(v), planner_(v, p) {}
  // The vehicle sits this far below its reference (a tracking error the camera sees, e.g. an airframe heavier
  // than the model): the observations come from where the vehicle is.
  void setSag(double sag_m) { sag_m_ = sag_m; }
  // The observed normal tilted by up to `deg` about a seeded random axis at each update, the contact point
  // moved up to `m` along it: the ToF fit's scatter (the closed loop's estimates scatter by about 0.5 deg).
  void setJitter(double deg, double m) {
    jitter_rad_ = deg * kDeg;
    jitter_m_ = m;
  }

  Vector3 tip(const ControlReference& r) const { return r.p_W + r.q_WB * v_.toolTip_B(); }
  Vector3 zt(const ControlReference& r) const { return r.q_WB * v_.R_BT().col(2); }

  // Runs until the mission ends or `max_s`; `visible(t)` says whether the camera sees the plane at t.
  Flight run(
      const Plane& plane, const std::vector<MissionStep>& mission, const ControlReference& start, double max_s,
      const std::function<bool(double)>& visible = [](double) { return true; }) {
    planner_.setMission(mission, start, 0.0);
    Flight out;
    ControlReference now = start;
    for (double t = 0.0; t < max_s && planner_.active(); t += kUpdate_s) {
      const Vector3 tip_actual = tip(now) - Vector3(0.0, 0.0, sag_m_);
      const bool in_contact = plane.signedDistance(tip_actual) < kTipRadius_m - 0.005;
      SurfaceObservation o = observe(plane, tip_actual, zt(now), t);
      if (!visible(t)) o.valid = false;
      if (o.valid && jitter_rad_ > 0.0) {
        const Vector3 axis = Vector3(uniform(), uniform(), uniform()).normalized();
        o.normal_W = Eigen::AngleAxisd(jitter_rad_ * uniform(), axis) * o.normal_W;
        o.point_W += jitter_m_ * uniform() * o.normal_W;
      }
      planner_.update(t, o, in_contact);
      for (int k = 0; k < static_cast<int>(std::lround(kUpdate_s / kSample_s)); ++k) {
        const double ts = t + k * kSample_s;
        now = planner_.reference(ts);
        out.t.push_back(ts);
        out.r.push_back(now);
        out.step.push_back(planner_.stepName());
        out.contact.push_back(plane.signedDistance(tip(now)) < kTipRadius_m - 0.005);
      }
    }
    return out;
  }

  SurfacePlanner& planner() { return planner_; }

 private:
  double uniform() {  // in [-1, 1), a fixed LCG: the same sequence on every machine
    lcg_ = lcg_ * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(lcg_ >> 11) / static_cast<double>(1ULL << 52) - 1.0;
  }

  VehicleModel v_;
  SurfacePlanner planner_;
  double sag_m_ = 0.0, jitter_rad_ = 0.0, jitter_m_ = 0.0;
  unsigned long long lcg_ = 1;
};

ControlReference hoverAt(const Vector3& p, double yaw = 0.0) {
  ControlReference r;
  r.p_W = p;
  r.q_WB = Quaternion(Eigen::AngleAxisd(yaw, Vector3::UnitZ()));
  return r;
}

MissionStep step(MissionStep::Kind kind) {
  MissionStep s;
  s.kind = kind;
  return s;
}

// The wall of the whiteboard scene: face x = 1.0, normal -x_W.
const Plane kWall{Vector3(1.0, 0.0, 1.2), Vector3(-1.0, 0.0, 0.0)};

std::vector<MissionStep> pushAndSlide(double depth, double length) {
  MissionStep approach = step(MissionStep::Kind::kApproach);
  approach.position_W = Vector3(0.0, 0.0, 1.2);
  approach.standoff_m = 0.3;
  MissionStep contact = step(MissionStep::Kind::kContact);
  contact.depth_m = depth;
  MissionStep slide = step(MissionStep::Kind::kSlide);
  slide.depth_m = depth;
  slide.direction_T = Vector2(0.0, 1.0);  // along y_t = y_b: horizontal on the wall
  slide.speed_m_s = 0.1;
  slide.length_m = length;
  MissionStep retreat = step(MissionStep::Kind::kRetreat);
  retreat.standoff_m = 0.3;
  return {approach, contact, slide, retreat};
}

// ---- geometry, against hand computations ----

TEST(SurfacePlannerGeometry, ZtAgainstTheNormalYbLevelNearestHeading) {
  const VehicleModel v = vehicle(90.0);
  SurfacePlanner planner(v, SurfacePlannerParams());
  // facing the wall x = 1 (n = -x_W): z_t = x_b = x_W, y_b = y_W: level, identity
  const Quaternion q0 = planner.alignedAttitude(Vector3(-1, 0, 0), Quaternion::Identity());
  EXPECT_LT(q0.angularDistance(Quaternion::Identity()), 1e-9);
  // a wall leaning back 30 deg (normal (-cos 30, 0, -sin 30)): z_t = (cos 30, 0, sin 30) = x_b, nose up 30 deg
  const Vector3 n(-std::cos(30 * kDeg), 0.0, -std::sin(30 * kDeg));
  const Quaternion q1 = planner.alignedAttitude(n, Quaternion::Identity());
  const Quaternion nose_up(Eigen::AngleAxisd(-30 * kDeg, Vector3::UnitY()));
  EXPECT_LT(q1.angularDistance(nose_up), 1e-9);
  // a vehicle yawed 170 deg: the y_b nearer its own is chosen (never a flip through 180 deg)
  const Quaternion yawed(Eigen::AngleAxisd(170 * kDeg, Vector3::UnitZ()));
  const Quaternion q2 = planner.alignedAttitude(Vector3(1, 0, 0), yawed);
  EXPECT_GT((q2 * Vector3::UnitY()).dot(yawed * Vector3::UnitY()), 0.9);
  EXPECT_NEAR((q2 * Vector3::UnitX()).x(), -1.0, 1e-9);  // z_t = x_b = -n
  // random normals: z_t = -n, y_b level, y_b on the side of the current one
  std::srand(3);
  for (int i = 0; i < 200; ++i) {
    Vector3 ni = Vector3::Random().normalized();
    if (std::abs(ni.z()) > 0.95) continue;  // near vertical: the next test
    const Quaternion near(Eigen::AngleAxisd(2.0 * M_PI * std::rand() / RAND_MAX, Vector3::UnitZ()));
    const Quaternion q = planner.alignedAttitude(ni, near);
    EXPECT_LT(((q * v.R_BT().col(2)) + ni).norm(), 1e-9) << i;
    EXPECT_NEAR((q * Vector3::UnitY()).z(), 0.0, 1e-9) << i;
    EXPECT_GE((q * Vector3::UnitY()).dot(near * Vector3::UnitY()), -1e-9) << i;
  }
}

TEST(SurfacePlannerGeometry, NearVerticalKeepsTheHeading) {
  // phi_t = 30 deg under a ceiling (n = -z_W): z_t = +z_W; "level" leaves the rotation about z_t free, so the
  // current y_b is kept: for a vehicle yawed 40 deg, y_b stays (-sin 40, cos 40, 0)
  const VehicleModel v = vehicle(30.0);
  SurfacePlanner planner(v, SurfacePlannerParams());
  const Quaternion yawed(Eigen::AngleAxisd(40 * kDeg, Vector3::UnitZ()));
  const Quaternion q = planner.alignedAttitude(Vector3(0, 0, -1), yawed);
  EXPECT_LT(((q * v.R_BT().col(2)) - Vector3::UnitZ()).norm(), 1e-9);
  EXPECT_LT(((q * Vector3::UnitY()) - Vector3(-std::sin(40 * kDeg), std::cos(40 * kDeg), 0.0)).norm(), 1e-9);
  // 5 deg off vertical (within vertical_deg): y_b stays within 5 deg of the old one, no flip
  const Vector3 n5(std::sin(5 * kDeg), 0.0, -std::cos(5 * kDeg));
  const Quaternion q5 = planner.alignedAttitude(n5, q);
  EXPECT_GT((q5 * Vector3::UnitY()).dot(q * Vector3::UnitY()), std::cos(5.01 * kDeg));
}

TEST(SurfacePlannerGeometry, BodyForTipPutsTheTipThere) {
  const VehicleModel v = vehicle(90.0);
  ASSERT_DOUBLE_EQ(v.tool_tip_radius_m, kTipRadius_m) << "this file's tip radius is vehicle.yaml's";
  SurfacePlanner planner(v, SurfacePlannerParams());
  const Quaternion q(Eigen::AngleAxisd(0.3, Vector3(1, 2, 3).normalized()));
  const Vector3 tip(1.0, -0.5, 2.0);
  const Vector3 p = planner.bodyForTip(tip, q);
  // the tip is 0.55 m along z_t = x_b (phi_t = 90 deg)
  EXPECT_LT((p + kTool_m * (q * Vector3::UnitX()) - tip).norm(), 1e-12);
}

// ---- the mission, closed with a perfect follower ----

TEST(SurfacePlannerMission, PushAndSlideOnTheWall) {
  const VehicleModel v = vehicle(90.0);
  const SurfacePlannerParams params;
  Loop loop(v, params);
  const double depth = 0.1, length = 0.3;
  const Flight run = loop.run(kWall, pushAndSlide(depth, length), hoverAt(Vector3(0.0, 0.0, 1.2)), 60.0);
  ASSERT_FALSE(loop.planner().active()) << "mission not finished: " << loop.planner().stepName();
  EXPECT_FALSE(loop.planner().aborted());

  double max_v_in = 0.0, max_v = 0.0, max_a = 0.0, max_w = 0.0, max_jump_p = 0.0, max_jump_v = 0.0;
  double slid_from = NAN, slid_to = NAN, worst_depth_err = 0.0, worst_zt_deg = 0.0, slide_speed_sum = 0.0;
  int slide_samples = 0;
  for (std::size_t i = 0; i < run.r.size(); ++i) {
    const ControlReference& r = run.r[i];
    if (run.step[i] == "contact") max_v_in = std::max(max_v_in, r.v_W.norm());
    if (run.step[i] != "slide") {
      max_v = std::max(max_v, r.v_W.norm());
      max_a = std::max(max_a, r.a_W.norm());
    }
    max_w = std::max(max_w, r.omega_W.norm());
    if (i > 0) {
      max_jump_p = std::max(max_jump_p, (r.p_W - run.r[i - 1].p_W).norm());
      max_jump_v = std::max(max_jump_v, (r.v_W - run.r[i - 1].v_W).norm());
    }
    const Vector3 tip = loop.tip(r);
    if (run.step[i] == "slide") {
      if (std::isnan(slid_from)) slid_from = tip.y();
      slid_to = tip.y();
      worst_depth_err = std::max(worst_depth_err, std::abs(-kWall.signedDistance(tip) - (depth - kTipRadius_m)));
      worst_zt_deg = std::max(worst_zt_deg, std::acos(std::clamp(loop.zt(r).dot(-kWall.normal), -1.0, 1.0)) / kDeg);
      if (run.t[i] > 0.0 && r.v_W.norm() > 0.09) {
        slide_speed_sum += r.v_W.norm();
        ++slide_samples;
      }
    }
  }
  std::printf(
      "[ push     ] %.1f s; peak v %.3f m/s, a %.3f m/s^2, w %.3f rad/s; slid %.3f m at %.4f m/s, depth err "
      "%.4f m, z_t %.3f deg\n",
      run.t.back(), max_v, max_a, max_w, slid_to - slid_from, slide_speed_sum / std::max(1, slide_samples),
      worst_depth_err, worst_zt_deg);
  // limits of the transfers (1 % for the 40-sample check between the checked instants)
  EXPECT_LE(max_v, params.max_speed_m_s * 1.01);
  EXPECT_LE(max_v_in, MissionStep().speed_m_s * 1.01) << "the tool goes in at the contact step's speed";
  EXPECT_GT(max_v_in, 0.5 * MissionStep().speed_m_s) << "and does go in";
  EXPECT_LE(max_a, params.max_acceleration_m_s2 * 1.01);
  EXPECT_LE(max_w, params.max_rotation_rate_rad_s * 1.01);
  // continuous across the 5 Hz replans: at 250 Hz nothing jumps more than speed / acceleration allow
  EXPECT_LE(max_jump_p, params.max_speed_m_s * kSample_s * 1.05);
  EXPECT_LE(max_jump_v, 2.0 * params.max_acceleration_m_s2 * kSample_s);
  // the slide: along +y_W on the wall, the sphere 0.1 m behind it (its centre 0.08 m), z_t into it, at 0.1 m/s
  EXPECT_NEAR(slid_to - slid_from, length, 0.02);
  EXPECT_LE(worst_depth_err, 0.002);
  EXPECT_LE(worst_zt_deg, 0.1);
  ASSERT_GT(slide_samples, 100);
  EXPECT_NEAR(slide_speed_sum / slide_samples, 0.1, 0.005);
  // the end: retreated to 0.3 m in front of the wall (the sphere; its centre 0.32 m), level
  const ControlReference& last = run.r.back();
  EXPECT_NEAR(kWall.signedDistance(loop.tip(last)), 0.3 + kTipRadius_m, 0.011);
  EXPECT_LT(last.q_WB.angularDistance(Quaternion::Identity()), 1.0 * kDeg);
  // one entry into contact, one exit
  int changes = 0;
  for (std::size_t i = 1; i < run.contact.size(); ++i) changes += run.contact[i] != run.contact[i - 1] ? 1 : 0;
  EXPECT_EQ(changes, 2);
}

// A contact step with tare_s = 1 s: the reference rests at the stand-off through the first second of the step
// (the estimate then shows only the vehicle's own model error), the update that ends it asks for a tare over
// the second half of it, exactly once, and only then does the tool go in.
TEST(SurfacePlannerMission, AContactTareHoldsAtTheStandOffThenGoesIn) {
  const VehicleModel v = vehicle(90.0);
  SurfacePlanner planner(v, SurfacePlannerParams());
  std::vector<MissionStep> mission = pushAndSlide(0.1, 0.2);
  mission[1].tare_s = 1.0;
  const ControlReference start = hoverAt(Vector3(0.0, 0.0, 1.2));
  planner.setMission(mission, start, 0.0);
  const auto tip = [&](const ControlReference& r) -> Vector3 { return r.p_W + r.q_WB * v.toolTip_B(); };
  const auto zt = [&](const ControlReference& r) -> Vector3 { return r.q_WB * v.R_BT().col(2); };
  double contact_from = NAN, hold_distance = NAN, worst_hold_move = 0.0;
  int tares = 0;
  SurfacePlanner::TareWindow window;
  double tare_at = NAN, first_in = NAN;
  for (double t = 0.0; t < 40.0 && planner.active(); t += kUpdate_s) {
    const ControlReference now = planner.reference(t);
    planner.update(t, observe(kWall, tip(now), zt(now), t), false);
    if (planner.tareRequest()) {
      ++tares;
      window = *planner.tareRequest();
      tare_at = t;
    }
    if (planner.stepName() != "contact") continue;
    if (std::isnan(contact_from)) contact_from = t;
    const double d = kWall.signedDistance(tip(planner.reference(t + kUpdate_s)));
    if (std::isnan(tare_at)) {  // holding
      if (std::isnan(hold_distance)) hold_distance = d;
      worst_hold_move = std::max(worst_hold_move, std::abs(d - hold_distance));
    } else if (std::isnan(first_in) && d < hold_distance - 0.005) {
      first_in = t;
    }
  }
  ASSERT_FALSE(std::isnan(contact_from)) << "never reached the contact step";
  EXPECT_EQ(tares, 1);
  EXPECT_NEAR(hold_distance, 0.3 + kTipRadius_m, 0.011) << "the hold is at the stand-off";
  EXPECT_LE(worst_hold_move, 0.001) << "and the reference rests there";
  // the step's first update is the one after the approach's last: it starts one update after contact_from - 0.2
  EXPECT_NEAR(tare_at - window.from_s, 0.5, 1e-9);
  EXPECT_NEAR(window.to_s, tare_at, 1e-9);
  EXPECT_GE(tare_at - contact_from + 1e-9, 1.0) << "held for tare_s";
  EXPECT_LE(tare_at - contact_from, 1.0 + kUpdate_s + 1e-9);
  ASSERT_FALSE(std::isnan(first_in)) << "never went in after the tare";
  EXPECT_GE(first_in, tare_at);
  EXPECT_FALSE(planner.aborted());
}

// The vehicle 3 cm below its reference: the measured contact point is 3 cm low too. Targets placed from it
// would follow the vehicle down at every update (found in the closed loop: 4 cm/s of descent in the approach);
// placed from the reference's axis, the reference stays at 1.2 m on a vertical wall.
TEST(SurfacePlannerMission, ATrackingErrorDoesNotDragTheTarget) {
  const VehicleModel v = vehicle(90.0);
  Loop loop(v);
  loop.setSag(0.03);
  std::vector<MissionStep> mission = pushAndSlide(0.1, 0.3);
  mission.erase(mission.begin() + 2);  // approach, contact, retreat
  const Flight run = loop.run(kWall, mission, hoverAt(Vector3(0.0, 0.0, 1.2)), 60.0);
  ASSERT_FALSE(loop.planner().active()) << loop.planner().stepName();
  double worst = 0.0;
  for (const auto& r : run.r) worst = std::max(worst, std::abs(r.p_W.z() - 1.2) + std::abs(r.p_W.y()));
  EXPECT_LT(worst, 1e-6) << "the reference left the approach line by " << worst << " m";
}

// The estimate's scatter, replanned at 5 Hz with the slow contact step (0.05 m/s): the reference must settle
// on the wall's normal and stay there. Found in the closed loop: a transfer that started faster than its limit
// (0.05 m/s, exceeded by a scatter-driven sideways velocity) was lengthened until it was thousands of seconds
// long, which carried the start's velocity and acceleration on unopposed: the reference yawed 2 rad away from
// the wall in 6 s while every target asked for level.
TEST(SurfacePlannerMission, AScatteredNormalDoesNotMakeTheReferenceRunAway) {
  const VehicleModel v = vehicle(90.0);
  const SurfacePlannerParams params;
  Loop loop(v, params);
  loop.setJitter(0.5, 0.002);
  std::vector<MissionStep> mission = pushAndSlide(0.1, 0.3);
  mission[1].speed_m_s = 0.05;
  const Flight run = loop.run(kWall, mission, hoverAt(Vector3(0.0, 0.0, 1.2)), 60.0);
  EXPECT_FALSE(loop.planner().active()) << "mission not finished: " << loop.planner().stepName();
  EXPECT_FALSE(loop.planner().aborted());
  double worst_att = 0.0, worst_off_line = 0.0;  // the wall's normal is -x_W: the reference stays level, at y 0
  for (std::size_t i = 0; i < run.r.size(); ++i) {
    worst_att = std::max(worst_att, run.r[i].q_WB.angularDistance(Quaternion::Identity()));
    if (run.step[i] == "approach" || run.step[i] == "contact")
      worst_off_line = std::max(worst_off_line, std::hypot(run.r[i].p_W.y(), run.r[i].p_W.z() - 1.2));
  }
  std::printf("[ jitter   ] %.1f s, worst attitude %.3f deg, off the approach line %.4f m\n", run.t.back(),
              worst_att / kDeg, worst_off_line);
  // 0.5 deg of scatter turns the target by at most 0.5 deg; sideways it moves the body behind the tip by 0.5 deg
  // of the 0.55 m tool (4.8 mm), the axis's foot on the wall by 0.5 deg of the 0.32 m stand-off (2.8 mm) and
  // the contact point's scatter by up to 2 mm:
  // the reference stays within them (before the fix: 180 deg and 1.8 m)
  EXPECT_LT(worst_att, 0.6 * kDeg);
  EXPECT_LT(worst_off_line, 0.0048 + 0.0028 + 0.002);
}

// The approach flies to its commanded pose first, even though the wall is in view from the start: the surface
// meant is the one faced from there (found in the closed loop at phi_t = 30 deg: on its way to turn toward the
// vault the camera saw the floor, and the planner went into contact with the floor).
TEST(SurfacePlannerMission, TheApproachReachesItsCommandedPoseBeforeUsingTheSurface) {
  const VehicleModel v = vehicle(90.0);
  Loop loop(v);
  std::vector<MissionStep> mission = pushAndSlide(0.1, 0.3);
  mission[0].position_W = Vector3(0.0, 0.4, 1.2);  // 0.4 m to the side of the start, still facing the wall
  mission.erase(mission.begin() + 2);              // approach, contact, retreat
  const Flight run = loop.run(kWall, mission, hoverAt(Vector3(0.0, 0.0, 1.2)), 60.0);
  ASSERT_FALSE(loop.planner().active()) << loop.planner().stepName();
  double closest = 1e9, contact_y = NAN;
  for (std::size_t i = 0; i < run.r.size(); ++i) {
    closest = std::min(closest, (run.r[i].p_W - Vector3(0.0, 0.4, 1.2)).norm());
    if (run.contact[i] && std::isnan(contact_y)) contact_y = loop.tip(run.r[i]).y();
  }
  EXPECT_LT(closest, 0.01) << "the commanded pose was never reached";
  EXPECT_NEAR(contact_y, 0.4, 0.005) << "contact where the commanded pose faces the wall";
}

// phi_t = 30 deg under a ceiling (z = 4 m, normal -z_W): the approach turns the vehicle to pitch -150 deg, so
// z_t = (sin 30, 0, -cos 30) in base_link points up; after the contact the retreat levels by the shortest turn,
// back about y_b to yaw 0. Levelled to the heading of x_b instead (180 deg after the flip) the closed loop turned
// 180 deg about a tilted axis and fell.
TEST(SurfacePlannerMission, AnInvertedVehicleLevelsByTheShortestTurn) {
  const VehicleModel v = vehicle(30.0);
  Loop loop(v);
  const Plane ceiling{Vector3(0.0, 0.0, 4.0), Vector3(0.0, 0.0, -1.0)};
  MissionStep approach = step(MissionStep::Kind::kApproach);
  approach.position_W = Vector3(0.0, 0.0, 3.0);
  approach.attitude_WB = Quaternion(Eigen::AngleAxisd(-150.0 * kDeg, Vector3::UnitY()));
  MissionStep contact = step(MissionStep::Kind::kContact);
  MissionStep retreat = step(MissionStep::Kind::kRetreat);
  const Flight run = loop.run(ceiling, {approach, contact, retreat}, hoverAt(Vector3(0.0, 0.0, 2.5)), 120.0);
  ASSERT_FALSE(loop.planner().active()) << loop.planner().stepName();
  EXPECT_FALSE(loop.planner().aborted());
  bool touched = false;
  double worst_yaw_axis = 0.0;  // during the levelling: the rotation stays about y_b (no yaw, no roll)
  for (std::size_t i = 0; i < run.r.size(); ++i) {
    touched = touched || run.contact[i];
    if (run.step[i] == "retreat") {
      const Vector3 y_b = run.r[i].q_WB * Vector3::UnitY();
      worst_yaw_axis = std::max(worst_yaw_axis, std::acos(std::clamp(y_b.y(), -1.0, 1.0)));
    }
  }
  EXPECT_TRUE(touched);
  EXPECT_LT(run.r.back().q_WB.angularDistance(Quaternion::Identity()), 1.0 * kDeg) << "level at yaw 0";
  EXPECT_LT(worst_yaw_axis, 1.0 * kDeg) << "y_b stays along y_W: a turn about y_b only";
}

TEST(SurfacePlannerMission, NoContactWithoutAValidEstimate) {
  const VehicleModel v = vehicle(90.0);
  Loop loop(v);
  // the camera never sees the wall: approach goes to the commanded pose and stays; contact is never tried
  const Flight run =
      loop.run(kWall, pushAndSlide(0.1, 0.3), hoverAt(Vector3(0.0, 0.0, 1.2)), 10.0, [](double) { return false; });
  EXPECT_TRUE(loop.planner().active());
  EXPECT_EQ(loop.planner().stepName(), "approach");
  for (std::size_t i = 0; i < run.r.size(); ++i) ASSERT_FALSE(run.contact[i]) << "contact at " << run.t[i];
  EXPECT_GT(loop.planner().refusals(SurfacePlanner::Refusal::kNoValidEstimate), 10u);
}

TEST(SurfacePlannerMission, EstimateLostInContactHoldsThenRetreats) {
  const VehicleModel v = vehicle(90.0);
  const SurfacePlannerParams params;
  Loop loop(v, params);
  // the camera goes blind 2 s into the slide (its start found in a run that sees all the way)
  const Flight run = loop.run(kWall, pushAndSlide(0.1, 2.0), hoverAt(Vector3(0.0, 0.0, 1.2)), 60.0);
  double slide_start = -1.0;
  for (std::size_t i = 0; i < run.step.size(); ++i)
    if (run.step[i] == "slide") {
      slide_start = run.t[i];
      break;
    }
  ASSERT_GT(slide_start, 0.0);
  const double blind_from = slide_start + 2.0 + 0.5 * kSample_s;  // between two samples: no tie with an update
  Loop blind(v, params);
  const Flight b = blind.run(kWall, pushAndSlide(0.1, 2.0), hoverAt(Vector3(0.0, 0.0, 1.2)), 60.0,
                             [&](double t) { return t < blind_from; });
  EXPECT_FALSE(blind.planner().active());
  EXPECT_TRUE(blind.planner().aborted());
  EXPECT_GE(blind.planner().refusals(SurfacePlanner::Refusal::kLostInContact), 2u);  // hold, then retreat
  // the loss is seen at the first update after blind_from; until lost_hold_s the slide goes on at 0.1 m/s,
  // then it stops (a smooth stop of 2 |v| / a_max = 0.5 s) and holds until lost_retreat_s
  double seen = -1.0;  // the first update time the camera is blind at (updates every 50th sample)
  const std::size_t per_update = static_cast<std::size_t>(std::lround(kUpdate_s / kSample_s));
  for (std::size_t i = 0; i < b.t.size() && seen < 0.0; i += per_update)
    if (!(b.t[i] < blind_from)) seen = b.t[i];
  ASSERT_GT(seen, 0.0);
  double speed_before_hold = 0.0, speed_in_hold = 0.0;
  for (std::size_t i = 0; i < b.t.size(); ++i) {
    if (b.t[i] > seen && b.t[i] < seen + params.lost_hold_s)
      speed_before_hold = std::max(speed_before_hold, b.r[i].v_W.norm());
    if (b.t[i] > seen + params.lost_hold_s + 0.5 && b.t[i] < seen + params.lost_retreat_s)
      speed_in_hold = std::max(speed_in_hold, b.r[i].v_W.norm());
  }
  EXPECT_NEAR(speed_before_hold, 0.1, 0.005);
  EXPECT_LT(speed_in_hold, 0.005);
  // the end: out of contact, 0.3 m in front of the wall
  EXPECT_NEAR(kWall.signedDistance(blind.tip(b.r.back())), 0.3 + kTipRadius_m, 0.011);
}

TEST(SurfacePlannerMission, PathIsTracedOnThePlane) {
  const VehicleModel v = vehicle(90.0);
  Loop loop(v);
  std::vector<MissionStep> mission = pushAndSlide(0.1, 0.3);
  MissionStep path = step(MissionStep::Kind::kPath);
  path.depth_m = 0.1;
  path.speed_m_s = 0.1;
  // a 0.2 m square in (x_t, y_t) = (-z_W, y_W) from the contact point
  path.path_T = {Vector2(0, 0), Vector2(0, 0.2), Vector2(-0.2, 0.2), Vector2(-0.2, 0), Vector2(0, 0)};
  mission[2] = path;
  const Flight run = loop.run(kWall, mission, hoverAt(Vector3(0.0, 0.0, 1.2)), 60.0);
  ASSERT_FALSE(loop.planner().active()) << loop.planner().stepName();
  // the contact point is where the approach axis met the wall: (1.0, 0, 1.2); the square in world (y, z)
  double worst = 0.0;
  int on_path = 0;
  for (std::size_t i = 0; i < run.r.size(); ++i) {
    if (run.step[i] != "path") continue;
    const Vector3 tip = loop.tip(run.r[i]);
    const double y = tip.y(), z = tip.z() - 1.2;  // x_t = -z_W: path x -> -z
    // distance to the square's outline {0 <= y <= 0.2, 0 <= z <= 0.2}
    const double dy = std::min(std::abs(y), std::abs(y - 0.2)), dz = std::min(std::abs(z), std::abs(z - 0.2));
    const bool inside_y = y > -0.01 && y<0.21, inside_z = z> - 0.01 && z < 0.21;
    double d = 1.0;
    if (inside_z) d = std::min(d, dy);
    if (inside_y) d = std::min(d, dz);
    worst = std::max(worst, d);
    ++on_path;
    EXPECT_NEAR(-kWall.signedDistance(tip), 0.1 - kTipRadius_m, 0.002);
  }
  EXPECT_GT(on_path, 1000);  // 0.8 m at 0.1 m/s = 8 s = 2000 samples
  EXPECT_LE(worst, 0.02) << "the tip left the square by " << worst << " m";
}

// ---- refusals at load ----

TEST(SurfacePlannerParams, ImpossibleValuesAreRefusedNamingTheField) {
  const auto refused = [](const std::function<void(SurfacePlannerParams&)>& edit, const std::string& field) {
    SurfacePlannerParams p;
    edit(p);
    try {
      p.validate();
      ADD_FAILURE() << field << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  refused([](SurfacePlannerParams& p) { p.max_depth_m = 0.5; }, "max_depth_m");
  refused([](SurfacePlannerParams& p) { p.max_speed_m_s = NAN; }, "max_speed_m_s");
  refused([](SurfacePlannerParams& p) { p.knot_dt_s = 0.5; }, "knot_dt_s");
  refused([](SurfacePlannerParams& p) { p.lost_retreat_s = 0.1; }, "lost_retreat_s");
  refused([](SurfacePlannerParams& p) { p.stable_updates = 0; }, "stable_updates");
  EXPECT_NO_THROW(SurfacePlannerParams().validate());

  SurfacePlanner planner(vehicle(90.0), SurfacePlannerParams());
  std::vector<MissionStep> mission = pushAndSlide(0.7, 0.3);  // deeper than max_depth_m
  try {
    planner.setMission(mission, hoverAt(Vector3::Zero()), 0.0);
    ADD_FAILURE() << "a 0.7 m depth accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("step 1 (contact): depth_m = 0.7"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(planner.active());  // the previous (empty) mission kept
  for (const double tare_s : {0.1, -1.0, 11.0, double(NAN)}) {
    mission = pushAndSlide(0.1, 0.3);
    mission[1].tare_s = tare_s;
    try {
      planner.setMission(mission, hoverAt(Vector3::Zero()), 0.0);
      ADD_FAILURE() << "tare_s = " << tare_s << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("step 1 (contact): tare_s"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace omav_inspection
