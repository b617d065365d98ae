// SPDX-License-Identifier: BSD-3-Clause
// Trajectory against curves whose answers are known in closed form: a quintic polynomial (reproduced exactly),
// a circle (within the Hermite error bound computed by hand), a constant-rate rotation; continuity at knots by
// left/right limits, derivatives against finite differences of the sampled values, holds and refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "omav_inspection/planning/trajectory.h"
#include "test_helpers.h"

namespace omav_inspection {
namespace {

using test::near;

// p(t) = sum_i c_i t^i per axis, degree 5, and its derivatives.
struct Quintic {
  Eigen::Matrix<double, 3, 6> c;
  Vector3 p(double t) const {
    return c * (Vector6() << 1, t, t * t, std::pow(t, 3), std::pow(t, 4), std::pow(t, 5)).finished();
  }
  Vector3 v(double t) const {
    return c * (Vector6() << 0, 1, 2 * t, 3 * t * t, 4 * std::pow(t, 3), 5 * std::pow(t, 4)).finished();
  }
  Vector3 a(double t) const { return c * (Vector6() << 0, 0, 2, 6 * t, 12 * t * t, 20 * std::pow(t, 3)).finished(); }
};

TrajectoryKnot knotAt(double t, const Vector3& p, const Vector3& v, const Vector3& a,
                      const Quaternion& q = Quaternion::Identity(), const Vector3& omega = Vector3::Zero(),
                      const Vector3& alpha = Vector3::Zero()) {
  TrajectoryKnot k;
  k.t_s = t;
  k.state.p_W = p;
  k.state.v_W = v;
  k.state.a_W = a;
  k.state.q_WB = q;
  k.state.omega_W = omega;
  k.state.alpha_W = alpha;
  return k;
}

// Random smooth knots (fixed seed): positions, velocities, accelerations, attitudes and rates.
std::vector<TrajectoryKnot> randomKnots(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto vec = [&] { return Vector3(u(rng), u(rng), u(rng)); };
  std::vector<TrajectoryKnot> knots;
  double t = 10.0;
  Quaternion q = Quaternion::Identity();
  for (int k = 0; k < n; ++k) {
    q = (q * Quaternion(Eigen::AngleAxisd(0.3, vec().normalized()))).normalized();  // 0.3 rad per segment
    knots.push_back(knotAt(t, vec(), vec(), vec(), q, vec(), vec()));
    t += 0.1 + 0.05 * (u(rng) + 1.0);
  }
  return knots;
}

double angleBetween(const Quaternion& a, const Quaternion& b) { return a.angularDistance(b); }

TEST(Trajectory, ReproducesAQuinticPolynomialExactlyBetweenTwoKnots) {
  Quintic f;
  f.c << 0.3, -1.0, 0.5, 0.2, -0.4, 0.1,  //
      1.0, 0.2, -0.3, 0.6, 0.05, -0.2,    //
      -0.5, 0.0, 0.8, -0.1, 0.3, 0.07;
  const double t0 = 1.0, t1 = 1.7;
  const Trajectory traj({knotAt(t0, f.p(t0), f.v(t0), f.a(t0)), knotAt(t1, f.p(t1), f.v(t1), f.a(t1))});
  for (int i = 0; i <= 20; ++i) {
    const double t = t0 + (t1 - t0) * i / 20.0;
    const ControlReference r = traj.sample(t);
    EXPECT_TRUE(near(r.p_W, f.p(t), 1e-12)) << "t " << t;
    EXPECT_TRUE(near(r.v_W, f.v(t), 1e-11)) << "t " << t;
    EXPECT_TRUE(near(r.a_W, f.a(t), 1e-10)) << "t " << t;
  }
}

// x = R (cos wt, sin wt), knots every h. The quintic Hermite (p, p', p'' at both ends) of a smooth f errs by
// |f^(6)| / 6! * |(t - t0)^3 (t - t1)^3| <= R w^6 / 720 * (h / 2)^6 per axis: here 64 / 720 * 0.125^6 = 3.39e-7 m.
TEST(Trajectory, FollowsACircleAtConstantSpeedWithinTheHermiteBound) {
  const double R = 1.0, w = 2.0, h = 0.25;
  const double bound = R * std::pow(w, 6) / 720.0 * std::pow(h / 2.0, 6);
  ASSERT_NEAR(bound, 3.39e-7, 1e-9);
  std::vector<TrajectoryKnot> knots;
  auto p = [&](double t) { return Vector3(R * std::cos(w * t), R * std::sin(w * t), 2.0); };
  for (int k = 0; k <= 12; ++k) {
    const double t = k * h;
    knots.push_back(knotAt(t, p(t), R * w * Vector3(-std::sin(w * t), std::cos(w * t), 0.0),
                           -R * w * w * Vector3(std::cos(w * t), std::sin(w * t), 0.0)));
  }
  const Trajectory traj(knots);
  double worst = 0.0;
  for (int i = 0; i <= 3000; ++i) {
    const double t = 3.0 * i / 3000.0;
    const Vector3 e = traj.sample(t).p_W - p(t);
    worst = std::max(worst, e.cwiseAbs().maxCoeff());
  }
  EXPECT_LE(worst, bound);
  EXPECT_GT(worst, 0.0);  // the Hermite is not the circle: the check above measures something
}

TEST(Trajectory, IsContinuousInPoseTwistAndAccelerationAcrossKnots) {
  const std::vector<TrajectoryKnot> knots = randomKnots(6, 7);
  const Trajectory traj(knots);
  // [s] a jerk of up to ~1e4 m/s^3 (random a at 0.1 s knots) moves a by 1e-5 in eps; a jump would be O(1)
  const double eps = 1e-9;
  for (std::size_t k = 1; k + 1 < knots.size(); ++k) {
    const double t = knots[k].t_s;
    const ControlReference at = traj.sample(t), left = traj.sample(t - eps), right = traj.sample(t + eps);
    const ControlReference& knot = knots[k].state;
    // exact at the knot
    EXPECT_TRUE(near(at.p_W, knot.p_W, 1e-12)) << "knot " << k;
    EXPECT_TRUE(near(at.v_W, knot.v_W, 1e-12)) << "knot " << k;
    EXPECT_TRUE(near(at.a_W, knot.a_W, 1e-12)) << "knot " << k;
    EXPECT_LT(angleBetween(at.q_WB, knot.q_WB), 1e-12) << "knot " << k;
    EXPECT_TRUE(near(at.omega_W, knot.omega_W, 1e-12)) << "knot " << k;
    EXPECT_TRUE(near(at.alpha_W, knot.alpha_W, 1e-12)) << "knot " << k;
    // the limits from the left (the previous segment's end) and the right agree to O(eps * the next derivative)
    for (const ControlReference* side : {&left, &right}) {
      EXPECT_TRUE(near(side->p_W, knot.p_W, 1e-8)) << "knot " << k;
      EXPECT_TRUE(near(side->v_W, knot.v_W, 1e-6)) << "knot " << k;
      EXPECT_TRUE(near(side->a_W, knot.a_W, 1e-4)) << "knot " << k;
      EXPECT_LT(angleBetween(side->q_WB, knot.q_WB), 1e-8) << "knot " << k;
      EXPECT_TRUE(near(side->omega_W, knot.omega_W, 1e-6)) << "knot " << k;
      EXPECT_TRUE(near(side->alpha_W, knot.alpha_W, 1e-4)) << "knot " << k;
    }
  }
}

// v, a, omega, alpha are the derivatives of the sampled p, v, q, omega (central differences), inside segments.
TEST(Trajectory, DerivativesAgreeWithFiniteDifferencesOfTheSamples) {
  const std::vector<TrajectoryKnot> knots = randomKnots(4, 11);
  const Trajectory traj(knots);
  const double h = 1e-5;  // [s]
  for (std::size_t k = 0; k + 1 < knots.size(); ++k) {
    for (double frac : {0.13, 0.5, 0.91}) {
      const double t = knots[k].t_s + frac * (knots[k + 1].t_s - knots[k].t_s);
      const ControlReference r = traj.sample(t), m = traj.sample(t - h), p = traj.sample(t + h);
      EXPECT_TRUE(near(r.v_W, (p.p_W - m.p_W) / (2 * h), 1e-5)) << "t " << t;
      EXPECT_TRUE(near(r.a_W, (p.v_W - m.v_W) / (2 * h), 1e-4)) << "t " << t;
      EXPECT_TRUE(near(r.alpha_W, (p.omega_W - m.omega_W) / (2 * h), 1e-4)) << "t " << t;
      // omega_W from q: R(t+h) R(t-h)^T = exp([omega_W] 2h) to O(h^2)
      const Vector3 omega_fd = rotationLog((p.q_WB * m.q_WB.conjugate()).toRotationMatrix()) / (2 * h);
      EXPECT_TRUE(near(r.omega_W, omega_fd, 1e-4)) << "t " << t;
    }
  }
}

// Constant rate w about a fixed axis n: q(t) = exp(w t n); at mid-segment the angle is w t_mid (closed form),
// the rate w n, no angular acceleration. 0.8 rad per segment, far from the small-angle regime.
TEST(Trajectory, ReproducesAConstantRateRotationAboutAFixedAxis) {
  const Vector3 n = Vector3(1.0, -2.0, 0.5).normalized();
  const double w = 1.6, T = 0.5;  // [rad/s], [s]
  std::vector<TrajectoryKnot> knots;
  for (int k = 0; k < 4; ++k) {
    const double t = k * T;
    knots.push_back(knotAt(t, Vector3::Zero(), Vector3::Zero(), Vector3::Zero(),
                           Quaternion(Eigen::AngleAxisd(w * t, n)), w * n, Vector3::Zero()));
  }
  const Trajectory traj(knots);
  for (int k = 0; k < 3; ++k) {
    const double t = (k + 0.5) * T;
    const ControlReference r = traj.sample(t);
    const Eigen::AngleAxisd aa(r.q_WB);
    EXPECT_NEAR(aa.angle(), w * t, 1e-12) << "segment " << k;
    EXPECT_TRUE(near(aa.axis(), n, 1e-12)) << "segment " << k;
    EXPECT_TRUE(near(r.omega_W, w * n, 1e-12)) << "segment " << k;
    EXPECT_TRUE(near(r.alpha_W, Vector3::Zero(), 1e-12)) << "segment " << k;
  }
}

TEST(Trajectory, HoldsTheFirstPoseBeforeTheStartAndTheLastAfterTheEnd) {
  const std::vector<TrajectoryKnot> knots = randomKnots(3, 3);
  const Trajectory traj(knots);
  EXPECT_DOUBLE_EQ(traj.start_s(), knots.front().t_s);
  EXPECT_DOUBLE_EQ(traj.end_s(), knots.back().t_s);
  for (double t : {traj.start_s() - 5.0, traj.start_s() - 1e-9}) {
    const ControlReference r = traj.sample(t);
    EXPECT_TRUE(near(r.p_W, knots.front().state.p_W, 0.0)) << "t " << t;
    EXPECT_LT(angleBetween(r.q_WB, knots.front().state.q_WB), 1e-15);
    for (const Vector3* v : {&r.v_W, &r.omega_W, &r.a_W, &r.alpha_W}) EXPECT_TRUE(v->isZero(0.0)) << "t " << t;
  }
  for (double t : {traj.end_s() + 1e-9, traj.end_s() + 100.0}) {
    const ControlReference r = traj.sample(t);
    EXPECT_TRUE(near(r.p_W, knots.back().state.p_W, 0.0)) << "t " << t;
    EXPECT_LT(angleBetween(r.q_WB, knots.back().state.q_WB), 1e-15);
    for (const Vector3* v : {&r.v_W, &r.omega_W, &r.a_W, &r.alpha_W}) EXPECT_TRUE(v->isZero(0.0)) << "t " << t;
  }
}

TEST(Trajectory, OneKnotIsASetPointAtRest) {
  const TrajectoryKnot knot = knotAt(3.0, Vector3(1, 2, 3), Vector3(1, 0, 0), Vector3(0, 1, 0),
                                     Quaternion(Eigen::AngleAxisd(0.4, Vector3::UnitZ())), Vector3(0, 0, 1));
  const Trajectory traj({knot});
  for (double t : {0.0, 3.0, 3.5, 1e6}) {
    const ControlReference r = traj.sample(t);
    EXPECT_TRUE(near(r.p_W, knot.state.p_W, 0.0)) << "t " << t;
    EXPECT_LT(angleBetween(r.q_WB, knot.state.q_WB), 1e-15);
    for (const Vector3* v : {&r.v_W, &r.omega_W, &r.a_W, &r.alpha_W}) EXPECT_TRUE(v->isZero(0.0)) << "t " << t;
  }
}

TEST(Trajectory, IsDeterministic) {
  const Trajectory a(randomKnots(5, 5)), b(randomKnots(5, 5));
  for (int i = 0; i < 50; ++i) {
    const double t = 10.0 + 0.013 * i;
    const ControlReference ra = a.sample(t), rb = b.sample(t);
    EXPECT_EQ(ra.p_W, rb.p_W);
    EXPECT_EQ(ra.q_WB.coeffs(), rb.q_WB.coeffs());
    EXPECT_EQ(ra.alpha_W, rb.alpha_W);
  }
}

TEST(Trajectory, ValidateNamesTheKnotAndTheField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<TrajectoryKnot> knots = randomKnots(4, 1);
  EXPECT_EQ(Trajectory::validate(knots), "");
  EXPECT_EQ(Trajectory::validate({}), "no knots");

  auto with = [&](auto change) {
    std::vector<TrajectoryKnot> k = knots;
    change(k);
    return Trajectory::validate(k);
  };
  EXPECT_EQ(with([](auto& k) { k[3].t_s = k[2].t_s; }).rfind("knot 3: t_s", 0), 0u);
  EXPECT_NE(with([](auto& k) { k[3].t_s = k[2].t_s; }).find("not after knot 2"), std::string::npos);
  EXPECT_NE(with([](auto& k) { k[2].t_s = k[0].t_s - 1.0; }).find("knot 2: t_s"), std::string::npos);
  EXPECT_NE(with([&](auto& k) { k[0].t_s = nan; }).find("knot 0: t_s nan not finite"), std::string::npos);
  EXPECT_NE(with([&](auto& k) { k[1].state.p_W.y() = nan; }).find("knot 1: p_W"), std::string::npos);
  EXPECT_NE(with([&](auto& k) { k[2].state.v_W.x() = INFINITY; }).find("knot 2: v_W"), std::string::npos);
  EXPECT_NE(with([&](auto& k) { k[3].state.omega_W.z() = nan; }).find("knot 3: omega_W"), std::string::npos);
  EXPECT_NE(with([&](auto& k) { k[0].state.a_W.z() = nan; }).find("knot 0: a_W"), std::string::npos);
  EXPECT_NE(with([&](auto& k) { k[1].state.alpha_W.x() = nan; }).find("knot 1: alpha_W"), std::string::npos);
  const std::string q = with([](auto& k) { k[2].state.q_WB.coeffs() *= 1.001; });
  EXPECT_EQ(q.rfind("knot 2: q_WB norm", 0), 0u) << q;
  EXPECT_EQ(with([](auto& k) { k[2].state.q_WB.coeffs() *= 1.0 + 1e-7; }), "");  // unit within 1e-6

  std::vector<TrajectoryKnot> bad = knots;
  bad[1].state.p_W.x() = nan;
  const std::string thrown = test::refusal([&] { Trajectory t(bad); });
  EXPECT_NE(thrown.find("knot 1: p_W"), std::string::npos) << thrown;
}

}  // namespace
}  // namespace omav_inspection
