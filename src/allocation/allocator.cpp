// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/allocation/allocator.h"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "omav_inspection/common/refusals.h"
#include "omav_inspection/common/yaml_reader.h"

namespace omav_inspection {
namespace {

constexpr double kTwoPi = 6.283185307179586;
constexpr double kMinCosForLift = 0.2;   // [-] a lagging group tilted beyond 78 deg is not asked for lift
constexpr double kReversalTieRad = 0.1;  // [rad] a target within this of opposite the tilt is taken toward zero

using GroupVector = Eigen::Matrix<double, 2 * kNumGroups, 1>;  // [vertical_0, lateral_0, vertical_1, ...] [N]

}  // namespace

void Allocator::Params::validate() const {
  Refusals r("allocator");
  r.nonNegative("hold_force_n", hold_force_n);
  r.positive("max_dt_s", max_dt_s);
  if (!(nominal_dt_s > 0.0 && nominal_dt_s <= max_dt_s))
    r.refuse("nominal_dt_s", nominal_dt_s, "must be in (0, max_dt_s]");
  if (!(unwind_start_rad > 0.5 * kTwoPi && unwind_start_rad < kTwoPi))
    r.refuse("unwind_start_rad", unwind_start_rad, "must be in (pi, 2 pi): the other branch must be nearer zero");
  r.positive("unwind_fade_s", unwind_fade_s);
  r.throwIfAny();
}

Allocator::Params allocatorParamsFromYaml(const YAML::Node& root, const std::string& source) {
  YamlReader y(root, "controller config", source);
  Allocator::Params p;
  p.hold_force_n = y.number("allocator.hold_force_n");
  p.nominal_dt_s = y.number("allocator.nominal_dt_s");
  p.max_dt_s = y.number("allocator.max_dt_s");
  return y.checked(p);
}

Allocator::Allocator(const VehicleModel& vehicle, const Params& params)
    : vehicle_(vehicle), params_(params), forward_(vehicle) {
  vehicle_.validate();
  params_.validate();
  phase_.fill(Phase::kTracking);
  f_max_ = vehicle_.groupThrustMax_n();
  f_min_ = vehicle_.groupThrustMin_n();
  weight_n_ = vehicle_.mass_kg * vehicle_.gravity_m_s2;
  force_limit_n_ = kNumGroups * f_max_;                            // every group at f_max, all aligned
  torque_limit_nm_ = kNumGroups * f_max_ * vehicle_.arm_length_m;  // every group at f_max, all tangential
  setFailedRotors(RotorSet());
}

// Each group's force = vertical * z_b + lateral * e_t,g, applied at p_g; with the two rotors of a group at equal
// speed their drag torques cancel, so the map [vertical; lateral] -> wrench is constant. A group with one rotor
// left carries its force f d_g on that rotor alone, whose drag torque -s k_d w^2 d_g = -s (k_d / k_f) f d_g is
// along the same axis: still linear in [vertical; lateral], one more term in the torque rows. No rotor left: zero.
AllocationMatrix Allocator::buildMatrix(const VehicleModel& vehicle, const RotorSet& failed) {
  AllocationMatrix A;
  const double drag_per_thrust_m = vehicle.drag_coefficient_nm_s2 / vehicle.thrust_coefficient_n_s2;
  for (int g = 0; g < kNumGroups; ++g) {
    const Vector3 p = vehicle.groupPosition_B(g);
    const Vector3 vertical = Vector3::UnitZ();
    const Vector3 lateral = vehicle.groupTangential_B(g);
    int healthy = 0;
    double spin = 0.0;  // the survivor's spin direction, if one is left
    for (int r = 0; r < kRotorsPerGroup; ++r)
      if (!failed[static_cast<std::size_t>(kRotorsPerGroup * g + r)]) {
        ++healthy;
        spin = vehicle.rotor_spin_direction[static_cast<std::size_t>(r)];
      }
    const double drag = healthy == 1 ? -spin * drag_per_thrust_m : 0.0;  // [m] torque per newton along d_g
    A.block<3, 1>(0, 2 * g) = vertical;
    A.block<3, 1>(3, 2 * g) = p.cross(vertical) + drag * vertical;
    A.block<3, 1>(0, 2 * g + 1) = lateral;
    A.block<3, 1>(3, 2 * g + 1) = p.cross(lateral) + drag * lateral;
    if (healthy == 0) A.middleCols<2>(2 * g).setZero();
  }
  return A;
}

void Allocator::setFailedRotors(const RotorSet& failed) {
  const AllocationMatrix A = buildMatrix(vehicle_, failed);
  // Minimum-norm right inverse (minimum sum of squared group forces), computed once per declaration.
  const Matrix6 AAt = A * A.transpose();
  Eigen::FullPivLU<Matrix6> lu(AAt);
  lu.setThreshold(1e-6);
  if (!lu.isInvertible())
    throw std::invalid_argument("allocator: failed rotors " + failed.to_string() +
                                " (bit 2 g + r): the rest cannot span the body wrench; declaration refused");
  A_ = A;
  A_pinv_ = A_.transpose() * lu.inverse();
  failed_ = failed;
  const double rotor_max_n = std::min(vehicle_.rotorThrustMax_n(), f_max_);
  const double rotor_min_n =
      vehicle_.thrust_coefficient_n_s2 * vehicle_.rotor_speed_min_rad_s * vehicle_.rotor_speed_min_rad_s;
  for (int g = 0; g < kNumGroups; ++g) {
    healthy_rotors_[g] = kRotorsPerGroup - static_cast<int>(failed_[2 * g]) - static_cast<int>(failed_[2 * g + 1]);
    group_max_n_[g] = healthy_rotors_[g] == 2 ? f_max_ : healthy_rotors_[g] * rotor_max_n;
    group_min_n_[g] = healthy_rotors_[g] == 2 ? f_min_ : healthy_rotors_[g] * rotor_min_n;
  }
  for (int g = 0; g < kNumGroups; ++g) {
    GroupShares shares = GroupShares::Ones();
    shares[g] = 0.0;
    has_without_group_inverse_[g] = healthy_rotors_[g] == 1 && sharedInverse(shares, &without_group_inverse_[g]);
  }
}

// What no combination of actuator states can exceed: a vector beyond `limit` is scaled back to it, direction
// kept, so finite but absurd numbers (1e308) cannot overflow the desaturation. Returns the fraction kept.
double Allocator::scaleBack(Vector3& v, double limit) {
  const double largest = v.cwiseAbs().maxCoeff();  // divide first: the norm of 1e308 components overflows
  if (largest == 0.0) return 1.0;
  const double norm = (v / largest).norm();  // |v| / largest
  if (largest * norm <= limit) return 1.0;
  v = (v / largest) * (limit / norm);
  return (limit / largest) / norm;
}

void Allocator::reset(const TiltAngles& tilt_rad) {
  for (int g = 0; g < kNumGroups; ++g)
    tilt_rad_[g] = std::clamp(tilt_rad[g], vehicle_.tilt_min_rad, vehicle_.tilt_max_rad);
  phase_.fill(Phase::kTracking);
  share_.setOnes();
  unwinding_ = false;
}

// The equivalent of `target` nearest `current`, inside the travel. A target (nearly) opposite the tilt — a
// group's force reversing through zero, e.g. at each half turn of a roll — is as near one way as the other:
// it is taken toward zero, so the reversals do not wind the tilt up. Beyond a limit: the other branch, a turn
// back, unless the group is handing its share over to unwind (`wait_at_limit`): it waits there meanwhile.
double Allocator::unwrapNearest(double target, double current, bool wait_at_limit) const {
  const double diff = target - current;
  double candidate = target;
  if (std::abs(diff) > 0.5 * kTwoPi) candidate = current + (diff - kTwoPi * std::nearbyint(diff / kTwoPi));
  if (params_.rate_limit && std::abs(candidate - current) > 0.5 * kTwoPi - kReversalTieRad) {
    const double other = candidate > current ? candidate - kTwoPi : candidate + kTwoPi;
    if (std::abs(other) < std::abs(candidate)) candidate = other;
  }
  if (candidate > vehicle_.tilt_max_rad) candidate = wait_at_limit ? vehicle_.tilt_max_rad : candidate - kTwoPi;
  if (candidate < vehicle_.tilt_min_rad) candidate = wait_at_limit ? vehicle_.tilt_min_rad : candidate + kTwoPi;
  return candidate;
}

// ---- tilt unwind ----

// Beyond unwind_start_rad, with the other branch (a turn nearer zero) inside the travel.
bool Allocator::canUnwindFrom(double tilt) const {
  if (!params_.rate_limit || !(std::abs(tilt) > params_.unwind_start_rad)) return false;
  const double other = tilt > 0.0 ? tilt - kTwoPi : tilt + kTwoPi;
  return other >= vehicle_.tilt_min_rad && other <= vehicle_.tilt_max_rad;
}

GroupVector Allocator::perColumn(const GroupShares& shares) {
  GroupVector columns;
  for (int g = 0; g < kNumGroups; ++g) columns.segment<2>(2 * g).setConstant(shares[g]);
  return columns;
}

bool Allocator::sharedInverse(const GroupShares& shares, InverseMatrix* inverse) const {
  const Matrix6 ASAt = A_ * perColumn(shares).asDiagonal() * A_.transpose();
  Eigen::FullPivLU<Matrix6> lu(ASAt);
  lu.setThreshold(1e-6);  // relative to the largest pivot: two groups alone do not span the wrench
  if (!lu.isInvertible()) return false;
  *inverse = A_.transpose() * lu.inverse();
  return true;
}

// Shares move linearly over unwind_fade_s: a group fading out reaches 0 and swings; one fading in reaches 1.
void Allocator::advanceUnwinds(double dt_s) {
  const double step = std::isfinite(dt_s) ? std::max(0.0, dt_s) / params_.unwind_fade_s : 1.0;
  unwinding_ = false;
  for (int g = 0; g < kNumGroups; ++g) {
    if (phase_[g] == Phase::kFadingOut) {
      share_[g] = std::max(0.0, share_[g] - step);
      if (share_[g] == 0.0) {
        phase_[g] = Phase::kSwinging;
        unwind_goal_rad_[g] = std::numeric_limits<double>::quiet_NaN();  // set from its direction (swingStep)
      }
    } else if (phase_[g] == Phase::kFadingIn) {
      share_[g] = std::min(1.0, share_[g] + step);
      if (share_[g] == 1.0) phase_[g] = Phase::kTracking;
    }
    unwinding_ |= phase_[g] != Phase::kTracking;
  }
}

// A group wound beyond unwind_start_rad starts handing its share over when no other group is unwinding and the
// others can carry the request without it unsaturated: it unwinds where its force allows it. Within one fade
// of the travel limit (tilt_rate_max unwind_fade_s) it starts whenever the others span the wrench at all (the
// priority desaturation then decides what they keep): waiting longer loses more. Most wound first. One at a
// time: the four groups a roll winds wind together, and two or more of them gone leave the others short of
// lateral force (at a 90 deg roll the weight is lateral).
void Allocator::startUnwinds(const Vector3& force_B, const Vector3& torque_B) {
  if (!(tilt_rad_.cwiseAbs().maxCoeff() > params_.unwind_start_rad)) return;  // nothing wound up: as before
  std::array<int, kNumGroups> order;
  for (int g = 0; g < kNumGroups; ++g) order[g] = g;
  std::sort(order.begin(), order.end(), [&](int a, int b) { return std::abs(tilt_rad_[a]) > std::abs(tilt_rad_[b]); });
  int under_way = 0;
  for (int g = 0; g < kNumGroups; ++g) under_way += phase_[g] != Phase::kTracking;
  const double limit_zone = vehicle_.tilt_rate_max_rad_s * params_.unwind_fade_s;  // [rad]
  for (const int g : order) {
    if (phase_[g] != Phase::kTracking || !canUnwindFrom(tilt_rad_[g])) continue;
    const bool at_limit =
        tilt_rad_[g] >= vehicle_.tilt_max_rad - limit_zone || tilt_rad_[g] <= vehicle_.tilt_min_rad + limit_zone;
    if (under_way > 0 && !at_limit) continue;
    GroupShares shares = share_;  // where the unwinds under way are going: those fading out carry nothing
    for (int k = 0; k < kNumGroups; ++k)
      if (phase_[k] == Phase::kFadingOut || phase_[k] == Phase::kSwinging || k == g) shares[k] = 0.0;
    InverseMatrix inverse;
    if (!sharedInverse(shares, &inverse)) continue;
    if (!at_limit) {
      GroupVector u = inverse.leftCols<3>() * force_B + inverse.rightCols<3>() * torque_B;
      for (int k = 0; k < kNumGroups; ++k) u.segment<2>(2 * k) *= shares[k];
      if (!feasible(u)) continue;
    }
    ++under_way;
    phase_[g] = Phase::kFadingOut;
    unwinding_ = true;
  }
}

// One step of a swinging group (share 0, idle thrust) toward the other branch of its direction (vertical,
// lateral: what it would carry), followed as it moves. Arrived, it fades back in. Returns the new tilt.
double Allocator::swingStep(int g, double vertical, double lateral, double max_step) {
  const double tilt = tilt_rad_[g];
  const bool directed = std::hypot(vertical, lateral) >= params_.hold_force_n;
  const double direction = directed ? std::atan2(lateral, vertical) : tilt;
  double& goal = unwind_goal_rad_[g];
  if (std::isnan(goal)) {  // the swing starts: a turn back from the equivalent nearest the tilt
    const double diff = direction - tilt;
    const double nearest = tilt + (diff - kTwoPi * std::nearbyint(diff / kTwoPi));
    if (!canUnwindFrom(nearest)) {  // it came back inside while fading out: no turn to unwind
      phase_[g] = Phase::kFadingIn;
      return tilt;
    }
    goal = nearest > 0.0 ? nearest - kTwoPi : nearest + kTwoPi;
  } else if (directed) {
    const double diff = direction - goal;
    goal += diff - kTwoPi * std::nearbyint(diff / kTwoPi);  // the same branch as it moves
  }
  goal = std::clamp(goal, vehicle_.tilt_min_rad, vehicle_.tilt_max_rad);
  const double step = std::clamp(goal - tilt, -max_step, max_step);
  if (step == goal - tilt) phase_[g] = Phase::kFadingIn;
  return std::isfinite(step) ? tilt + step : tilt;
}

// Largest s in [0, 1] such that every group force |a_g + s b_g| stays <= its limit, where a is what is kept
// already and b the part being added; |a_g| <= f_max holds on entry. Per group the bound is the larger root
// of |b|^2 s^2 + 2 (a.b) s + |a|^2 - f_max^2 = 0.
double Allocator::largestFeasibleScale(const GroupVector& base, const GroupVector& addition) const {
  double scale = 1.0;
  for (int g = 0; g < kNumGroups; ++g) {
    const Eigen::Vector2d a = base.segment<2>(2 * g);
    const Eigen::Vector2d b = addition.segment<2>(2 * g);
    const double f_max = group_max_n_[g];
    if ((a + scale * b).squaredNorm() <= f_max * f_max) continue;
    const double bb = b.squaredNorm();
    const double ab = a.dot(b);
    const double c = std::min(0.0, a.squaredNorm() - f_max * f_max);
    const double root = (-ab + std::sqrt(std::max(0.0, ab * ab - bb * c))) / bb;
    scale = std::min(scale, std::max(0.0, root));
  }
  return scale;
}

bool Allocator::feasible(const GroupVector& u) const {
  for (int g = 0; g < kNumGroups; ++g)
    if (u.segment<2>(2 * g).squaredNorm() > group_max_n_[g] * group_max_n_[g]) return false;
  return true;
}

// One group: its tilt (held, rate limited toward its target, or swinging while it unwinds) and its rotor
// speed for u_g = (vertical, lateral) [N]; `direction` is its unweighted share (what a swinging group follows).
// Returns the (vertical, lateral) force the command produces.
Eigen::Vector2d Allocator::commandGroup(int g, const Eigen::Vector2d& u_g, const Eigen::Vector2d& direction,
                                        double max_step, AllocationResult* result) {
  const double vertical = u_g[0];
  const double lateral = u_g[1];
  const double magnitude = std::sqrt(vertical * vertical + lateral * lateral);
  double tilt = tilt_rad_[g];
  double cos_tilt = 0.0, sin_tilt = 0.0;
  bool on_target = false;
  double group_thrust = group_min_n_[g];
  if (healthy_rotors_[g] == 0) {  // both rotors failed: nothing to command, the tilt is held
    cos_tilt = std::cos(tilt);
    sin_tilt = std::sin(tilt);
  } else if (phase_[g] == Phase::kSwinging) {  // share 0: idle thrust while it swings a turn back
    tilt = swingStep(g, direction[0], direction[1], max_step);
    cos_tilt = std::cos(tilt);
    sin_tilt = std::sin(tilt);
  } else {
    if (magnitude < params_.hold_force_n) {
      ++result->held_groups;  // direction undefined near zero force: hold the tilt
    } else {
      const double target = unwrapNearest(std::atan2(lateral, vertical), tilt, phase_[g] == Phase::kFadingOut);
      const double step = std::clamp(target - tilt, -max_step, max_step);
      on_target = (step == target - tilt);
      if (!on_target) ++result->rate_limited_groups;
      if (std::isfinite(step)) tilt += step;  // the stored tilt is never poisoned
    }
    if (on_target) {  // the axis is the requested direction: no trigonometry needed
      const double inverse_magnitude = 1.0 / magnitude;
      cos_tilt = vertical * inverse_magnitude;
      sin_tilt = lateral * inverse_magnitude;
    } else {
      cos_tilt = std::cos(tilt);
      sin_tilt = std::sin(tilt);
    }
    // Only the component of the requested force along the actual axis: a lagging tilt must not push sideways.
    double along_axis = vertical * cos_tilt + lateral * sin_tilt;
    // ... but the weight comes first: swinging back, the projection alone gives v cos^2(tilt) of vertical
    // force (3 % of the weight after a saturated 342 N sideways request reverses). While the axis points up
    // enough, the group gives at least its requested vertical force, at the price of some lateral force
    // along the old axis until the tilt arrives.
    if (!on_target && vertical > 0.0 && cos_tilt > kMinCosForLift)
      along_axis = std::max(along_axis, vertical / cos_tilt);
    group_thrust = std::clamp(along_axis, group_min_n_[g], group_max_n_[g]);
  }
  tilt_rad_[g] = tilt;
  // The healthy rotors share the group's thrust equally; a failed one is commanded 0.
  const int healthy = healthy_rotors_[g];
  const double speed = healthy == 0 ? 0.0
                                    : std::clamp(std::sqrt(group_thrust / (healthy * vehicle_.thrust_coefficient_n_s2)),
                                                 vehicle_.rotor_speed_min_rad_s, vehicle_.rotor_speed_max_rad_s);
  result->command.tilt_rad[g] = tilt;
  for (int r = 0; r < kRotorsPerGroup; ++r)
    result->command.rotor_speed_rad_s[2 * g + r] = failed_[static_cast<std::size_t>(2 * g + r)] ? 0.0 : speed;
  const double thrust = healthy * vehicle_.thrust_coefficient_n_s2 * speed * speed;
  return Eigen::Vector2d(thrust * cos_tilt, thrust * sin_tilt);
}

// The group forces u for the request: one pseudo-inverse if feasible, else by priority (the weight share, then
// the torque, then the rest of the force). While a group unwinds the others carry its share: the pseudo-inverse
// weighted by the shares; `direction` is each group's force before that weighting (at share 0: what it will
// carry again), u what it carries.
void Allocator::distribute(const Request& request, AllocationResult* result, GroupForces* u,
                           GroupForces* direction) const {
  InverseMatrix shared;
  const bool sharing = unwinding_ && sharedInverse(share_, &shared);
  const InverseMatrix& inverse = sharing ? shared : A_pinv_;
  const GroupShares shares = sharing ? share_ : GroupShares::Ones();
  if (failed_.any()) {
    distributeDegraded(request, inverse, shares, result, u, direction);
    return;
  }
  const GroupVector columns = perColumn(shares);
  const GroupVector d_torque = inverse.rightCols<3>() * request.torque_B;
  *direction = d_torque + inverse.leftCols<3>() * request.force_B;
  *u = sharing ? GroupVector(columns.cwiseProduct(*direction)) : *direction;
  if (feasible(*u)) return;
  const GroupVector d_weight = inverse.leftCols<3>() * request.weight_share_B;
  const GroupVector d_rest = inverse.leftCols<3>() * request.rest_B;
  const GroupVector u_weight = columns.cwiseProduct(d_weight);
  const GroupVector u_torque = columns.cwiseProduct(d_torque);
  const GroupVector u_rest = columns.cwiseProduct(d_rest);
  result->weight_scale = largestFeasibleScale(GroupVector::Zero(), u_weight);
  const GroupVector kept_weight = result->weight_scale * u_weight;
  result->torque_scale = largestFeasibleScale(kept_weight, u_torque);
  const GroupVector kept_torque = kept_weight + result->torque_scale * u_torque;
  result->force_scale = largestFeasibleScale(kept_torque, u_rest);
  *u = kept_torque + result->force_scale * u_rest;
  *direction = result->weight_scale * d_weight + result->torque_scale * d_torque + result->force_scale * d_rest;
}

// ---- with a failed rotor ----

// The group forces for w: `inverse`'s share-weighted solution, then every degraded group (one rotor left) beyond
// its limit is held at it, direction kept, and the groups not held take the rest of w, minimum norm among them
// (the redistributed pseudo-inverse). At most one pass per group. If the groups not held cannot span the wrench
// at all, the held groups keep their limit and the wrench falls short (the caller's feasibility check and
// desaturation decide). `held` counts the groups held.
Allocator::GroupForces Allocator::redistribute(const Wrench& w, const InverseMatrix& inverse, const GroupShares& shares,
                                               int* held) const {
  GroupVector u = perColumn(shares).cwiseProduct(inverse * w);
  GroupShares free = shares;
  int num_held = 0, last_held = -1;
  const bool all_tracking = !unwinding_ && shares == GroupShares::Ones();
  for (int pass = 0; pass < kNumGroups; ++pass) {
    bool more = false;
    for (int g = 0; g < kNumGroups; ++g) {
      if (healthy_rotors_[g] != 1 || free[g] == 0.0) continue;
      const double magnitude = u.segment<2>(2 * g).norm();
      if (!(magnitude > group_max_n_[g])) continue;
      u.segment<2>(2 * g) *= group_max_n_[g] / magnitude;
      free[g] = 0.0;
      ++num_held;
      last_held = g;
      more = true;
    }
    if (!more) break;
    Wrench rest = w;
    for (int g = 0; g < kNumGroups; ++g)
      if (free[g] == 0.0) rest -= A_.middleCols<2>(2 * g) * u.segment<2>(2 * g);
    InverseMatrix computed;
    const InverseMatrix* others = nullptr;
    if (num_held == 1 && all_tracking && has_without_group_inverse_[last_held]) {
      others = &without_group_inverse_[last_held];  // the common case, inverted at the declaration
    } else if (sharedInverse(free, &computed)) {
      others = &computed;
    }
    if (others == nullptr) break;
    const GroupVector u_others = others->operator*(rest);
    for (int g = 0; g < kNumGroups; ++g)
      if (free[g] != 0.0) u.segment<2>(2 * g) = free[g] * u_others.segment<2>(2 * g);
  }
  if (held != nullptr) *held = num_held;
  return u;
}

// Largest s in [0, 1] with redistribute(base + s addition) feasible; redistribute(base) is. Bisection to 2^-17.
double Allocator::largestRedistributedScale(const Wrench& base, const Wrench& addition, const InverseMatrix& inverse,
                                            const GroupShares& shares) const {
  if (feasible(redistribute(base + addition, inverse, shares))) return 1.0;
  double feasible_scale = 0.0, infeasible_scale = 1.0;
  for (int i = 0; i < 17; ++i) {
    const double s = 0.5 * (feasible_scale + infeasible_scale);
    (feasible(redistribute(base + s * addition, inverse, shares)) ? feasible_scale : infeasible_scale) = s;
  }
  return feasible_scale;
}

// distribute() with a failed rotor: the redistributed solution if it is feasible, else the same priority as the
// healthy allocator (weight share, torque, rest), each part's scale the largest that keeps every group within
// its limit on top of the parts before it.
void Allocator::distributeDegraded(const Request& request, const InverseMatrix& inverse, const GroupShares& shares,
                                   AllocationResult* result, GroupForces* u, GroupForces* direction) const {
  Wrench full;
  full << request.force_B, request.torque_B;
  *direction = inverse * full;
  *u = redistribute(full, inverse, shares, &result->redistributed_groups);
  if (feasible(*u)) return;
  Wrench weight = Wrench::Zero(), torque = Wrench::Zero(), rest = Wrench::Zero();
  weight.head<3>() = request.weight_share_B;
  torque.tail<3>() = request.torque_B;
  rest.head<3>() = request.rest_B;
  result->weight_scale = largestRedistributedScale(Wrench::Zero(), weight, inverse, shares);
  Wrench kept = result->weight_scale * weight;
  result->torque_scale = largestRedistributedScale(kept, torque, inverse, shares);
  kept += result->torque_scale * torque;
  result->force_scale = largestRedistributedScale(kept, rest, inverse, shares);
  kept += result->force_scale * rest;
  *u = redistribute(kept, inverse, shares, &result->redistributed_groups);
  *direction = inverse * kept;
}

AllocationResult Allocator::allocate(const Wrench& request_B, double dt_request_s, const Vector3& up_request_B) {
  // A tilt never moves further in one call than its servo can in max_dt_s: a non-finite dt counts as nominal_dt_s,
  // and any dt is held to [0, max_dt_s] (fuzz_allocator: a NaN or 1e308 dt lifted the rate limit).
  const double dt_s =
      std::isfinite(dt_request_s) ? std::clamp(dt_request_s, 0.0, params_.max_dt_s) : params_.nominal_dt_s;
  AllocationResult result;
  result.requested_B = request_B;
  const double up_norm = up_request_B.allFinite() ? up_request_B.norm() : 0.0;
  const Vector3 up_B = up_norm > 0.5 ? Vector3(up_request_B / up_norm) : Vector3::UnitZ();
  // The weight share of the requested force (its component along world up, at most m g) and the rest; the
  // envelope applies to the rest and to the torque, so scaling back an absurd request keeps the weight.
  Vector3 force_B = request_B.head<3>();
  Vector3 torque_B = request_B.tail<3>();
  if (!request_B.allFinite()) {  // nothing to act on: zero (request_limited)
    force_B.setZero();
    torque_B.setZero();
    result.envelope_force_scale = result.envelope_torque_scale = 0.0;
  }
  const double largest = force_B.cwiseAbs().maxCoeff();
  const double along_up = largest > 0.0 ? largest * (force_B / largest).dot(up_B) : 0.0;  // may be +-inf
  const Vector3 weight_share_B = std::clamp(along_up, 0.0, weight_n_) * up_B;
  Vector3 rest_B = force_B - weight_share_B;
  if (request_B.allFinite()) {
    result.envelope_force_scale = scaleBack(rest_B, force_limit_n_ - weight_share_B.norm());
    result.envelope_torque_scale = scaleBack(torque_B, torque_limit_nm_);
  }
  result.request_limited = result.envelope_force_scale < 1.0 || result.envelope_torque_scale < 1.0;
  const Vector3 request_force_B = result.request_limited ? Vector3(weight_share_B + rest_B) : force_B;
  if (params_.rate_limit) {
    advanceUnwinds(dt_s);
    startUnwinds(request_force_B, torque_B);
  }
  GroupVector u, direction;
  distribute(Request{request_force_B, torque_B, weight_share_B, rest_B}, &result, &u, &direction);

  const double max_step = params_.rate_limit ? vehicle_.tilt_rate_max_rad_s * dt_s : kTwoPi * 4.0;
  GroupVector u_achieved;
  for (int g = 0; g < kNumGroups; ++g) {
    if (phase_[g] != Phase::kTracking) ++result.unwinding_groups;
    u_achieved.segment<2>(2 * g) = commandGroup(g, u.segment<2>(2 * g), direction.segment<2>(2 * g), max_step, &result);
  }
  // Both rotors of a group get the same speed and counter-rotate (validated), so their drag torques cancel and
  // the forward model of the command reduces to the allocation matrix (ForwardModel gives the same; tested); a
  // group with one rotor left has that rotor's drag in its columns of A.
  result.achieved_B = A_ * u_achieved;
  return result;
}

}  // namespace omav_inspection
