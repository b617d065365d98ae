// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/planning/trajectory.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace omav_inspection {
namespace {

constexpr double kUnitTolerance = 1e-6;  // |1 - |q|| accepted as a unit quaternion
constexpr double kSmallAngle = 1e-6;     // [rad] below: series expansions of exp and the Jacobians

using Coefficients = Eigen::Matrix<double, 3, 6>;

// The quintic sum_i c_i s^i, s in [0, 1], with f(0) = f0, f'(0) = df0, f''(0) = ddf0, f(1) = f1, f'(1) = df1,
// f''(1) = ddf1 (derivatives in s): the quintic Hermite.
Coefficients quinticHermite(const Vector3& f0, const Vector3& df0, const Vector3& ddf0, const Vector3& f1,
                            const Vector3& df1, const Vector3& ddf1) {
  Coefficients c;
  c.col(0) = f0;
  c.col(1) = df0;
  c.col(2) = 0.5 * ddf0;
  // What c3 s^3 + c4 s^4 + c5 s^5 must add at s = 1 in value, first and second derivative.
  const Vector3 P = f1 - f0 - df0 - 0.5 * ddf0;
  const Vector3 V = df1 - df0 - ddf0;
  const Vector3 A = ddf1 - ddf0;
  c.col(3) = 10.0 * P - 4.0 * V + 0.5 * A;
  c.col(4) = -15.0 * P + 7.0 * V - A;
  c.col(5) = 6.0 * P - 3.0 * V + 0.5 * A;
  return c;
}

// f(s), f'(s), f''(s) of sum_i c_i s^i (Horner).
void evaluate(const Coefficients& c, double s, Vector3* f, Vector3* df, Vector3* ddf) {
  *f = c.col(5);
  *df = 5.0 * c.col(5);
  *ddf = 20.0 * c.col(5);
  for (int i = 4; i >= 0; --i) *f = *f * s + c.col(i);
  for (int i = 4; i >= 1; --i) *df = *df * s + i * c.col(i);
  for (int i = 4; i >= 2; --i) *ddf = *ddf * s + i * (i - 1) * c.col(i);
}

Quaternion expQuaternion(const Vector3& phi) {
  const double angle = phi.norm();
  if (angle < kSmallAngle) return Quaternion(1.0, 0.5 * phi.x(), 0.5 * phi.y(), 0.5 * phi.z()).normalized();
  return Quaternion(Eigen::AngleAxisd(angle, phi / angle));
}

// Right Jacobian of SO(3): omega_B = J_r(phi) phi_dot for R = R_0 exp(phi).
Matrix3 rightJacobian(const Vector3& phi) {
  const double angle = phi.norm();
  const Matrix3 S = skew(phi);
  if (angle < kSmallAngle) return Matrix3::Identity() - 0.5 * S + S * S / 6.0;
  const double a2 = angle * angle;
  return Matrix3::Identity() - (1.0 - std::cos(angle)) / a2 * S + (angle - std::sin(angle)) / (a2 * angle) * S * S;
}

// Its inverse, in the form that stays finite up to angle = pi (cot(angle / 2) -> 0).
Matrix3 rightJacobianInverse(const Vector3& phi) {
  const double angle = phi.norm();
  const Matrix3 S = skew(phi);
  if (angle < kSmallAngle) return Matrix3::Identity() + 0.5 * S + S * S / 12.0;
  const double a2 = angle * angle;
  return Matrix3::Identity() + 0.5 * S + (1.0 / a2 - 1.0 / (2.0 * angle * std::tan(0.5 * angle))) * S * S;
}

// (d/dt J_r(phi)) phi_dot. With J_r = I - a(angle) S + b(angle) S^2, S = [phi]x, and [phi_dot]x phi_dot = 0:
//   -(a'/angle)(phi.phi_dot) phi x phi_dot + (b'/angle)(phi.phi_dot) phi x (phi x phi_dot) + b phi_dot x (phi x
//   phi_dot).
Vector3 rightJacobianRateTimes(const Vector3& phi, const Vector3& phi_dot) {
  const double angle = phi.norm();
  const double a2 = angle * angle;
  double da, db, b;    // a'/angle, b'/angle, b
  if (angle < 1e-2) {  // series: the closed forms cancel badly here
    da = -1.0 / 12.0 + a2 / 180.0;
    db = -1.0 / 60.0 + a2 / 1260.0;
    b = 1.0 / 6.0 - a2 / 120.0;
  } else {
    const double c = std::cos(angle), s = std::sin(angle);
    da = (angle * s - 2.0 * (1.0 - c)) / (a2 * a2);
    db = ((1.0 - c) * angle - 3.0 * (angle - s)) / (a2 * a2 * angle);
    b = (angle - s) / (a2 * angle);
  }
  const double dot = phi.dot(phi_dot);
  const Vector3 cross = phi.cross(phi_dot);
  return -da * dot * cross + db * dot * phi.cross(cross) + b * phi_dot.cross(cross);
}

ControlReference atRest(const ControlReference& r) {
  ControlReference out;
  out.p_W = r.p_W;
  out.q_WB = r.q_WB;
  return out;
}

}  // namespace

std::string Trajectory::validate(const std::vector<TrajectoryKnot>& knots) {
  if (knots.empty()) return "no knots";
  std::ostringstream s;
  for (std::size_t k = 0; k < knots.size(); ++k) {
    const TrajectoryKnot& knot = knots[k];
    const ControlReference& r = knot.state;
    s << "knot " << k << ": ";
    if (!std::isfinite(knot.t_s)) {
      s << "t_s " << knot.t_s << " not finite";
      return s.str();
    }
    if (k > 0 && !(knot.t_s > knots[k - 1].t_s)) {
      s << "t_s " << knot.t_s << " not after knot " << k - 1 << "'s " << knots[k - 1].t_s;
      return s.str();
    }
    const std::pair<const char*, const Vector3*> vectors[] = {
        {"p_W", &r.p_W}, {"v_W", &r.v_W}, {"omega_W", &r.omega_W}, {"a_W", &r.a_W}, {"alpha_W", &r.alpha_W}};
    for (const auto& [name, v] : vectors) {
      if (!v->allFinite()) {
        s << name << " (" << v->transpose() << ") not finite";
        return s.str();
      }
    }
    const double norm = r.q_WB.norm();
    if (!std::isfinite(norm) || std::abs(norm - 1.0) > kUnitTolerance) {
      s << "q_WB norm " << norm << " not unit (within " << kUnitTolerance << ")";
      return s.str();
    }
    s.str("");
  }
  return "";
}

Trajectory::Trajectory(std::vector<TrajectoryKnot> knots) {
  const std::string problem = validate(knots);
  if (!problem.empty()) throw std::invalid_argument("Trajectory: " + problem);
  knots_ = std::move(knots);
  for (auto& knot : knots_) knot.state.q_WB.normalize();
  segments_.reserve(knots_.size() - 1);
  for (std::size_t k = 0; k + 1 < knots_.size(); ++k) segments_.push_back(fit(knots_[k], knots_[k + 1]));
}

Trajectory::Segment Trajectory::fit(const TrajectoryKnot& a, const TrajectoryKnot& b) {
  Segment seg;
  const double T = b.t_s - a.t_s;
  seg.duration_s = T;
  const ControlReference& ra = a.state;
  const ControlReference& rb = b.state;
  // Position: derivatives in s are T v and T^2 a.
  seg.c_p = quinticHermite(ra.p_W, T * ra.v_W, T * T * ra.a_W, rb.p_W, T * rb.v_W, T * T * rb.a_W);
  // Attitude q(s) = q_a exp(phi(s)), phi in the frame of q_a: omega_B = J_r(phi) phi_dot, omega_B_dot =
  // J_r(phi) phi_ddot + (d/dt J_r) phi_dot and alpha_W = R omega_B_dot (omega_B x omega_B = 0). At s = 0
  // (phi = 0, J_r = I, (d/dt J_r) phi_dot = 0): phi_dot = R_a^T omega_a, phi_ddot = R_a^T alpha_a; at s = 1
  // these solved for phi_dot, phi_ddot at phi_1: exact at both knots.
  const Matrix3 R_a = ra.q_WB.toRotationMatrix();
  const Matrix3 R_b = rb.q_WB.toRotationMatrix();
  const Vector3 phi_1 = rotationLog(R_a.transpose() * R_b);
  const Matrix3 J_inv_1 = rightJacobianInverse(phi_1);
  const Vector3 phi_dot_1 = J_inv_1 * (R_b.transpose() * rb.omega_W);
  const Vector3 phi_ddot_1 = J_inv_1 * (R_b.transpose() * rb.alpha_W - rightJacobianRateTimes(phi_1, phi_dot_1));
  seg.d_phi = quinticHermite(Vector3::Zero(), T * (R_a.transpose() * ra.omega_W),
                             T * T * (R_a.transpose() * ra.alpha_W), phi_1, T * phi_dot_1, T * T * phi_ddot_1);
  return seg;
}

double Trajectory::start_s() const { return knots_.empty() ? 0.0 : knots_.front().t_s; }
double Trajectory::end_s() const { return knots_.empty() ? 0.0 : knots_.back().t_s; }

ControlReference Trajectory::sample(double t_s) const {
  if (knots_.empty()) return ControlReference();
  if (knots_.size() == 1 || t_s < knots_.front().t_s) return atRest(knots_.front().state);
  if (t_s > knots_.back().t_s) return atRest(knots_.back().state);
  if (t_s == knots_.back().t_s) return knots_.back().state;
  // The segment k with t_k <= t_s < t_k+1.
  const auto after = std::upper_bound(knots_.begin(), knots_.end(), t_s,
                                      [](double t, const TrajectoryKnot& knot) { return t < knot.t_s; });
  const std::size_t k = static_cast<std::size_t>(after - knots_.begin()) - 1;
  const Segment& seg = segments_[k];
  const double T = seg.duration_s;
  const double s = (t_s - knots_[k].t_s) / T;

  ControlReference r;
  Vector3 f, df, ddf;
  evaluate(seg.c_p, s, &f, &df, &ddf);
  r.p_W = f;
  r.v_W = df / T;
  r.a_W = ddf / (T * T);

  evaluate(seg.d_phi, s, &f, &df, &ddf);
  const Quaternion q_a = knots_[k].state.q_WB;
  r.q_WB = (q_a * expQuaternion(f)).normalized();
  const Matrix3 J = rightJacobian(f);
  const Matrix3 R = r.q_WB.toRotationMatrix();
  const Vector3 phi_dot = df / T;
  r.omega_W = R * (J * phi_dot);
  r.alpha_W = R * (J * (ddf / (T * T)) + rightJacobianRateTimes(f, phi_dot));
  return r;
}

}  // namespace omav_inspection
