// SPDX-License-Identifier: BSD-3-Clause
// Contact metrics of the experiment recorder on synthetic ground truth whose answers are known by hand: the
// whiteboard's face x = 1 m (normal -x_W), the tool of vehicle.yaml at phi_t = 90 deg (tip 0.55 m along x_b).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "omav_inspection/common/vehicle_model.h"
#include "omav_inspection/experiments/contact_metrics.h"

namespace omav_inspection {
namespace {

constexpr double kTool_m = 0.55;

VehicleModel vehicle(double pitch_deg = 90.0) {
  VehicleModel v = loadVehicleModel(std::string(OMAV_SOURCE_DIR) + "/config/vehicle.yaml");
  v.tool_pitch_rad = pitch_deg * M_PI / 180.0;
  return v;
}

TEST(ContactMetrics, IdealAttitudeByHand) {
  const VehicleModel v = vehicle();
  // a face toward -x_W: z_t = x_b along +x_W, y_b level: the identity
  EXPECT_LT(idealContactAttitude(-Vector3::UnitX(), v).angularDistance(Quaternion::Identity()), 1e-12);
  // a face toward -y_W: z_t = x_b along +y_W: a quarter turn about z_W
  const Quaternion yaw90(Eigen::AngleAxisd(M_PI / 2.0, Vector3::UnitZ()));
  EXPECT_LT(idealContactAttitude(-Vector3::UnitY(), v).angularDistance(yaw90), 1e-12);
  // a face tilted back by 20 deg (normal -x_W turned up): z_t into it, 20 deg down from level, y_b still level
  const double a = 20.0 * M_PI / 180.0;
  const Quaternion q = idealContactAttitude(Vector3(-std::cos(a), 0.0, std::sin(a)), v);
  EXPECT_NEAR((q * Vector3::UnitX()).z(), -std::sin(a), 1e-12);
  EXPECT_NEAR((q * Vector3::UnitY()).z(), 0.0, 1e-12);
  EXPECT_THROW(idealContactAttitude(Vector3::UnitZ(), v), std::invalid_argument);  // a ceiling: heading free
}

TEST(ContactMetrics, PolylineDistanceByHand) {
  const std::vector<Vector2> l = {{0.0, 0.0}, {1.0, 0.0}, {1.0, 1.0}};
  EXPECT_DOUBLE_EQ(distanceToPolyline({0.5, 0.2}, l), 0.2);
  EXPECT_DOUBLE_EQ(distanceToPolyline({1.3, 0.5}, l), 0.3);
  EXPECT_DOUBLE_EQ(distanceToPolyline({-0.3, -0.4}, l), 0.5);  // beyond the first point: to it
}

// The tip slides along +y_W on the face (the path (0, 0) -> (0, 0.2) in (x_t, y_t): y_t = y_W) 4 mm off the
// line (z 4 mm low: x_t = -z_W, so u = +0.004), the body yawed 0.03 rad for a second, the contact force 2 N with
// friction 0.5 N; contact is lost for 50 ms (bridged) and later for 200 ms (a second episode).
TEST(ContactMetrics, KeptForceAttitudeDrawingAndEpisodesByHand) {
  const VehicleModel v = vehicle();
  ContactEvaluationSpec spec;
  spec.surface_normal_W = -Vector3::UnitX();
  spec.drawing_origin_W = Vector3(1.0, 0.0, 1.2);
  spec.path_T = {{0.0, 0.0}, {0.0, 0.2}};
  std::vector<ContactSample> samples;
  const double dt = 0.004;
  int gap_samples = 0, window = 0;
  for (int k = 0; k <= 500; ++k) {  // 0 .. 2 s
    ContactSample s;
    s.t_s = k * dt;
    const double yaw = s.t_s >= 0.5 && s.t_s < 1.5 ? 0.03 : 0.0;
    s.q_WB = Quaternion(Eigen::AngleAxisd(yaw, Vector3::UnitZ()));
    const Vector3 tip(0.98, 0.1 * s.t_s / 2.0, 1.2 - 0.004);  // the sphere's centre 2 cm off the face
    s.p_W = tip - s.q_WB * Vector3(kTool_m, 0.0, 0.0);
    const bool gap1 = s.t_s > 0.6 && s.t_s<0.65, gap2 = s.t_s> 1.2 && s.t_s < 1.4;
    if (!(gap1 || gap2)) s.contact_force_T = Vector3(0.0, -0.5, -2.0);
    if (s.t_s >= 0.2 && s.t_s <= 1.8) {
      ++window;
      gap_samples += (gap1 || gap2) ? 1 : 0;
    }
    samples.push_back(s);
  }
  const ContactMetrics m = computeContactMetrics(samples, 0.2, 1.8, spec, v);
  EXPECT_EQ(m.samples, window);
  EXPECT_NEAR(m.kept_fraction, 1.0 - static_cast<double>(gap_samples) / window, 1e-12);
  EXPECT_NEAR(m.mean_normal_force_n, 2.0 * (1.0 - static_cast<double>(gap_samples) / window), 1e-12);
  EXPECT_NEAR(m.max_normal_force_n, 2.0, 1e-12);
  EXPECT_NEAR(m.worst_attitude_axis_rad.z(), 0.03, 1e-9);
  EXPECT_NEAR(m.worst_attitude_axis_rad.x(), 0.0, 1e-9);
  EXPECT_NEAR(m.worst_attitude_axis_rad.y(), 0.0, 1e-9);
  EXPECT_NEAR(m.worst_attitude_rad, 0.03, 1e-9);
  EXPECT_NEAR(m.drawing_rms_m, 0.004, 1e-9);  // the tip is 4 mm below the line all along
  EXPECT_NEAR(m.drawing_max_m, 0.004, 1e-9);
  EXPECT_EQ(m.episodes, 2);  // the 50 ms gap is bridged, the 200 ms one is not
  ASSERT_EQ(m.trace.size(), static_cast<std::size_t>(window));
  EXPECT_NEAR(m.trace.front().y(), 0.004, 1e-9);  // u along x_t = -z_W
}

TEST(ContactMetrics, AnEmptyWindowIsRefused) {
  EXPECT_THROW(computeContactMetrics({}, 1.0, 1.0, ContactEvaluationSpec(), vehicle()), std::invalid_argument);
}

}  // namespace
}  // namespace omav_inspection

namespace omav_inspection {
namespace {

// The vault of config/scenes/ceiling_vault.yaml: axis along y_W through (0, 0, 7), radius 3 m; its underside at
// angle theta is (3 sin theta, 0, 7 - 3 cos theta) with normal (sin theta, 0, -cos theta).
TEST(ServoingMetrics, TheVaultsNormalByHand) {
  const SurfaceCylinder vault{Vector3(0.0, 0.0, 7.0), Vector3::UnitY(), 3.0};
  EXPECT_LT((vault.normalAt(Vector3(0.0, 1.0, 4.0)) - Vector3(0.0, 0.0, -1.0)).norm(), 1e-12);
  const double th = 0.3;
  EXPECT_LT((vault.normalAt(Vector3(3.0 * std::sin(th), -2.0, 7.0 - 3.0 * std::cos(th))) -
             Vector3(std::sin(th), 0.0, -std::cos(th)))
                .norm(),
            1e-12);
  EXPECT_THROW(vault.normalAt(Vector3(0.0, 5.0, 7.0)), std::invalid_argument);
}

// The tool at phi_t = 30 deg under the vault at theta = 0.1 rad, z_t against the normal, 0.3 m from the surface:
// an estimate at (0, 0, 0.3) in the tool frame with normal -z_t is exact (0); the same normal turned 2 deg about
// x_t is off by 2 deg; the same estimate placed 0.5 m along x_t is off by atan(0.5 / 3).
TEST(ServoingMetrics, NormalEstimateErrorByHand) {
  const VehicleModel v = vehicle(30.0);
  const SurfaceCylinder vault{Vector3(0.0, 0.0, 7.0), Vector3::UnitY(), 3.0};
  const double th = 0.1;
  const Quaternion q(Eigen::AngleAxisd(-th - 150.0 * M_PI / 180.0, Vector3::UnitY()));
  const Vector3 surface_point(3.0 * std::sin(th), 0.0, 7.0 - 3.0 * std::cos(th));
  const Vector3 n(std::sin(th), 0.0, -std::cos(th));
  const Vector3 tip = surface_point + 0.3 * n;  // 0.3 m below the surface along its normal
  const Vector3 p = tip - q * v.toolTip_B();
  const Vector3 normal_T(0.0, 0.0, -1.0), point_T(0.0, 0.0, 0.3);
  EXPECT_NEAR(normalEstimateError(p, q, normal_T, point_T, vault, v), 0.0, 1e-7);
  const Vector3 tilted = Eigen::AngleAxisd(2.0 * M_PI / 180.0, Vector3::UnitX()) * normal_T;
  EXPECT_NEAR(normalEstimateError(p, q, tilted, point_T, vault, v), 2.0 * M_PI / 180.0, 1e-7);
  // 0.5 m along x_t: on the tangent plane, 0.5 m from the touching point, where the radial direction (the true
  // normal) has turned by atan(0.5 / 3) from the estimate's
  EXPECT_NEAR(normalEstimateError(p, q, normal_T, point_T + Vector3(0.5, 0.0, 0.0), vault, v), std::atan(0.5 / 3.0),
              1e-9);
}

// A line traced along the vault at 0.2 m/s over [1, 3] s with the tool at phi_t = 30 deg normal to it (z_t =
// -n), a 50 ms gap in contact at 2.00 s and a 2 deg tilt about y from 2.5 s on; before it, from 0.5 s, a static
// contact rolled 1 deg about x_t (worst before the line and about x_t: 1 deg). By hand: 201 window samples,
// 196 touching; 194 sample pairs touching at both ends, 2 mm and 10 ms each: 0.388 m in 1.94 s, 0.2 m/s; the
// worst angle 2 deg, its mean over the touching samples 51 * 2 / 196 deg; the push 196 * 2 N / 201; one episode
// (the gap is shorter than kEpisodeGap_s).
TEST(ServoingMetrics, LengthSpeedKeptAndAngleByHand) {
  const VehicleModel v = vehicle(30.0);
  const SurfaceCylinder vault{Vector3(0.0, 0.0, 7.0), Vector3::UnitY(), 3.0};
  std::vector<ContactSample> samples;
  for (int k = 0; k <= 400; ++k) {
    const double t = 0.01 * k;
    const double th = t < 1.0 ? 0.0 : 0.2 * (std::min(t, 3.0) - 1.0) / 3.0;  // arc 3 th at 0.2 m/s
    const Vector3 tip(3.0 * std::sin(th), 0.0, 7.0 - 3.0 * std::cos(th));
    // z_t in base_link is at 150 deg from +z_b toward +x_b; -n at -th: pitch by -th - 150 deg about y
    double pitch = -th - 150.0 * M_PI / 180.0;
    if (t >= 2.5 - 1e-9) pitch += 2.0 * M_PI / 180.0;
    ContactSample s;
    s.t_s = t;
    s.q_WB = Quaternion(Eigen::AngleAxisd(pitch, Vector3::UnitY()));
    s.p_W = tip - s.q_WB * v.toolTip_B();
    const bool gap = k >= 200 && k <= 204;
    if (t >= 1.0 - 1e-9 && t <= 3.0 + 1e-9 && !gap) s.contact_force_T = Vector3(0.0, 0.0, -2.0);
    if (k >= 50 && k < 100) {  // the static contact before the line, rolled 1 deg about x_t
      s.q_WB = s.q_WB * Quaternion(Eigen::AngleAxisd(1.0 * M_PI / 180.0, v.R_BT().col(0)));
      s.p_W = tip - s.q_WB * v.toolTip_B();
      s.contact_force_T = Vector3(0.0, 0.0, -2.0);
    }
    samples.push_back(s);
  }
  // the construction itself: z_t against the normal before the tilt
  EXPECT_LT((samples[150].q_WB * v.R_BT().col(2) + vault.normalAt(samples[150].p_W + samples[150].q_WB * v.toolTip_B()))
                .norm(),
            1e-9);
  const ServoingMetrics m = computeServoingMetrics(samples, 0.995, 3.005, vault, v);
  EXPECT_EQ(m.samples, 201);
  EXPECT_NEAR(m.kept_fraction, 196.0 / 201.0, 1e-12);
  EXPECT_NEAR(m.traced_m, 0.388, 1e-6);
  EXPECT_NEAR(m.contact_time_s, 1.94, 1e-9);
  EXPECT_NEAR(m.mean_speed_m_s, 0.2, 1e-5);
  EXPECT_NEAR(m.worst_normal_angle_rad, 2.0 * M_PI / 180.0, 1e-9);
  EXPECT_NEAR(m.mean_normal_angle_rad, 51.0 * 2.0 / 196.0 * M_PI / 180.0, 1e-7);  // acos near 0
  EXPECT_NEAR(m.mean_normal_force_n, 196.0 * 2.0 / 201.0, 1e-12);
  EXPECT_EQ(m.episodes, 1);
  EXPECT_NEAR(m.worst_angle_before_line_rad, 1.0 * M_PI / 180.0, 1e-9);
  EXPECT_NEAR(m.worst_tilt_about_x_t_rad, 1.0 * M_PI / 180.0, 1e-9);  // the 2 deg tilt is about y_t
  EXPECT_THROW(computeServoingMetrics(samples, 2.0, 2.0, vault, v), std::invalid_argument);
}

}  // namespace
}  // namespace omav_inspection
