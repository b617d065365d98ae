// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/allocation/allocator.h"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "omav_inspection/common/refusals.h"
#include "omav_inspection/common/yaml_reader.h"

namespace omav_inspection {
namespace {

constexpr double kTwoPi = 6.283185307179586;
constexpr double kMinCosForLift = 0.2;  // [-] a lagging group tilted beyond 78 deg is not asked for lift

using GroupVector = Eigen::Matrix<double, 2 * kNumGroups, 1>;  // [vertical_0, lateral_0, vertical_1, ...] [N]

}  // namespace

void Allocator::Params::validate() const {
  Refusals r("allocator");
  r.nonNegative("hold_force_n", hold_force_n);
  r.positive("max_dt_s", max_dt_s);
  if (!(nominal_dt_s > 0.0 && nominal_dt_s <= max_dt_s))
    r.refuse("nominal_dt_s", nominal_dt_s, "must be in (0, max_dt_s]");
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
  // Each group's force = vertical * z_b + lateral * e_t,g, applied at p_g; with the two rotors of a group at
  // equal speed their drag torques cancel, so the map [vertical; lateral] -> wrench is constant.
  for (int g = 0; g < kNumGroups; ++g) {
    const Vector3 p = vehicle_.groupPosition_B(g);
    const Vector3 vertical = Vector3::UnitZ();
    const Vector3 lateral = vehicle_.groupTangential_B(g);
    A_.block<3, 1>(0, 2 * g) = vertical;
    A_.block<3, 1>(3, 2 * g) = p.cross(vertical);
    A_.block<3, 1>(0, 2 * g + 1) = lateral;
    A_.block<3, 1>(3, 2 * g + 1) = p.cross(lateral);
  }
  // Minimum-norm right inverse (minimum sum of squared group forces), computed once.
  const Matrix6 AAt = A_ * A_.transpose();
  Eigen::FullPivLU<Matrix6> lu(AAt);
  if (!lu.isInvertible()) throw std::invalid_argument("allocator: the allocation matrix is rank deficient");
  A_pinv_ = A_.transpose() * lu.inverse();
  f_max_ = vehicle_.groupThrustMax_n();
  f_min_ = vehicle_.groupThrustMin_n();
  weight_n_ = vehicle_.mass_kg * vehicle_.gravity_m_s2;
  force_limit_n_ = kNumGroups * f_max_;                            // every group at f_max, all aligned
  torque_limit_nm_ = kNumGroups * f_max_ * vehicle_.arm_length_m;  // every group at f_max, all tangential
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
}

double Allocator::unwrapNearest(double target, double current) const {
  const double diff = target - current;
  double candidate = target;
  if (std::abs(diff) > 0.5 * kTwoPi) candidate = current + (diff - kTwoPi * std::nearbyint(diff / kTwoPi));
  if (candidate > vehicle_.tilt_max_rad) candidate -= kTwoPi;
  if (candidate < vehicle_.tilt_min_rad) candidate += kTwoPi;
  return candidate;
}

// Largest s in [0, 1] such that every group force |a_g + s b_g| stays <= f_max, where a is what is kept
// already and b the part being added; |a_g| <= f_max holds on entry. Per group the bound is the larger root
// of |b|^2 s^2 + 2 (a.b) s + |a|^2 - f_max^2 = 0.
double Allocator::largestFeasibleScale(const GroupVector& base, const GroupVector& addition) const {
  double scale = 1.0;
  for (int g = 0; g < kNumGroups; ++g) {
    const Eigen::Vector2d a = base.segment<2>(2 * g);
    const Eigen::Vector2d b = addition.segment<2>(2 * g);
    if ((a + scale * b).squaredNorm() <= f_max_ * f_max_) continue;
    const double bb = b.squaredNorm();
    const double ab = a.dot(b);
    const double c = std::min(0.0, a.squaredNorm() - f_max_ * f_max_);
    const double root = (-ab + std::sqrt(std::max(0.0, ab * ab - bb * c))) / bb;
    scale = std::min(scale, std::max(0.0, root));
  }
  return scale;
}

bool Allocator::feasible(const GroupVector& u) const {
  for (int g = 0; g < kNumGroups; ++g)
    if (u.segment<2>(2 * g).squaredNorm() > f_max_ * f_max_) return false;
  return true;
}

AllocationResult Allocator::allocate(const Wrench& request_B, double dt_s, const Vector3& up_request_B) {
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
  const GroupVector u_torque = A_pinv_.rightCols<3>() * torque_B;
  GroupVector u =
      u_torque + A_pinv_.leftCols<3>() * (result.request_limited ? Vector3(weight_share_B + rest_B) : force_B);
  if (!feasible(u)) {
    // Desaturation by priority: the weight share, then the torque, then the rest of the force.
    const GroupVector u_weight = A_pinv_.leftCols<3>() * weight_share_B;
    const GroupVector u_rest = A_pinv_.leftCols<3>() * rest_B;
    result.weight_scale = largestFeasibleScale(GroupVector::Zero(), u_weight);
    const GroupVector kept_weight = result.weight_scale * u_weight;
    result.torque_scale = largestFeasibleScale(kept_weight, u_torque);
    const GroupVector kept_torque = kept_weight + result.torque_scale * u_torque;
    result.force_scale = largestFeasibleScale(kept_torque, u_rest);
    u = kept_torque + result.force_scale * u_rest;
  }

  const double max_step =
      (params_.rate_limit && std::isfinite(dt_s)) ? vehicle_.tilt_rate_max_rad_s * std::max(0.0, dt_s) : kTwoPi * 4.0;
  const double speed_per_thrust = 1.0 / (kRotorsPerGroup * vehicle_.thrust_coefficient_n_s2);
  GroupVector u_achieved;
  for (int g = 0; g < kNumGroups; ++g) {
    const double vertical = u[2 * g];
    const double lateral = u[2 * g + 1];
    const double magnitude = std::sqrt(vertical * vertical + lateral * lateral);
    double tilt = tilt_rad_[g];
    double cos_tilt = 0.0, sin_tilt = 0.0;
    bool on_target = false;
    if (magnitude < params_.hold_force_n) {
      ++result.held_groups;  // direction undefined near zero force: hold the tilt
    } else {
      const double target = unwrapNearest(std::atan2(lateral, vertical), tilt);
      const double step = std::clamp(target - tilt, -max_step, max_step);
      on_target = (step == target - tilt);
      if (!on_target) ++result.rate_limited_groups;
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
    tilt_rad_[g] = tilt;
    // Only the component of the requested force along the actual axis: a lagging tilt must not push sideways.
    double along_axis = vertical * cos_tilt + lateral * sin_tilt;
    // ... but the weight comes first: swinging back, the projection alone gives v cos^2(tilt) of vertical
    // force (3 % of the weight after a saturated 342 N sideways request reverses). While the axis points up
    // enough, the group gives at least its requested vertical force, at the price of some lateral force
    // along the old axis until the tilt arrives.
    if (!on_target && vertical > 0.0 && cos_tilt > kMinCosForLift)
      along_axis = std::max(along_axis, vertical / cos_tilt);
    const double group_thrust = std::clamp(along_axis, f_min_, f_max_);
    const double speed = std::clamp(std::sqrt(group_thrust * speed_per_thrust), vehicle_.rotor_speed_min_rad_s,
                                    vehicle_.rotor_speed_max_rad_s);
    result.command.tilt_rad[g] = tilt;
    result.command.rotor_speed_rad_s[2 * g] = speed;
    result.command.rotor_speed_rad_s[2 * g + 1] = speed;
    const double thrust = kRotorsPerGroup * vehicle_.thrust_coefficient_n_s2 * speed * speed;
    u_achieved[2 * g] = thrust * cos_tilt;
    u_achieved[2 * g + 1] = thrust * sin_tilt;
  }
  // Both rotors of a group get the same speed and counter-rotate (validated), so their drag torques cancel and
  // the forward model of the command reduces to the allocation matrix (ForwardModel gives the same; tested).
  result.achieved_B = A_ * u_achieved;
  return result;
}

}  // namespace omav_inspection
