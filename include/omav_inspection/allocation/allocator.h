// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <array>
#include <bitset>

#include "omav_inspection/allocation/forward_model.h"
#include "omav_inspection/common/types.h"
#include "omav_inspection/common/vehicle_model.h"

namespace YAML {
class Node;
}

namespace omav_inspection {

using AllocationMatrix = Eigen::Matrix<double, 6, 2 * kNumGroups>;

// Outcome of one allocation.
struct AllocationResult {
  ActuatorState command;                // what goes to the actuators
  Wrench requested_B = Wrench::Zero();  // the wrench asked for
  Wrench achieved_B = Wrench::Zero();   // forwardWrench(command): what the command produces at rest
  // Desaturation keeps, in this order: the weight share of the force (its component along up_B, at most m g),
  // the torque, the rest of the force. Each scale is the fraction kept of its part of the request after the
  // envelope (below).
  double weight_scale = 1.0;           // < 1 only if the weight alone is beyond the actuators
  double torque_scale = 1.0;           // < 1 only if the torque does not fit on top of the weight share
  double force_scale = 1.0;            // of the rest of the force (the request minus the weight share)
  int rate_limited_groups = 0;         // groups whose tilt was clipped by the rate limit
  int held_groups = 0;                 // groups whose tilt was held (force near zero)
  int unwinding_groups = 0;            // groups handing their share to the others to unwind a turn (below)
  int redistributed_groups = 0;        // groups with a failed rotor held at their limit, the others taking the rest
  bool request_limited = false;        // the request was beyond what the actuators can produce at all (scaled back
                                       // to it, direction kept) or not finite (treated as zero)
  double envelope_force_scale = 1.0;   // the fraction of the requested force beyond the weight share (of the
  double envelope_torque_scale = 1.0;  // requested torque) the envelope kept
  bool saturated() const { return weight_scale < 1.0 || force_scale < 1.0 || torque_scale < 1.0; }
};

// Tilt-rotor allocation after Bodie 2018 / Kamel 2018: each group's force split into its vertical
// (along z_b) and lateral (along e_t,g) components makes the map to the body wrench a constant 6x12 matrix A,
// pseudo-inverted once (minimum sum of squared group forces). Per group, tilt = atan2(lateral, vertical) and
// the magnitude gives the two (equal) rotor speeds. Beyond the textbook version:
//  - group thrust and rotor speed limits always hold; an infeasible wrench is desaturated by priority: first
//    the share of the force that holds the weight (the requested force's component along world up, at most
//    m g), then the torque (attitude), then the rest of the force, each scaled by the largest feasible
//    factor (closed form per group) on top of the parts before it. A huge lift request gives full thrust; a
//    torque beyond reach or a reference far away never takes the lift below the weight;
//  - each tilt is unwrapped to the equivalent angle nearest the current tilt inside the travel limits,
//    rate limited to tilt_rate_max * dt, and held where the group's force is below hold_force_n;
//  - a group wound beyond unwind_start_rad (a steady roll winds four groups one turn per turn of roll) unwinds
//    a turn early, one group at a time, when the other groups can take over its share without saturating:
//    its share fades out over unwind_fade_s (the pseudo-inverse weighted by the shares moves it to the others),
//    it swings a turn back to the other branch (target -+ 2 pi) at idle thrust, and its share fades back in.
//    Near the travel limit it starts whatever the others can carry (the priority desaturation decides) and
//    waits at the limit meanwhile; only if the others cannot span the wrench at all does it swing the turn
//    while carrying its share, as it always did (that cost ~2 s of thrust pointing anywhere, four groups at
//    once). A target (nearly) opposite the tilt, a group's force reversing through zero, is taken toward zero;
//  - a group whose tilt lags its target produces the projection of its force on its actual axis, but at
//    least its requested vertical force while its axis is within 78 deg of z_b (the weight comes first);
//  - rotors declared failed (setFailedRotors: ESC telemetry, the operator, an experiment) are commanded to 0 and
//    their group is carried by its partner alone: half the thrust (k_f w_max^2), and the partner's drag torque
//    -s k_d/k_f f d_g is no longer cancelled, so that group's two columns of A gain it (still constant: the drag
//    is along the group's force). A is re-inverted once per declaration. A degraded group asked for more than its
//    partner can give is held at that limit, direction kept, and the other groups take the rest of the wrench
//    (their minimum-norm share of it: the redistributed pseudo-inverse); only what they cannot take either is
//    desaturated, by the same priority (weight share, torque, rest), each part's scale found by bisection to
//    1e-5 (the redistribution is not linear, so the closed form does not apply).
class Allocator {
 public:
  struct Params {
    double hold_force_n = 0.3;  // [N] below this group force magnitude the tilt direction is undefined: hold it
    bool rate_limit = true;     // false: tilts jump to the solution (tests, static analysis)
    // The time step the caller derives from the command stamps: nominal_dt_s for the first command (and
    // after a restart), gaps longer than max_dt_s count as max_dt_s (a tilt rate limit over a long silence
    // would otherwise allow a jump).
    double nominal_dt_s = 0.004;  // [s] one 250 Hz control sample
    double max_dt_s = 0.1;        // [s]
    // Tilt unwind (with rate_limit only; see the class comment). unwind_start_rad > pi: the other branch
    // (|tilt| - 2 pi) is then nearer zero than the start, so an unwind never starts another.
    double unwind_start_rad = 3.9269908169872414;  // [rad] 225 deg
    double unwind_fade_s = 0.1;  // [s] share handed over (and back) linearly; the others' tilts follow at 3 rad/s
    // Throws std::invalid_argument naming the field and value.
    void validate() const;
  };

  Allocator(const VehicleModel& vehicle, const Params& params);

  // One allocation for `wrench_B` (base_link, at O_b). dt_s is the time since the previous call, used by the
  // tilt rate limit (ignored when rate_limit is false); held to [0, max_dt_s], a non-finite one is nominal_dt_s. up_B
  // is world z (against gravity) in base_link, from the attitude; a non-finite or zero one counts as z_b (level).
  // Updates the internal tilt state. No allocation. Any input gives finite commands within the actuator limits: a
  // request beyond what the actuators can produce at all (6 f_max of force with the weight share, 6 f_max arm_length of
  // torque) is scaled back to it first, a non-finite one is zero (request_limited), and no non-finite tilt is stored.
  AllocationResult allocate(const Wrench& wrench_B, double dt_s, const Vector3& up_B = Vector3::UnitZ());

  // Sets the current tilts (e.g. from the actuator feedback or a restart). The failed rotors stay declared.
  void reset(const TiltAngles& tilt_rad = TiltAngles::Zero());

  // Declares rotors failed (bit 2 g + r) or healthy again; the next allocate() uses them. Throws
  // std::invalid_argument, changing nothing, if the remaining rotors cannot span the body wrench (e.g. two whole
  // groups lost). Not for the 250 Hz path: it re-inverts A.
  using RotorSet = std::bitset<kNumRotors>;
  void setFailedRotors(const RotorSet& failed);
  const RotorSet& failedRotors() const { return failed_; }
  double groupThrustMax_n(int g) const { return group_max_n_[g]; }  // [N] with its healthy rotors
  double groupThrustMin_n(int g) const { return group_min_n_[g]; }  // [N] their idle

  const AllocationMatrix& matrix() const { return A_; }
  const TiltAngles& tilt() const { return tilt_rad_; }
  const VehicleModel& vehicle() const { return vehicle_; }

 private:
  double largestFeasibleScale(const Eigen::Matrix<double, 2 * kNumGroups, 1>& base,
                              const Eigen::Matrix<double, 2 * kNumGroups, 1>& addition) const;
  bool feasible(const Eigen::Matrix<double, 2 * kNumGroups, 1>& u) const;
  double unwrapNearest(double target, double current, bool wait_at_limit = false) const;
  static double scaleBack(Vector3& v, double limit);

  // Tilt unwind (see the class comment). Per group: its phase and the fraction of its share it carries.
  enum class Phase { kTracking, kFadingOut, kSwinging, kFadingIn };
  using GroupShares = Eigen::Matrix<double, kNumGroups, 1>;
  using InverseMatrix = Eigen::Matrix<double, 2 * kNumGroups, 6>;
  void advanceUnwinds(double dt_s);
  void startUnwinds(const Vector3& force_B, const Vector3& torque_B);
  // A^T (A S A^T)^-1, S = each group's two columns weighted by its share: u = S A^T (A S A^T)^-1 w gives A u = w
  // with no force from a group at share 0 (A^T (...)^-1 w still gives its direction). False if A S A^T is
  // singular (too few groups carry).
  bool sharedInverse(const GroupShares& shares, InverseMatrix* inverse) const;
  // Each group's share on both of its columns: [s_0, s_0, s_1, s_1, ...].
  static Eigen::Matrix<double, 2 * kNumGroups, 1> perColumn(const GroupShares& shares);
  bool canUnwindFrom(double tilt) const;
  double swingStep(int g, double vertical, double lateral, double max_step);
  struct Request {  // after the envelope
    Vector3 force_B, torque_B, weight_share_B, rest_B;
  };
  using GroupForces = Eigen::Matrix<double, 2 * kNumGroups, 1>;  // [vertical_0, lateral_0, vertical_1, ...] [N]
  void distribute(const Request& request, AllocationResult* result, GroupForces* u, GroupForces* direction) const;
  Eigen::Vector2d commandGroup(int g, const Eigen::Vector2d& u_g, const Eigen::Vector2d& direction, double max_step,
                               AllocationResult* result);
  // With a failed rotor (see the class comment).
  static AllocationMatrix buildMatrix(const VehicleModel& vehicle, const RotorSet& failed);
  void distributeDegraded(const Request& request, const InverseMatrix& inverse, const GroupShares& shares,
                          AllocationResult* result, GroupForces* u, GroupForces* direction) const;
  GroupForces redistribute(const Wrench& w, const InverseMatrix& inverse, const GroupShares& shares,
                           int* held = nullptr) const;
  double largestRedistributedScale(const Wrench& base, const Wrench& addition, const InverseMatrix& inverse,
                                   const GroupShares& shares) const;

  VehicleModel vehicle_;
  Params params_;
  ForwardModel forward_;
  AllocationMatrix A_;
  InverseMatrix A_pinv_;
  TiltAngles tilt_rad_ = TiltAngles::Zero();
  std::array<Phase, kNumGroups> phase_;
  GroupShares share_ = GroupShares::Ones();          // 1: the group carries its share of the pseudo-inverse
  TiltAngles unwind_goal_rad_ = TiltAngles::Zero();  // [rad] where a swinging group goes (the other branch)
  bool unwinding_ = false;                           // some group is not tracking
  double f_max_ = 0.0;                               // [N] per healthy group
  double f_min_ = 0.0;                               // [N] per healthy group (idle)
  RotorSet failed_;                                  // declared failed: commanded 0
  std::array<int, kNumGroups> healthy_rotors_;       // per group: 2, 1 (degraded) or 0
  std::array<double, kNumGroups> group_max_n_;       // [N] per group, with its healthy rotors
  std::array<double, kNumGroups> group_min_n_;       // [N] per group, idle of its healthy rotors
  // The inverse without degraded group g (it held at its limit, no unwind under way), per group; valid where
  // has_without_group_inverse_[g] (healthy_rotors_[g] == 1 and the other groups span the wrench).
  std::array<InverseMatrix, kNumGroups> without_group_inverse_;
  std::array<bool, kNumGroups> has_without_group_inverse_{};
  double weight_n_ = 0.0;         // [N] m g
  double force_limit_n_ = 0.0;    // [N] 6 f_max: no actuator state gives more force
  double torque_limit_nm_ = 0.0;  // [N m] 6 f_max arm_length: no actuator state gives more torque about O_b
};

// Reads Allocator::Params from the `allocator` section of a controller config (config/controller.yaml):
//   allocator:
//     hold_force_n: 0.3    # [N]
//     nominal_dt_s: 0.004  # [s]
//     max_dt_s: 0.1        # [s]
// (rate_limit is always on when loaded; unwind_start_rad and unwind_fade_s keep their defaults). Every missing or
// malformed key is reported in one std::invalid_argument naming `source`; the result is validated.
Allocator::Params allocatorParamsFromYaml(const YAML::Node& root, const std::string& source = "");

}  // namespace omav_inspection
