// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "omav_inspection/common/vehicle_model.h"
#include "omav_inspection/estimation/wrench_estimator.h"
#include "test_helpers.h"

using omav_inspection::Envelope;
using omav_inspection::Matrix3;
using omav_inspection::Quaternion;
using omav_inspection::Twist;
using omav_inspection::Vector3;
using omav_inspection::Vector6;
using omav_inspection::VehicleModel;
using omav_inspection::Wrench;
using omav_inspection::WrenchEstimator;
using omav_inspection::test::near;
using omav_inspection::test::refusal;
using omav_inspection::test::sourcePath;
using omav_inspection::test::wrench;

namespace {

constexpr double kDt = 1.0 / 250.0;  // [s] odometry rate of the paper's state estimation

// A rigid body written independently of the code under test: Newton in the WORLD frame for the linear part
// (so the body-frame term m omega x v_B is never written down here; it has to come out of the estimator's
// C v), Euler's equations in the body frame for the angular part. Semi-implicit Euler: velocities from the
// state at the start of the step, pose with the new velocities.
struct Body {
  VehicleModel vehicle;
  Vector3 p_W = Vector3::Zero();
  Matrix3 R_WB = Matrix3::Identity();
  Vector3 v_W = Vector3::Zero();
  Vector3 omega_B = Vector3::Zero();

  Twist twist_B() const {
    Twist v;
    v << R_WB.transpose() * v_W, omega_B;
    return v;
  }
  // The actuators' force that cancels gravity, in base_link: m g along R_WB^T z_W.
  Vector3 hoverForce_B() const { return vehicle.mass_kg * vehicle.gravity_m_s2 * R_WB.row(2).transpose(); }

  void step(const Wrench& tau_a_B, const Wrench& tau_e_B, double dt) {
    const Wrench total = tau_a_B + tau_e_B;
    const Vector3 J = vehicle.inertia_kg_m2;
    const Vector3 a_W = R_WB * total.head<3>() / vehicle.mass_kg - Vector3(0.0, 0.0, vehicle.gravity_m_s2);
    const Vector3 omega_dot = (total.tail<3>() - omega_B.cross(J.cwiseProduct(omega_B))).cwiseQuotient(J);
    v_W += dt * a_W;
    omega_B += dt * omega_dot;
    p_W += dt * v_W;
    const double angle = omega_B.norm() * dt;
    if (angle > 0.0) R_WB = R_WB * Eigen::AngleAxisd(angle, omega_B.normalized()).toRotationMatrix();
  }
};

// Hover with the actuators cancelling gravity exactly and a little attitude damping (the test plays the
// controller; the estimator is told tau_a). An external wrench step at t = 1 s. Returns the estimate at
// t = 1 s + t_probe.
Wrench stepResponse(const WrenchEstimator::Params& params, const Wrench& tau_e_B, double t_probe_s) {
  Body body;
  WrenchEstimator estimator(body.vehicle, params);
  const int k_step = 250;
  const int k_probe = k_step + static_cast<int>(std::lround(t_probe_s / kDt));
  Wrench tau_a_previous = Wrench::Zero();  // what the actuators applied over the interval ending at sample k
  for (int k = 0; k <= k_probe; ++k) {
    EXPECT_TRUE(estimator.update(k * kDt, Quaternion(body.R_WB), body.twist_B(), tau_a_previous));
    Wrench tau_a = Wrench::Zero();
    tau_a.head<3>() = body.hoverForce_B();
    tau_a.tail<3>() = -0.5 * body.omega_B;  // [N m s/rad] damping only
    body.step(tau_a, k >= k_step ? tau_e_B : Wrench::Zero(), kDt);
    tau_a_previous = tau_a;
  }
  // The wrench acts from sample k_step on; the estimator first sees it in the velocity of k_step + 1.
  return estimator.estimate_B();
}

}  // namespace

// Eq. (3): tau_hat(t) = tau_e (1 - exp(-K_I t)). By hand, discrete at 250 Hz with K_I = 1: after n = 250
// samples tau_hat/tau_e = 1 - (1 - 0.004)^250 = 1 - exp(250 ln 0.996) = 1 - exp(-1.002) = 0.6329.
TEST(WrenchEstimator, StepReaches63PercentAfterOneTimeConstant) {
  const Wrench tau_e = wrench(3.0, -2.0, 5.0, 0.05, -0.04, 0.03);
  const Wrench est = stepResponse(WrenchEstimator::Params(), tau_e, 1.0);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(est[i] / tau_e[i], 0.632, 0.02) << "axis " << i;
}

// K_I = 2: the time constant halves. At 0.5 s: 1 - (1 - 0.008)^125 = 1 - exp(-1.004) = 0.6336; with K_I = 1 at
// 0.5 s only 1 - exp(-0.5) = 0.393.
TEST(WrenchEstimator, DoubleGainHalvesTheTimeConstant) {
  const Wrench tau_e = wrench(3.0, -2.0, 5.0, 0.05, -0.04, 0.03);
  WrenchEstimator::Params fast;
  fast.gain_per_s = Vector6::Constant(2.0);
  const Wrench est_fast = stepResponse(fast, tau_e, 0.5);
  const Wrench est_slow = stepResponse(WrenchEstimator::Params(), tau_e, 0.5);
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(est_fast[i] / tau_e[i], 0.632, 0.02) << "axis " << i;
    EXPECT_NEAR(est_slow[i] / tau_e[i], 0.393, 0.02) << "axis " << i;
  }
}

// After 10 time constants exp(-10) = 4.5e-5 of the step remains. What is left (~1e-3 N) is the mismatch
// between the test's world-frame integration and the estimator's body-frame rectangle rule once the body
// moves (v ~ 10 m/s after 10 s of a 5 N push, slow rotation from the torque): O(m dt |omega|^2 |v|).
TEST(WrenchEstimator, ConvergesToTheTrueWrench) {
  const Wrench tau_e = wrench(3.0, -2.0, 5.0, 0.05, -0.04, 0.03);
  EXPECT_TRUE(near(stepResponse(WrenchEstimator::Params(), tau_e, 10.0), tau_e, 0.01));
}

// A tilted body spinning (omega != 0, omega x J omega != 0) and translating (v_B != 0 and rotating with the
// body) under a constant external wrench in base_link; the actuators cancel gravity and the external wrench
// (a perfect controller), so the world velocity stays constant and v_B turns with the body. The estimate
// must still converge to tau_e: a wrong g(R) or a missing m omega x v_B term in C v would leave an error of
// the size of that term (checked below to be well above the tolerance).
TEST(WrenchEstimator, ConvergesOnARotatingTiltedBody) {
  Body body;
  body.R_WB = Eigen::AngleAxisd(0.5, Vector3(1.0, 1.0, 0.3).normalized()).toRotationMatrix();
  body.v_W = Vector3(1.0, 0.5, -0.3);
  body.omega_B = Vector3(0.3, -0.2, 0.5);
  const Wrench tau_e = wrench(2.0, -1.0, 3.0, 0.05, -0.03, 0.02);
  WrenchEstimator estimator(body.vehicle, WrenchEstimator::Params());
  Wrench tau_a_previous = Wrench::Zero();
  for (int k = 0; k <= 2500; ++k) {  // 10 s
    ASSERT_TRUE(estimator.update(k * kDt, Quaternion(body.R_WB), body.twist_B(), tau_a_previous));
    Wrench tau_a = -tau_e;
    tau_a.head<3>() += body.hoverForce_B();
    body.step(tau_a, tau_e, kDt);
    tau_a_previous = tau_a;
  }
  EXPECT_TRUE(near(estimator.estimate_B(), tau_e, 0.02));
  // The test is sensitive: the transport term and the gyroscopic torque are far above the tolerance.
  const Twist v = body.twist_B();
  const Vector3 J = body.vehicle.inertia_kg_m2;
  EXPECT_GT((body.vehicle.mass_kg * v.tail<3>().cross(v.head<3>())).norm(), 1.0);
  EXPECT_GT((v.tail<3>().cross(J.cwiseProduct(v.tail<3>()))).norm(), 0.005);
  EXPECT_GT((body.R_WB - Matrix3::Identity()).norm(), 0.3);
}

TEST(WrenchEstimator, StartsAtZeroAfterReset) {
  Body body;
  WrenchEstimator estimator(body.vehicle, WrenchEstimator::Params());
  const Wrench tau_e = wrench(4.0, 0.0, 0.0, 0.0, 0.0, 0.0);
  for (int k = 0; k < 500; ++k) {
    Wrench tau_a = Wrench::Zero();
    tau_a.head<3>() = body.hoverForce_B() - tau_e.head<3>();
    ASSERT_TRUE(estimator.update(k * kDt, Quaternion(body.R_WB), body.twist_B(), tau_a));
    body.step(tau_a, tau_e, kDt);
  }
  EXPECT_GT(estimator.estimate_B().x(), 3.0);  // 4 (1 - e^-2) = 3.46
  estimator.reset();
  EXPECT_FALSE(estimator.initialized());
  EXPECT_TRUE(estimator.estimate_B().isZero());
  Twist moving;
  moving << 1.0, 2.0, 3.0, 0.1, 0.2, 0.3;
  ASSERT_TRUE(estimator.update(100.0, Quaternion::Identity(), moving, Wrench::Zero()));
  EXPECT_TRUE(estimator.initialized());
  EXPECT_TRUE(estimator.estimate_B().isZero());  // the integral starts at M v: no wrench yet
  EXPECT_EQ(estimator.restartCount(), 0u);       // a requested reset is not counted
}

// A sample with NaN or Inf is refused and leaves no trace: the estimator fed around it matches a twin that
// never saw it, bit for bit.
TEST(WrenchEstimator, NonFiniteInputChangesNothing) {
  Body body;
  WrenchEstimator estimator(body.vehicle, WrenchEstimator::Params());
  WrenchEstimator twin(body.vehicle, WrenchEstimator::Params());
  const Wrench tau_e = wrench(1.0, 2.0, -1.0, 0.01, 0.0, 0.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int k = 0; k < 300; ++k) {
    Wrench tau_a = Wrench::Zero();
    tau_a.head<3>() = body.hoverForce_B();
    const Quaternion q(body.R_WB);
    if (k == 150) {
      Twist bad_v = body.twist_B();
      bad_v[4] = nan;
      Wrench bad_tau = tau_a;
      bad_tau[0] = std::numeric_limits<double>::infinity();
      const Wrench before = estimator.estimate_B();
      EXPECT_FALSE(estimator.update(k * kDt - 0.5 * kDt, q, bad_v, tau_a));
      EXPECT_FALSE(estimator.update(k * kDt - 0.5 * kDt, q, body.twist_B(), bad_tau));
      EXPECT_FALSE(estimator.update(nan, q, body.twist_B(), tau_a));
      EXPECT_FALSE(estimator.update(k * kDt - 0.5 * kDt, Quaternion(0.0, 0.0, 0.0, 0.0), body.twist_B(), tau_a));
      EXPECT_EQ(estimator.estimate_B(), before);
      EXPECT_DOUBLE_EQ(estimator.lastStamp_s(), (k - 1) * kDt);
    }
    ASSERT_TRUE(estimator.update(k * kDt, q, body.twist_B(), tau_a));
    ASSERT_TRUE(twin.update(k * kDt, q, body.twist_B(), tau_a));
    body.step(tau_a, tau_e, kDt);
  }
  EXPECT_EQ(estimator.estimate_B(), twin.estimate_B());
  EXPECT_GT(estimator.estimate_B().norm(), 1.0);
  EXPECT_FALSE(estimator.update(299 * kDt, Quaternion::Identity(), Twist::Zero(), Wrench::Zero()))
      << "a repeated stamp is refused";
}

// Finite is not plausible (issue 8): one odometry twist of 1e30 m/s poisoned the estimate for about a minute.
// Outside the envelope a sample is refused and changes nothing; an estimate that leaves it restarts.
TEST(WrenchEstimator, InputsOutsideTheEnvelopeAreRefused) {
  Body body;
  WrenchEstimator estimator(body.vehicle, WrenchEstimator::Params());
  Wrench tau_a = Wrench::Zero();
  tau_a.head<3>() = body.hoverForce_B();
  const Quaternion q(body.R_WB);
  for (int k = 0; k < 10; ++k) ASSERT_TRUE(estimator.update(k * kDt, q, body.twist_B(), tau_a));
  const Wrench before = estimator.estimate_B();
  Twist fast = Twist::Zero();
  fast[0] = 1e30;  // [m/s]; the envelope allows 20
  Twist spinning = Twist::Zero();
  spinning[5] = 36.0;  // [rad/s]; the envelope allows 35
  Wrench shove = tau_a;
  shove[2] = 501.0;  // [N] applied; the envelope allows 500
  EXPECT_FALSE(estimator.update(10 * kDt, q, fast, tau_a));
  EXPECT_FALSE(estimator.update(10 * kDt, q, spinning, tau_a));
  EXPECT_FALSE(estimator.update(10 * kDt, q, body.twist_B(), shove));
  EXPECT_EQ(estimator.estimate_B(), before);
  EXPECT_DOUBLE_EQ(estimator.lastStamp_s(), 9 * kDt);
  EXPECT_EQ(estimator.restartCount(), 0u);
  // A body that suddenly moves at 19 m/s (inside the envelope): the estimate jumps by K_I M dv, with
  // K_I = 8 /s that is 8 * 4.75 * 19 = 722 N > 500 N, so the observer restarts at zero. (With K_I = 1 the
  // same jump is 90 N: an estimate leaves the envelope only by integrating an inconsistent model for long.)
  WrenchEstimator::Params stiff;
  stiff.gain_per_s = Vector6::Constant(8.0);
  WrenchEstimator fast_observer(body.vehicle, stiff);
  ASSERT_TRUE(fast_observer.update(0.0, q, body.twist_B(), tau_a));
  Twist jump = body.twist_B();
  jump[0] += 19.0;
  ASSERT_TRUE(fast_observer.update(kDt, q, jump, tau_a));
  EXPECT_EQ(fast_observer.restartCount(), 1u);
  EXPECT_TRUE(fast_observer.estimate_B().isZero());
  jump[0] -= 1.0;  // 18 m/s: a jump of 8 * 4.75 * 1 = 38 N is accepted as an estimate
  ASSERT_TRUE(fast_observer.update(2 * kDt, q, jump, tau_a));
  EXPECT_EQ(fast_observer.restartCount(), 1u);
  EXPECT_GT(fast_observer.estimate_B().norm(), 30.0);
  Envelope bad;
  bad.force_n = 0.0;
  EXPECT_THROW(estimator.setEnvelope(bad), std::invalid_argument);
}

// Bag loop: time jumps back. The estimator restarts from that sample (estimate zero) instead of integrating a
// negative dt; likewise after a gap longer than max_dt_s.
TEST(WrenchEstimator, TimeGoingBackwardsOrAGapRestarts) {
  Body body;
  WrenchEstimator estimator(body.vehicle, WrenchEstimator::Params());
  const Wrench tau_e = wrench(0.0, 3.0, 0.0, 0.0, 0.0, 0.0);
  auto run = [&](double t0) {
    for (int k = 0; k < 300; ++k) {
      Wrench tau_a = Wrench::Zero();
      tau_a.head<3>() = body.hoverForce_B() - tau_e.head<3>();
      ASSERT_TRUE(estimator.update(t0 + k * kDt, Quaternion(body.R_WB), body.twist_B(), tau_a));
      body.step(tau_a, tau_e, kDt);
    }
  };
  run(50.0);
  EXPECT_GT(estimator.estimate_B().y(), 2.0);
  ASSERT_TRUE(estimator.update(10.0, Quaternion(body.R_WB), body.twist_B(), Wrench::Zero()));
  EXPECT_TRUE(estimator.estimate_B().isZero());
  EXPECT_EQ(estimator.restartCount(), 1u);
  run(10.0 + kDt);
  EXPECT_GT(estimator.estimate_B().y(), 2.0);
  ASSERT_TRUE(estimator.update(estimator.lastStamp_s() + 0.2, Quaternion(body.R_WB), body.twist_B(), Wrench::Zero()));
  EXPECT_TRUE(estimator.estimate_B().isZero());  // 0.2 s > max_dt_s = 0.1 s
  EXPECT_EQ(estimator.restartCount(), 2u);
}

TEST(WrenchEstimator, ParamsRefuseImpossibleValues) {
  auto message = [](const WrenchEstimator::Params& p) { return refusal([&] { p.validate(); }); };
  WrenchEstimator::Params p;
  EXPECT_EQ(message(p), "");
  p.gain_per_s[2] = 0.0;
  EXPECT_NE(message(p).find("gain_per_s[2]"), std::string::npos) << message(p);
  p = WrenchEstimator::Params();
  p.gain_per_s[5] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(message(p).find("gain_per_s[5]"), std::string::npos) << message(p);
  p = WrenchEstimator::Params();
  p.gain_per_s[0] = 12.0;  // 12 * 0.1 s >= 1
  EXPECT_NE(message(p).find("K_I * max_dt_s"), std::string::npos) << message(p);
  p = WrenchEstimator::Params();
  p.max_dt_s = -1.0;
  EXPECT_NE(message(p).find("max_dt_s = -1"), std::string::npos) << message(p);
  EXPECT_THROW(WrenchEstimator(VehicleModel(), p), std::invalid_argument);
}

// One step by hand, checking the sign of g: a body at rest with zero thrust that stays at rest must be held
// up by an external m g along +z. Sample 0: integral = M 0 = 0, integrand = tau_a - C v - g = -(0, 0, m g).
// Sample 1 (dt = 0.05 s, still at rest): integral = 0.05 * (-(0, 0, m g) + 0); tau_hat = K_I (0 - integral)
// = 8 * 0.05 * 4.75 * 9.81 = 18.639 N along +z_b. (K_I dt = 0.4 < 1; validate() guarantees K_I max_dt < 1, so
// the runtime check on K_I dt is a second line of defence only.)
TEST(WrenchEstimator, BodyHeldAtRestSeesItsWeightAsExternalSupport) {
  WrenchEstimator::Params p;
  p.gain_per_s = Vector6::Constant(8.0);
  WrenchEstimator estimator(VehicleModel(), p);
  ASSERT_TRUE(estimator.update(0.0, Quaternion::Identity(), Twist::Zero(), Wrench::Zero()));
  ASSERT_TRUE(estimator.update(0.05, Quaternion::Identity(), Twist::Zero(), Wrench::Zero()));
  EXPECT_EQ(estimator.restartCount(), 0u);
  EXPECT_TRUE(near(estimator.estimate_B(), wrench(0.0, 0.0, 18.639, 0.0, 0.0, 0.0), 1e-9));
  // Upside down (roll pi): the support is along -z_b.
  estimator.reset();
  const Quaternion flipped(Eigen::AngleAxisd(M_PI, Vector3::UnitX()));
  ASSERT_TRUE(estimator.update(0.0, flipped, Twist::Zero(), Wrench::Zero()));
  ASSERT_TRUE(estimator.update(0.05, flipped, Twist::Zero(), Wrench::Zero()));
  EXPECT_TRUE(near(estimator.estimate_B(), wrench(0.0, 0.0, -18.639, 0.0, 0.0, 0.0), 1e-9));
}

TEST(WrenchEstimator, LoadsControllerYaml) {
  const YAML::Node root = YAML::LoadFile(sourcePath("config/controller.yaml"));
  const WrenchEstimator::Params p = omav_inspection::wrenchEstimatorParamsFromYaml(root, "config/controller.yaml");
  EXPECT_TRUE(near(p.gain_per_s, Vector6::Ones(), 0.0));  // Sec. VI-A: all diagonal values of K_I unity
  EXPECT_DOUBLE_EQ(p.max_dt_s, 0.1);
  const YAML::Node broken = YAML::Load("{wrench_estimator: {gain_per_s: [1, 1], max_dt_s: fast}}");
  try {
    omav_inspection::wrenchEstimatorParamsFromYaml(broken, "broken.yaml");
    ADD_FAILURE() << "expected a refusal";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("broken.yaml"), std::string::npos) << what;  // the file is named
    EXPECT_NE(what.find("wrench_estimator.gain_per_s"), std::string::npos) << what;
    EXPECT_NE(what.find("wrench_estimator.max_dt_s"), std::string::npos) << what;
  }
}

// A named configuration replaces K_I only; the paper's stays the default; an unknown name is refused with the
// known ones listed, and a configuration's gains are validated like the paper's.
TEST(WrenchEstimator, NamedConfigurations) {
  const YAML::Node root = YAML::Load(
      "{wrench_estimator: {gain_per_s: [1, 1, 1, 1, 1, 1], max_dt_s: 0.05,"
      " configurations: {quick: {gain_per_s: [3, 4, 5, 1, 1, 2]}, reckless: {gain_per_s: [30, 1, 1, 1, 1, 1]}}}}");
  const WrenchEstimator::Params paper = omav_inspection::wrenchEstimatorParamsFromYaml(root, "c.yaml");
  EXPECT_TRUE(near(paper.gain_per_s, Vector6::Ones(), 0.0));
  const WrenchEstimator::Params quick = omav_inspection::wrenchEstimatorParamsFromYaml(root, "c.yaml", "quick");
  EXPECT_TRUE(near(quick.gain_per_s, (Vector6() << 3, 4, 5, 1, 1, 2).finished(), 0.0));
  EXPECT_DOUBLE_EQ(quick.max_dt_s, 0.05);  // shared
  const std::string unknown = refusal([&] { omav_inspection::wrenchEstimatorParamsFromYaml(root, "c.yaml", "fast"); });
  EXPECT_NE(unknown.find("'fast'"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("known: paper, quick, reckless"), std::string::npos) << unknown;
  // make fuzz (fuzz_yaml) found this: a configuration keyed by a list escaped as YAML::TypedBadConversion
  const YAML::Node odd_key = YAML::Load(
      "{wrench_estimator: {gain_per_s: [1, 1, 1, 1, 1, 1], max_dt_s: 0.05,"
      " configurations: {? [a, b] : {gain_per_s: [3, 4, 5, 1, 1, 2]}, quick: {gain_per_s: [3, 4, 5, 1, 1, 2]}}}}");
  const std::string listed =
      refusal([&] { omav_inspection::wrenchEstimatorParamsFromYaml(odd_key, "c.yaml", "fast"); });
  EXPECT_NE(listed.find("known: paper, (a key that is not a name), quick"), std::string::npos) << listed;
  // 30 / s x 0.05 s >= 1: the configuration is refused like the paper's gains would be
  const std::string reckless =
      refusal([&] { omav_inspection::wrenchEstimatorParamsFromYaml(root, "c.yaml", "reckless"); });
  EXPECT_NE(reckless.find("gain_per_s[0]"), std::string::npos) << reckless;
  // the shipped file has the fast configuration (issue 13), faster than the paper's on every force axis
  const YAML::Node shipped = YAML::LoadFile(sourcePath("config/controller.yaml"));
  const WrenchEstimator::Params fast =
      omav_inspection::wrenchEstimatorParamsFromYaml(shipped, "config/controller.yaml", "fast");
  for (int i = 0; i < 3; ++i) EXPECT_GT(fast.gain_per_s[i], 1.0) << i;
}
