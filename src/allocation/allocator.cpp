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
  force_limit_n_ = kNumGroups * f_max_;                            // every group at f_max, all aligned
  torque_limit_nm_ = kNumGroups * f_max_ * vehicle_.arm_length_m;  // every group at f_max, all tangential
}

// What no combination of actuator states can exceed; a request beyond it is scaled back to it, direction
// kept, so finite but absurd numbers (1e308) cannot overflow the desaturation below. Non-finite: zero.
// kept[0], kept[1]: the fractions of the requested force and torque that remain.
Wrench Allocator::envelope(const Wrench& wrench_B, double kept[2]) const {
  kept[0] = kept[1] = 1.0;
  if (!wrench_B.allFinite()) {
    kept[0] = kept[1] = 0.0;
    return Wrench::Zero();
  }
  Wrench w = wrench_B;
  for (int block = 0; block < 2; ++block) {
    const double limit = block == 0 ? force_limit_n_ : torque_limit_nm_;
    const Vector3 v = w.segment<3>(3 * block);
    const double largest = v.cwiseAbs().maxCoeff();  // divide first: the norm of 1e308 components overflows
    if (largest == 0.0) continue;
    const double norm = (v / largest).norm();  // |v| / largest
    if (largest * norm > limit) {
      kept[block] = (limit / largest) / norm;
      w.segment<3>(3 * block) = (v / largest) * (limit / norm);
    }
  }
  return w;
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

// Largest s in [0, 1] such that every group force |a_g + s b_g| stays <= f_max, where a = torque part and
// b = force part of the solution; |a_g| <= f_max holds on entry. Per group the bound is the larger root of
// |b|^2 s^2 + 2 (a.b) s + |a|^2 - f_max^2 = 0.
double Allocator::desaturateForce(const GroupVector& u_torque, const GroupVector& u_force) const {
  double scale = 1.0;
  for (int g = 0; g < kNumGroups; ++g) {
    const Eigen::Vector2d a = u_torque.segment<2>(2 * g);
    const Eigen::Vector2d b = u_force.segment<2>(2 * g);
    if ((a + scale * b).squaredNorm() <= f_max_ * f_max_) continue;
    const double bb = b.squaredNorm();
    const double ab = a.dot(b);
    const double c = a.squaredNorm() - f_max_ * f_max_;  // <= 0
    const double root = (-ab + std::sqrt(std::max(0.0, ab * ab - bb * c))) / bb;
    scale = std::min(scale, std::max(0.0, root));
  }
  return scale;
}

AllocationResult Allocator::allocate(const Wrench& request_B, double dt_s) {
  AllocationResult result;
  result.requested_B = request_B;
  double kept[2];
  const Wrench wrench_B = envelope(request_B, kept);
  result.request_limited = kept[0] < 1.0 || kept[1] < 1.0;
  GroupVector u_torque = A_pinv_.rightCols<3>() * wrench_B.tail<3>();
  const GroupVector u_force = A_pinv_.leftCols<3>() * wrench_B.head<3>();

  // Desaturation: keep the torque (attitude), scale the force; scale the torque only if alone infeasible.
  double torque_group_max_sq = 0.0;
  for (int g = 0; g < kNumGroups; ++g)
    torque_group_max_sq = std::max(torque_group_max_sq, u_torque.segment<2>(2 * g).squaredNorm());
  if (torque_group_max_sq > f_max_ * f_max_) {
    result.torque_scale = f_max_ / std::sqrt(torque_group_max_sq);
    result.force_scale = 0.0;
    u_torque *= result.torque_scale;
  } else {
    result.force_scale = desaturateForce(u_torque, u_force);
  }
  const GroupVector u = u_torque + result.force_scale * u_force;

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
    const double along_axis = vertical * cos_tilt + lateral * sin_tilt;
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
  result.force_scale *= kept[0];  // as fractions of the request, not of its enveloped copy
  result.torque_scale *= kept[1];
  return result;
}

}  // namespace omav_inspection
