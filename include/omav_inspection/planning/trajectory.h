// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>
#include <vector>

#include "omav_inspection/common/types.h"
#include "omav_inspection/control/impedance_controller.h"

namespace omav_inspection {

// One knot of a time-parameterised reference: the full ControlReference at an absolute time t_s (the
// odometry clock, sim time in simulation).
struct TrajectoryKnot {
  double t_s = 0.0;  // [s]
  ControlReference state;
};

// A time-parameterised reference trajectory, as command/trajectory carries it (MultiDOFJointTrajectory: the
// header stamp plus each point's time_from_start is t_s). Sampled by the controller at each odometry stamp.
//  - Between two knots the position is the quintic Hermite that matches p, v and a at both knots (C2 at every
//    knot); the attitude is q_k exp(phi(tau)) with phi a quintic in the rotation vector of q_k^-1 q_k+1 matching
//    the knots' angular velocity and acceleration at the ends (q, omega and alpha exact at the knots, through
//    the right Jacobian of SO(3) and its rate; C2 at every knot). A segment turns by at most pi: the rotation
//    vector is the shorter way, so knots must be close enough that the intended rotation is that one.
//  - Before the first knot: the first knot's pose at rest. After the last knot: its pose at rest (v, omega,
//    a, alpha zero): a trajectory that ends is held, never extrapolated.
//  - A one-knot trajectory is a set point: that pose at rest at every t.
// validate() refuses an empty list, knots whose times are not finite and strictly increasing, non-finite values
// or a quaternion that is not unit (within 1e-6), naming the knot and the field. sample() does not allocate.
class Trajectory {
 public:
  Trajectory() = default;
  explicit Trajectory(std::vector<TrajectoryKnot> knots);  // throws std::invalid_argument (see validate)

  // Empty string when valid, else the first problem ("knot 3: t_s 1.2 not after knot 2's 1.2").
  static std::string validate(const std::vector<TrajectoryKnot>& knots);

  ControlReference sample(double t_s) const;

  bool empty() const { return knots_.empty(); }
  double start_s() const;  // [s] the first knot's time (0 when empty)
  double end_s() const;    // [s] the last knot's time (0 when empty)
  const std::vector<TrajectoryKnot>& knots() const { return knots_; }

 private:
  // Segment k (knots k, k+1) in the normalised time s = (t - t_k) / T_k in [0, 1]: p(s) = sum_i c_i s^i in world,
  // phi(s) = sum_i d_i s^i the rotation vector in the frame of q_k (both matching the knots' derivatives).
  struct Segment {
    double duration_s = 0.0;  // [s] T_k
    Eigen::Matrix<double, 3, 6> c_p = Eigen::Matrix<double, 3, 6>::Zero();
    Eigen::Matrix<double, 3, 6> d_phi = Eigen::Matrix<double, 3, 6>::Zero();
  };
  static Segment fit(const TrajectoryKnot& a, const TrajectoryKnot& b);

  std::vector<TrajectoryKnot> knots_;
  std::vector<Segment> segments_;  // knots_.size() - 1 of them
};

}  // namespace omav_inspection
