// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/planning/surface_planner.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace omav_inspection {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kMinTransfer_s = 0.1;  // [s] the shortest transfer (a target already reached)
constexpr int kLimitChecks = 40;        // samples per transfer on which the limits are verified
constexpr int kMaxLengthenings = 10;    // x 1.15 each: at most 4x the duration the limits ask

double angleBetween(const Quaternion& a, const Quaternion& b) { return a.angularDistance(b); }

// The level attitude nearest to q: roll and pitch zero, the yaw psi that maximises trace(Rz(psi)^T R), i.e.
// psi = atan2(R10 - R01, R00 + R11). The heading of x_b would be 180 deg off after a pitch beyond 90 deg (an
// inverted vehicle facing a ceiling): levelling to it turned the vehicle 180 deg about a tilted axis, through
// attitudes the closed loop lost (phi_t = 30 deg, the vault).
Quaternion levelAt(const Quaternion& q) {
  const Matrix3 R = q.toRotationMatrix();
  return Quaternion(Eigen::AngleAxisd(std::atan2(R(1, 0) - R(0, 1), R(0, 0) + R(1, 1)), Vector3::UnitZ()));
}

ControlReference atRest(const Vector3& p_W, const Quaternion& q_WB) {
  ControlReference r;
  r.p_W = p_W;
  r.q_WB = q_WB.normalized();
  return r;
}

// Dense knots every dt from t0 to t0 + horizon, sampled from `coarse`.
Trajectory densify(const Trajectory& coarse, double t0, double horizon, double dt) {
  std::vector<TrajectoryKnot> knots;
  const int n = std::max(2, static_cast<int>(std::ceil(horizon / dt - 1e-9)) + 1);
  knots.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double t = t0 + std::min(horizon, i * dt);
    knots.push_back({t, coarse.sample(t)});
  }
  return Trajectory(std::move(knots));
}

}  // namespace

const char* kindName(MissionStep::Kind kind) {
  switch (kind) {
    case MissionStep::Kind::kApproach:
      return "approach";
    case MissionStep::Kind::kContact:
      return "contact";
    case MissionStep::Kind::kSlide:
      return "slide";
    case MissionStep::Kind::kPath:
      return "path";
    case MissionStep::Kind::kDwell:
      return "dwell";
    case MissionStep::Kind::kMeasure:
      return "measure";
    case MissionStep::Kind::kRetreat:
      return "retreat";
    case MissionStep::Kind::kLand:
      return "land";
  }
  return "unknown";
}

void SurfacePlannerParams::validate() const {
  std::ostringstream problems;
  const auto need = [&](bool ok, const char* field, double value, const char* rule) {
    if (!ok)
      problems << (problems.tellp() > 0 ? "; " : "") << "surface_planner." << field << " = " << value << " " << rule;
  };
  const auto positive = [&](double v, const char* field) {
    need(std::isfinite(v) && v > 0.0, field, v, "must be > 0");
  };
  positive(horizon_s, "horizon_s");
  positive(knot_dt_s, "knot_dt_s");
  positive(max_speed_m_s, "max_speed_m_s");
  positive(max_acceleration_m_s2, "max_acceleration_m_s2");
  positive(max_rotation_rate_rad_s, "max_rotation_rate_rad_s");
  positive(blend_s, "blend_s");
  positive(stable_normal_deg, "stable_normal_deg");
  positive(stable_distance_m, "stable_distance_m");
  positive(max_estimate_age_s, "max_estimate_age_s");
  positive(lost_hold_s, "lost_hold_s");
  positive(reached_m, "reached_m");
  positive(vertical_deg, "vertical_deg");
  need(!(knot_dt_s > 0.0) || knot_dt_s <= 0.1 * horizon_s, "knot_dt_s", knot_dt_s, "must be <= horizon_s / 10");
  need(!(horizon_s > 0.0) || horizon_s <= 10.0, "horizon_s", horizon_s, "must be <= 10 s");
  need(!(blend_s > 0.0) || blend_s < horizon_s, "blend_s", blend_s, "must be < horizon_s");
  need(std::isfinite(max_depth_m) && max_depth_m >= 0.6 && max_depth_m <= 2.0, "max_depth_m", max_depth_m,
       "must be in [0.6, 2] m (the force evaluation pushes 0.6 m behind the surface)");
  need(max_speed_m_s <= 2.0, "max_speed_m_s", max_speed_m_s, "must be <= 2 m/s near a structure");
  need(max_acceleration_m_s2 <= 5.0, "max_acceleration_m_s2", max_acceleration_m_s2, "must be <= 5 m/s^2");
  need(max_rotation_rate_rad_s <= 3.0, "max_rotation_rate_rad_s", max_rotation_rate_rad_s, "must be <= 3 rad/s");
  need(stable_updates >= 1 && stable_updates <= 50, "stable_updates", stable_updates, "must be in [1, 50]");
  need(!(lost_retreat_s > 0.0) || lost_retreat_s > lost_hold_s, "lost_retreat_s", lost_retreat_s,
       "must be > lost_hold_s");
  need(std::isfinite(lost_retreat_s) && lost_retreat_s > 0.0, "lost_retreat_s", lost_retreat_s, "must be > 0");
  need(vertical_deg < 45.0, "vertical_deg", vertical_deg, "must be < 45 deg");
  need(std::isfinite(max_push_fraction) && max_push_fraction > 0.0 && max_push_fraction <= 1.0, "max_push_fraction",
       max_push_fraction, "must be in (0, 1]");
  if (problems.tellp() > 0) throw std::invalid_argument(problems.str());
}

SurfacePlanner::SurfacePlanner(const VehicleModel& vehicle, const SurfacePlannerParams& params, const ContactLaw& law)
    : vehicle_(vehicle), params_(params), law_(law) {
  params_.validate();
  if (!(std::isfinite(law_.push_n_per_m) && law_.push_n_per_m >= 0.0 && std::isfinite(law_.max_push_n) &&
        law_.max_push_n >= 0.0))
    throw std::invalid_argument("contact law: push_n_per_m = " + std::to_string(law_.push_n_per_m) +
                                ", max_push_n = " + std::to_string(law_.max_push_n) + " must be finite and >= 0");
}

double SurfacePlanner::expectedForce_n(int index) const {
  if (index < 0 || index >= static_cast<int>(steps_.size())) return 0.0;
  const MissionStep& s = steps_[static_cast<std::size_t>(index)];
  switch (s.kind) {
    case MissionStep::Kind::kContact:
    case MissionStep::Kind::kSlide:
    case MissionStep::Kind::kPath:
      return s.force_n > 0.0 ? s.force_n : law_.push_n_per_m * s.depth_m;
    case MissionStep::Kind::kMeasure:  // holds its contact step's push
      return expectedForce_n(index - 1);
    default:
      return 0.0;
  }
}

int SurfacePlanner::measurePoint() const {
  if (!active() || steps_[static_cast<std::size_t>(step_)].kind != MissionStep::Kind::kMeasure) return 0;
  int point = 0;
  for (int i = 0; i <= step_; ++i) point += steps_[static_cast<std::size_t>(i)].kind == MissionStep::Kind::kMeasure;
  return point;
}

const char* SurfacePlanner::refusalName(Refusal r) {
  switch (r) {
    case Refusal::kNoValidEstimate:
      return "waiting_for_surface";
    case Refusal::kUnstableEstimate:
      return "unstable_estimate";
    case Refusal::kStaleEstimate:
      return "stale_estimate";
    case Refusal::kTooDeep:
      return "too_deep";
    case Refusal::kLostInContact:
      return "lost_in_contact";
    case Refusal::kPointRepeated:
      return "point_repeated";
    case Refusal::kPointSkipped:
      return "point_skipped";
    case Refusal::kCount:
      break;
  }
  return "unknown";
}

std::string SurfacePlanner::stepName() const {
  if (!active()) return aborted_ ? "aborted" : "done";
  return kindName(steps_[static_cast<std::size_t>(step_)].kind);
}

void SurfacePlanner::setMission(const std::vector<MissionStep>& mission, const ControlReference& start, double t_s) {
  std::vector<MissionStep> steps = mission;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    MissionStep& s = steps[i];
    std::ostringstream where;
    where << "mission step " << i << " (" << kindName(s.kind) << "): ";
    const auto bad = [&](const char* field, double value, const char* rule) {
      std::ostringstream m;
      m << where.str() << field << " = " << value << " " << rule;
      throw std::invalid_argument(m.str());
    };
    if (!s.position_W.allFinite()) bad("position_m", s.position_W.norm(), "must be finite");
    if (!(std::abs(s.attitude_WB.norm() - 1.0) < 1e-6))
      bad("attitude", s.attitude_WB.norm(), "must be a unit quaternion");
    if (!(std::isfinite(s.standoff_m) && s.standoff_m >= 0.05 && s.standoff_m <= 3.0))
      bad("standoff_m", s.standoff_m, "must be in [0.05, 3] m");
    if (!(std::isfinite(s.force_n) && s.force_n >= 0.0 && s.force_n <= 200.0))
      bad("force_n", s.force_n, "must be 0 (use depth_m) or in (0, 200] N");
    if (s.force_n > 0.0 && s.kind != MissionStep::Kind::kContact)
      bad("force_n", s.force_n, "only a contact step asks for a force (the steps after it keep its depth)");
    if (s.kind == MissionStep::Kind::kContact && s.force_n > 0.0) {  // the depth of the law's steady state
      if (!(law_.push_n_per_m > 0.0))
        bad("force_n", s.force_n, "needs the impedance law along z_t (the preset and gains): none given");
      s.depth_m = s.force_n / law_.push_n_per_m;  // m*_z K~_z d = F
      if (s.depth_m > params_.max_depth_m) {
        std::ostringstream m;
        m << where.str() << "force_n = " << s.force_n << " N needs a set point " << s.depth_m
          << " m behind the surface (F / m*_z K~_z, " << law_.push_n_per_m << " N/m) > surface_planner.max_depth_m "
          << params_.max_depth_m << " m";
        throw std::invalid_argument(m.str());
      }
    }
    if (!(std::isfinite(s.depth_m) && s.depth_m >= 0.0 && s.depth_m <= params_.max_depth_m))
      bad("depth_m", s.depth_m, "must be in [0, surface_planner.max_depth_m]");
    const bool pushes = s.kind == MissionStep::Kind::kContact || s.kind == MissionStep::Kind::kSlide ||
                        s.kind == MissionStep::Kind::kPath;
    const double push_n = s.force_n > 0.0 ? s.force_n : law_.push_n_per_m * s.depth_m;
    if (pushes && law_.max_push_n > 0.0 && push_n > params_.max_push_fraction * law_.max_push_n) {
      std::ostringstream m;
      m << where.str() << "a push of " << push_n << " N along z_t is more than surface_planner.max_push_fraction "
        << params_.max_push_fraction << " of the " << law_.max_push_n
        << " N the allocation can add to the weight along z_t";
      throw std::invalid_argument(m.str());
    }
    if (s.kind == MissionStep::Kind::kMeasure) {
      if (i == 0 || steps[i - 1].kind != MissionStep::Kind::kContact)
        bad("step", static_cast<double>(i), "a measure step must follow a contact step");
      if (!(std::isfinite(s.timeout_s) && s.timeout_s >= 0.5 && s.timeout_s <= 120.0))
        bad("timeout_s", s.timeout_s, "must be in [0.5, 120] s");
      if (!(s.attempts >= 1 && s.attempts <= 10)) bad("attempts", s.attempts, "must be in [1, 10]");
    }
    if (!(std::isfinite(s.speed_m_s) && s.speed_m_s > 0.0 && s.speed_m_s <= params_.max_speed_m_s))
      bad("speed_m_s", s.speed_m_s, "must be in (0, surface_planner.max_speed_m_s]");
    if (s.kind == MissionStep::Kind::kSlide) {
      if (!(s.direction_T.allFinite() && s.direction_T.norm() > 1e-6))
        bad("direction", s.direction_T.norm(), "must be non-zero");
      if (!(std::isfinite(s.length_m) && s.length_m > 0.0 && s.length_m <= 20.0))
        bad("length_m", s.length_m, "must be in (0, 20] m");
    }
    if (s.kind == MissionStep::Kind::kPath) {
      if (s.path_T.size() < 2) bad("path points", static_cast<double>(s.path_T.size()), "must be >= 2");
      for (const auto& p : s.path_T)
        if (!(p.allFinite() && p.norm() <= 5.0)) bad("path point norm", p.norm(), "must be finite and <= 5 m");
    }
    if (!(std::isfinite(s.tare_s) && (s.tare_s == 0.0 || (s.tare_s >= 0.4 && s.tare_s <= 10.0))))
      bad("tare_s", s.tare_s, "must be 0 (no tare) or in [0.4, 10] s");
    if (!(std::isfinite(s.duration_s) && s.duration_s >= 0.0 && s.duration_s <= 600.0))
      bad("duration_s", s.duration_s, "must be in [0, 600] s");
    if (!(std::isfinite(s.land_height_m) && s.land_height_m >= 0.0 && s.land_height_m <= 2.0))
      bad("land_height_m", s.land_height_m, "must be in [0, 2] m");
  }
  steps_ = steps;
  step_ = 0;
  aborted_ = false;
  attempt_ = 0;
  out_of_contact_ = 0;
  measurement_reported_ = false;
  repeat_contact_ = false;
  backing_off_ = false;
  step_start_s_ = last_update_s_ = t_s;
  trajectory_ = Trajectory({{t_s, start}});
  history_.clear();
  last_good_ = SurfaceObservation();
  step_fresh_ = true;
  lost_since_s_ = -1.0;
  retreating_after_loss_ = false;
  arc_s_m_ = 0.0;
  hold_ = {start.p_W, start.q_WB};
  last_event_ = "mission of " + std::to_string(steps.size()) + " steps";
}

void SurfacePlanner::advance(double t_s, const std::string& why) {
  if (steps_[static_cast<std::size_t>(step_)].kind == MissionStep::Kind::kMeasure) attempt_ = 0;  // the next point
  if (steps_[static_cast<std::size_t>(step_)].kind == MissionStep::Kind::kContact) repeat_contact_ = false;
  ++step_;
  measurement_reported_ = false;  // a reading counts for the measure step it was reported in
  step_fresh_ = true;
  arc_s_m_ = 0.0;
  const ControlReference r = reference(t_s);
  hold_ = {r.p_W, r.q_WB};
  last_event_ = why + ": " + stepName();
}

// A measure step that got no reading: its contact step again (attempts left), else on to the next step.
void SurfacePlanner::repeatOrSkip(double t_s, const std::string& why) {
  const MissionStep& step = steps_[static_cast<std::size_t>(step_)];
  if (attempt_ + 1 < step.attempts) {
    ++attempt_;
    refuse(Refusal::kPointRepeated, why + ": contact again (attempt " + std::to_string(attempt_ + 1) + " of " +
                                        std::to_string(step.attempts) + ")");
    --step_;  // the contact step before it, entered afresh without a second tare, from the stand-off
    step_fresh_ = true;
    measurement_reported_ = false;
    repeat_contact_ = true;
    backing_off_ = true;
    const ControlReference r = reference(t_s);
    hold_ = {r.p_W, r.q_WB};
    return;
  }
  refuse(Refusal::kPointSkipped, why + ": skipped after " + std::to_string(step.attempts) + " attempts");
  advance(t_s, last_event_);
}

// [m] Where a repeated contact backs off to: the stand-off of the approach before it (0.1 m without one).
double SurfacePlanner::repeatStandoff_m() const {
  for (int i = step_; i >= 0; --i)
    if (steps_[static_cast<std::size_t>(i)].kind == MissionStep::Kind::kApproach)
      return steps_[static_cast<std::size_t>(i)].standoff_m;
  return 0.1;
}

void SurfacePlanner::refuse(Refusal r, const std::string& why) {
  ++refusals_[static_cast<int>(r)];
  last_event_ = std::string(refusalName(r)) + ": " + why;
}

bool SurfacePlanner::stable(const SurfaceObservation& s) const {
  if (static_cast<int>(history_.size()) < params_.stable_updates) return false;
  for (const auto& h : history_) {
    if (std::acos(std::clamp(h.normal_W.dot(s.normal_W), -1.0, 1.0)) > params_.stable_normal_deg * kDeg) return false;
    if (std::abs((h.point_W - s.point_W).dot(s.normal_W)) > params_.stable_distance_m) return false;
  }
  return true;
}

Quaternion SurfacePlanner::alignedAttitude(const Vector3& n_W, const Quaternion& q_near) const {
  const Vector3 z_t = -n_W.normalized();
  const Vector3 y_near = q_near.normalized() * Vector3::UnitY();
  Vector3 y_t;
  if (std::abs(z_t.z()) > std::cos(params_.vertical_deg * kDeg)) {
    // z_t near vertical: "level" says nothing about the rotation about z_t; keep the current y_b, projected
    y_t = y_near - y_near.dot(z_t) * z_t;
    if (y_t.norm() < 1e-6) {  // y_b along z_t: take x_b's projection turned a quarter about z_t
      const Vector3 x_near = q_near.normalized() * Vector3::UnitX();
      y_t = z_t.cross(x_near - x_near.dot(z_t) * z_t);
    }
  } else {
    y_t = Vector3::UnitZ().cross(z_t);      // horizontal and perpendicular to z_t: y_b level
    if (y_t.dot(y_near) < 0.0) y_t = -y_t;  // the one nearer the current heading: never flip
  }
  y_t.normalize();
  Matrix3 R_WT;
  R_WT.col(0) = y_t.cross(z_t);
  R_WT.col(1) = y_t;
  R_WT.col(2) = z_t;
  return Quaternion(R_WT * vehicle_.R_BT().transpose()).normalized();
}

Vector3 SurfacePlanner::bodyForTip(const Vector3& tip_W, const Quaternion& q_WB) const {
  return tip_W - q_WB * vehicle_.toolTip_B();
}

Vector3 SurfacePlanner::tipOf(const ControlReference& r) const { return r.p_W + r.q_WB * vehicle_.toolTip_B(); }

Vector3 SurfacePlanner::axisOnPlane(const ControlReference& r, const SurfaceObservation& s) const {
  const Vector3 tip = tipOf(r), z_t = r.q_WB * vehicle_.R_BT().col(2);
  const double along = z_t.dot(s.normal_W), height = (tip - s.point_W).dot(s.normal_W);
  if (along < -0.1) return tip + z_t * (-height / along);
  return tip - height * s.normal_W;  // the axis grazes the plane: the tip's foot on it
}

bool SurfacePlanner::reached(const ControlReference& r, const Pose& target) const {
  return (r.p_W - target.p_W).norm() < params_.reached_m && r.v_W.norm() < 0.02 &&
         angleBetween(r.q_WB, target.q_WB) < 1.0 * kDeg;
}

Trajectory SurfacePlanner::transfer(const ControlReference& from, double t_s, const Pose& to,
                                    double max_speed_m_s) const {
  const double v_max = max_speed_m_s > 0.0 ? std::min(max_speed_m_s, params_.max_speed_m_s) : params_.max_speed_m_s;
  const auto duration = [&](const Pose& goal) {  // the quintic's duration at the limits, from rest
    const double distance = (goal.p_W - from.p_W).norm();
    return std::max({kMinTransfer_s, 1.875 * distance / v_max,
                     std::sqrt(5.7735 * distance / params_.max_acceleration_m_s2),
                     1.875 * angleBetween(from.q_WB, goal.q_WB) / params_.max_rotation_rate_rad_s});
  };
  // A transfer longer than the horizon pursues the pose a horizon's worth along the way (a carrot), at rest:
  // replanned at 5 Hz the reference moves on at about 0.9 of the limit (a quintic replanned every update in
  // its steady state: 60 L / (36 T) = 1.67 L / T) and stops at the end of the horizon sent if the planner
  // stops. One long quintic instead carries its start's velocity, acceleration and rate on almost unopposed
  // (its restoring jerk falls with T^2 and T^3): a slow contact step (0.05 m/s over 0.4 m, T = 15 s) that
  // began with the approach's residual 0.02 m/s and 0.04 rad/s wandered 0.5 m and 2 rad from its target.
  Pose goal = to;
  double T = duration(to);
  if (T > params_.horizon_s) {
    const double f = params_.horizon_s / T;
    goal.p_W = from.p_W + f * (to.p_W - from.p_W);
    goal.q_WB = from.q_WB.slerp(f, to.q_WB).normalized();
    T = duration(goal);
  }
  const ControlReference rest = atRest(goal.p_W, goal.q_WB);
  // The limits bound what the transfer adds, not where it starts: a reference already faster than a limit
  // (a slow contact step taking over a faster move) can only be brought down, so its own speed, acceleration
  // and rate are the bound. The lengthening is capped (1.15^10 = 4x): a transfer that cannot meet a limit is
  // not helped by a duration that lets its start state run on.
  const double v_lim = std::max(v_max, from.v_W.norm());
  const double a_lim = std::max(params_.max_acceleration_m_s2, from.a_W.norm());
  const double w_lim = std::max(params_.max_rotation_rate_rad_s, from.omega_W.norm());
  Trajectory segment;
  for (int k = 0; k <= kMaxLengthenings; ++k, T *= 1.15) {
    segment = Trajectory({{t_s, from}, {t_s + T, rest}});
    bool within = true;
    for (int i = 1; i <= kLimitChecks && within; ++i) {
      const ControlReference r = segment.sample(t_s + T * i / kLimitChecks);
      within = r.v_W.norm() <= v_lim * 1.001 && r.a_W.norm() <= a_lim * 1.001 && r.omega_W.norm() <= w_lim * 1.001;
    }
    if (within) break;
  }
  return densify(segment, t_s, params_.horizon_s, params_.knot_dt_s);
}

Trajectory SurfacePlanner::glide(const ControlReference& from, double t_s, const Pose& rejoin,
                                 const Vector3& velocity_W) const {
  ControlReference at = atRest(rejoin.p_W, rejoin.q_WB);
  at.v_W = velocity_W;
  const double rest = params_.horizon_s - params_.blend_s;
  ControlReference end = at;
  end.p_W = rejoin.p_W + velocity_W * rest;
  const Trajectory coarse({{t_s, from}, {t_s + params_.blend_s, at}, {t_s + params_.horizon_s, end}});
  return densify(coarse, t_s, params_.horizon_s, params_.knot_dt_s);
}

const Trajectory& SurfacePlanner::update(double t_s, const SurfaceObservation& observed, bool in_contact) {
  const double dt = std::max(0.0, t_s - last_update_s_);
  last_update_s_ = t_s;
  const ControlReference from = reference(t_s);
  tare_request_.reset();  // one update's answer

  // The observation this update may use: valid and fresh.
  SurfaceObservation s = observed;
  if (s.valid && !(s.point_W.allFinite() && s.normal_W.allFinite() && std::abs(s.normal_W.norm() - 1.0) < 1e-3)) {
    s.valid = false;
    refuse(Refusal::kNoValidEstimate, "a non-finite or non-unit observation");
  }
  if (s.valid && t_s - s.t_s > params_.max_estimate_age_s) {
    s.valid = false;
    refuse(Refusal::kStaleEstimate, "the newest estimate is " + std::to_string(t_s - s.t_s) + " s old");
  }
  if (s.valid) {
    history_.push_back(s);
    if (static_cast<int>(history_.size()) > params_.stable_updates) history_.erase(history_.begin());
  } else {
    history_.clear();
  }
  const bool is_stable = s.valid && stable(s);
  if (is_stable) last_good_ = s;

  if (!active()) {
    trajectory_ = transfer(from, t_s, hold_);
    return trajectory_;
  }
  const MissionStep& step = steps_[static_cast<std::size_t>(step_)];
  const bool contact_step = step.kind == MissionStep::Kind::kSlide || step.kind == MissionStep::Kind::kPath ||
                            (step.kind == MissionStep::Kind::kContact && last_good_.valid) ||
                            (step.kind == MissionStep::Kind::kDwell && in_contact) ||
                            step.kind == MissionStep::Kind::kMeasure;

  // In contact without an estimate: go on with the last good one, then hold, then retreat and abort.
  if (contact_step && !s.valid) {
    if (lost_since_s_ < 0.0) lost_since_s_ = t_s;
    // + 1 us: update times are sums of periods (5 x 0.2 s is not exactly 1.0 s); a timer must not slip an update
    const double lost = t_s - lost_since_s_ + 1e-6;
    if (lost >= params_.lost_retreat_s) {
      refuse(Refusal::kLostInContact, "no estimate for " + std::to_string(lost) + " s: retreat, mission aborted");
      MissionStep retreat;
      retreat.kind = MissionStep::Kind::kRetreat;
      retreat.standoff_m = std::max(0.3, step.standoff_m);
      steps_.resize(static_cast<std::size_t>(step_) + 1);
      steps_.push_back(retreat);
      lost_since_s_ = -1.0;
      retreating_after_loss_ = true;
      advance(t_s, "estimate lost");
      plan(t_s, dt, from, last_good_, false, in_contact);
      return trajectory_;
    }
    if (lost >= params_.lost_hold_s) {
      if (lost - dt < params_.lost_hold_s) {
        // where it can stop: a smooth stop from v in T = 2 |v| / a_max covers v T / 2
        const double stop_s = 2.0 * from.v_W.norm() / params_.max_acceleration_m_s2;
        hold_ = {from.p_W + 0.5 * stop_s * from.v_W, from.q_WB};
        refuse(Refusal::kLostInContact, "no estimate for " + std::to_string(lost) + " s: holding");
      }
      trajectory_ = transfer(from, t_s, hold_);
      return trajectory_;
    }
    s = last_good_;  // a short loss: the last good surface
  } else if (s.valid) {
    lost_since_s_ = -1.0;
  }
  plan(t_s, dt, from, s, is_stable, in_contact);
  return trajectory_;
}

void SurfacePlanner::plan(double t_s, double dt, const ControlReference& from, const SurfaceObservation& s,
                          bool is_stable, bool in_contact) {
  const MissionStep& step = steps_[static_cast<std::size_t>(step_)];
  const bool fresh = step_fresh_;
  if (fresh) {  // the step's first update: its clock and the pose it holds start here
    step_fresh_ = false;
    step_start_s_ = t_s;
    hold_ = {from.p_W, from.q_WB};
    tare_taken_ = repeat_contact_;  // a repeated contact keeps the first one's tare
    out_of_contact_ = 0;
  }
  switch (step.kind) {
    case MissionStep::Kind::kApproach: {
      // First the commanded pose (where the paper's pilot put the vehicle, facing the surface); a surface seen
      // on the way there (the floor under a vehicle about to turn toward a ceiling) is not the one meant.
      const Pose commanded{step.position_W, step.attitude_WB};
      if (fresh) at_commanded_pose_ = false;
      if (!at_commanded_pose_ && reached(from, commanded)) at_commanded_pose_ = true;
      if (!at_commanded_pose_ || !is_stable) {
        if (!s.valid) refuse(Refusal::kNoValidEstimate, "approach to the commanded pose");
        trajectory_ = transfer(from, t_s, commanded);
        break;
      }
      const Quaternion q = alignedAttitude(s.normal_W, from.q_WB);
      const Pose target{bodyForTip(axisOnPlane(from, s) + (step.standoff_m + tipRadius()) * s.normal_W, q), q};
      trajectory_ = transfer(from, t_s, target);
      if (reached(from, target)) advance(t_s, "at the stand-off");
      break;
    }
    case MissionStep::Kind::kContact: {
      if (backing_off_) {  // a repeat: out to the stand-off first, then in again, a new touch
        if (!s.valid) {
          trajectory_ = transfer(from, t_s, hold_);
          break;
        }
        const Quaternion q = alignedAttitude(s.normal_W, from.q_WB);
        const Pose out{bodyForTip(axisOnPlane(from, s) + (repeatStandoff_m() + tipRadius()) * s.normal_W, q), q};
        trajectory_ = transfer(from, t_s, out, step.speed_m_s);
        if (reached(from, out)) {
          backing_off_ = false;
          last_event_ = "backed off to the stand-off: going in again";
        }
        break;
      }
      if (step.tare_s > 0.0 && !tare_taken_) {  // at rest at the stand-off first: the estimate shows the model error
        trajectory_ = transfer(from, t_s, hold_);
        if (t_s - step_start_s_ + 1e-6 >= step.tare_s) {
          tare_taken_ = true;
          tare_request_ = TareWindow{step_start_s_ + 0.5 * step.tare_s, t_s};
          last_event_ = "tare taken at the stand-off: going in";
        }
        break;
      }
      if (!is_stable) {
        refuse(s.valid ? Refusal::kUnstableEstimate : Refusal::kNoValidEstimate,
               "no contact without a stable estimate");
        trajectory_ = transfer(from, t_s, hold_);
        break;
      }
      double depth = step.depth_m;
      if (depth > params_.max_depth_m) {
        refuse(Refusal::kTooDeep, "depth clamped to max_depth_m");
        depth = params_.max_depth_m;
      }
      const Quaternion q = alignedAttitude(s.normal_W, from.q_WB);
      const Pose target{bodyForTip(axisOnPlane(from, s) + (tipRadius() - depth) * s.normal_W, q), q};
      hold_ = {from.p_W, from.q_WB};
      trajectory_ = transfer(from, t_s, target, step.speed_m_s);  // going in slowly: no impact, no bounce
      if (reached(from, target)) advance(t_s, in_contact ? "in contact" : "at the contact target, no contact sensed");
      break;
    }
    case MissionStep::Kind::kSlide:
    case MissionStep::Kind::kPath: {
      const Quaternion q = alignedAttitude(s.normal_W, from.q_WB);
      const Matrix3 R_WT = q.toRotationMatrix() * vehicle_.R_BT();
      const Vector3 tip = tipOf(from);
      const Vector3 on_surface = tip - (tip - s.point_W).dot(s.normal_W) * s.normal_W;
      const auto tangent = [&](const Vector3& d) {
        const Vector3 t = d - d.dot(s.normal_W) * s.normal_W;
        return t.norm() > 1e-9 ? Vector3(t.normalized()) : Vector3::Zero();
      };
      Vector3 rejoin_on_surface, velocity;
      bool finished = false;
      if (step.kind == MissionStep::Kind::kSlide) {
        const Vector3 d = tangent(R_WT.col(0) * step.direction_T.x() + R_WT.col(1) * step.direction_T.y());
        if (!fresh) arc_s_m_ += std::max(0.0, (tip - tipOf(trajectory_.sample(t_s - dt))).dot(d));
        const double left = std::max(0.0, step.length_m - arc_s_m_);
        const double ahead = std::min(left, step.speed_m_s * params_.blend_s);
        rejoin_on_surface = on_surface + ahead * d;
        velocity = left > step.speed_m_s * params_.blend_s ? Vector3(step.speed_m_s * d) : Vector3::Zero();
        finished = left <= 1e-3;
      } else {
        if (fresh) {  // the path's plane frame: at the contact point, the tool's axes
          path_origin_W_ = on_surface;
          path_u_W_ = tangent(R_WT.col(0));
          path_v_W_ = tangent(R_WT.col(1));
        }
        // the polyline in world, its point at arc length `at`, and the direction there
        double total = 0.0;
        for (std::size_t i = 1; i < step.path_T.size(); ++i) total += (step.path_T[i] - step.path_T[i - 1]).norm();
        const double at = std::min(total, step.speed_m_s * (t_s - step_start_s_ + params_.blend_s));
        double walked = 0.0;
        Vector2 point = step.path_T.back(), dir = Vector2::Zero();
        for (std::size_t i = 1; i < step.path_T.size(); ++i) {
          const double len = (step.path_T[i] - step.path_T[i - 1]).norm();
          if (len < 1e-9) continue;
          if (walked + len >= at) {
            dir = (step.path_T[i] - step.path_T[i - 1]) / len;
            point = step.path_T[i - 1] + (at - walked) * dir;
            break;
          }
          walked += len;
        }
        const Vector3 p_W = path_origin_W_ + point.x() * path_u_W_ + point.y() * path_v_W_;
        rejoin_on_surface = p_W - (p_W - s.point_W).dot(s.normal_W) * s.normal_W;
        velocity =
            at < total ? Vector3(step.speed_m_s * tangent(dir.x() * path_u_W_ + dir.y() * path_v_W_)) : Vector3::Zero();
        finished = at >= total &&
                   (tip - (rejoin_on_surface + (tipRadius() - step.depth_m) * s.normal_W)).norm() < params_.reached_m;
      }
      const Pose rejoin{bodyForTip(rejoin_on_surface + (tipRadius() - step.depth_m) * s.normal_W, q), q};
      trajectory_ = glide(from, t_s, rejoin, velocity);
      if (finished) advance(t_s, "traced");
      break;
    }
    case MissionStep::Kind::kDwell:
      trajectory_ = transfer(from, t_s, hold_);
      if (t_s - step_start_s_ + 1e-6 >= step.duration_s) advance(t_s, "dwelt");
      break;
    case MissionStep::Kind::kMeasure: {  // hold the contact step's target until a reading is reported
      trajectory_ = transfer(from, t_s, hold_);
      const std::string point = "point " + std::to_string(measurePoint());
      out_of_contact_ = in_contact ? 0 : out_of_contact_ + 1;
      if (measurement_reported_)
        advance(t_s, point + " measured (attempt " + std::to_string(attempt_ + 1) + ")");
      else if (out_of_contact_ >= 2)
        repeatOrSkip(t_s, point + ": no contact for two updates");
      else if (t_s - step_start_s_ + 1e-6 >= step.timeout_s)
        repeatOrSkip(t_s, point + ": no reading in " + std::to_string(step.timeout_s) + " s");
      break;
    }
    case MissionStep::Kind::kRetreat: {
      // back along the last good normal to the stand-off, then level where it is
      const SurfaceObservation& g = last_good_;
      const Quaternion q = hold_.q_WB;
      Pose target{hold_.p_W, q};
      const Vector3 tip_hold = tipOf(atRest(hold_.p_W, q));
      const double ahead = (tip_hold - g.point_W).dot(g.normal_W) - tipRadius();  // the sphere's surface
      if (g.valid && ahead < step.standoff_m)  // straight back along the normal from where the step began
        target.p_W = bodyForTip(tip_hold + (step.standoff_m - ahead) * g.normal_W, q);
      if (reached(from, target) || angleBetween(from.q_WB, q) > 1.0 * kDeg) target.q_WB = levelAt(q);
      trajectory_ = transfer(from, t_s, target);
      if (reached(from, target) && angleBetween(target.q_WB, levelAt(q)) < 1e-6) {
        const bool abort = retreating_after_loss_;
        advance(t_s, "retreated");
        if (abort) {
          aborted_ = true;
          step_ = static_cast<int>(steps_.size());
        }
      }
      break;
    }
    case MissionStep::Kind::kLand: {
      const Pose target{Vector3(hold_.p_W.x(), hold_.p_W.y(), step.land_height_m), levelAt(hold_.q_WB)};
      trajectory_ = transfer(from, t_s, target);
      if (reached(from, target)) advance(t_s, "landed");
      break;
    }
  }
}

}  // namespace omav_inspection
