// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/experiments/contact_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace omav_inspection {

Quaternion idealContactAttitude(const Vector3& normal_W, const VehicleModel& vehicle) {
  const Vector3 z_t = -normal_W.normalized();
  if (!(std::abs(z_t.z()) < 0.99))
    throw std::invalid_argument("idealContactAttitude: a vertical normal leaves the heading free");
  const Vector3 y_t = Vector3::UnitZ().cross(z_t).normalized();  // horizontal, perpendicular to z_t
  Matrix3 R_WT;
  R_WT.col(0) = y_t.cross(z_t);
  R_WT.col(1) = y_t;
  R_WT.col(2) = z_t;
  return Quaternion(R_WT * vehicle.R_BT().transpose()).normalized();
}

double distanceToPolyline(const Vector2& p, const std::vector<Vector2>& line) {
  if (line.size() < 2) throw std::invalid_argument("distanceToPolyline: needs two points");
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < line.size(); ++i) {
    const Vector2 a = line[i - 1], d = line[i] - a;
    const double length2 = d.squaredNorm();
    const double u = length2 > 0.0 ? std::clamp((p - a).dot(d) / length2, 0.0, 1.0) : 0.0;
    best = std::min(best, (a + u * d - p).norm());
  }
  return best;
}

ContactMetrics computeContactMetrics(const std::vector<ContactSample>& samples, double from_s, double to_s,
                                     const ContactEvaluationSpec& spec, const VehicleModel& vehicle) {
  if (!(to_s > from_s)) throw std::invalid_argument("computeContactMetrics: an empty drawing window");
  const Quaternion q_ideal = idealContactAttitude(spec.surface_normal_W, vehicle);
  const Matrix3 R_WT = q_ideal.toRotationMatrix() * vehicle.R_BT();
  const Vector3 u_W = R_WT.col(0), v_W = R_WT.col(1);  // the surface plane's axes: x_t, y_t at the ideal
  ContactMetrics m;
  double sq = 0.0, force_sum = 0.0, last_touch = -1.0;
  int kept = 0;
  for (const ContactSample& s : samples) {
    const bool touching = s.contact_force_T.norm() > 0.0;
    const double push = -s.contact_force_T.z();
    m.max_normal_force_n = std::max(m.max_normal_force_n, push);
    if (touching) {
      if (last_touch < 0.0 || s.t_s - last_touch > kEpisodeGap_s) ++m.episodes;
      last_touch = s.t_s;
      const Eigen::AngleAxisd error(q_ideal.conjugate() * s.q_WB);
      const Vector3 rv = error.angle() * error.axis();
      m.worst_attitude_axis_rad = m.worst_attitude_axis_rad.cwiseMax(rv.cwiseAbs());
      m.worst_attitude_rad = std::max(m.worst_attitude_rad, rv.norm());
    }
    if (s.t_s < from_s || s.t_s > to_s) continue;
    ++m.samples;
    kept += touching ? 1 : 0;
    force_sum += push;
    const Vector3 tip_W = s.p_W + s.q_WB * vehicle.toolTip_B();
    const Vector2 uv((tip_W - spec.drawing_origin_W).dot(u_W), (tip_W - spec.drawing_origin_W).dot(v_W));
    const double e = spec.path_T.size() >= 2 ? distanceToPolyline(uv, spec.path_T) : uv.norm();
    sq += e * e;
    m.drawing_max_m = std::max(m.drawing_max_m, e);
    m.trace.emplace_back(s.t_s, uv.x(), uv.y());
  }
  if (m.samples > 0) {
    m.kept_fraction = static_cast<double>(kept) / m.samples;
    m.mean_normal_force_n = force_sum / m.samples;
    m.drawing_rms_m = std::sqrt(sq / m.samples);
  }
  return m;
}

Vector3 SurfaceCylinder::normalAt(const Vector3& p_W) const {
  const Vector3 a = axis_W.normalized();
  const Vector3 r = (p_W - axis_point_W) - (p_W - axis_point_W).dot(a) * a;  // from the axis to p, across it
  if (!(r.norm() > 1e-3)) throw std::invalid_argument("SurfaceCylinder::normalAt: a point on the axis");
  return r.normalized();
}

PlacedNormal placeNormalEstimate(const Vector3& p_W, const Quaternion& q_WB, const Vector3& normal_T,
                                 const Vector3& point_T, const SurfaceCylinder& surface, const VehicleModel& vehicle) {
  const Matrix3 R_WT = q_WB.toRotationMatrix() * vehicle.R_BT();
  PlacedNormal n;
  n.point_W = p_W + q_WB * vehicle.toolTip_B() + R_WT * point_T;
  n.normal_W = (R_WT * normal_T).normalized();
  n.true_W = surface.normalAt(n.point_W);
  n.error_rad = std::acos(std::clamp(n.normal_W.dot(n.true_W), -1.0, 1.0));
  return n;
}

double normalEstimateError(const Vector3& p_W, const Quaternion& q_WB, const Vector3& normal_T, const Vector3& point_T,
                           const SurfaceCylinder& surface, const VehicleModel& vehicle) {
  return placeNormalEstimate(p_W, q_WB, normal_T, point_T, surface, vehicle).error_rad;
}

ServoingMetrics computeServoingMetrics(const std::vector<ContactSample>& samples, double from_s, double to_s,
                                       const SurfaceCylinder& surface, const VehicleModel& vehicle) {
  if (!(to_s > from_s)) throw std::invalid_argument("computeServoingMetrics: an empty window");
  ServoingMetrics m;
  double force_sum = 0.0, angle_sum = 0.0, last_touch = -1.0;
  int kept = 0, angles = 0;
  const ContactSample* previous = nullptr;   // the window's previous sample
  Vector3 previous_tip_W = Vector3::Zero();  // its tip
  for (const ContactSample& s : samples) {
    const bool touching = s.contact_force_T.norm() > 0.0;
    const Vector3 tip_W = s.p_W + s.q_WB * vehicle.toolTip_B();
    const Vector3 z_t = s.q_WB * vehicle.R_BT().col(2);
    double angle = 0.0;
    if (touching) {
      if (last_touch < 0.0 || s.t_s - last_touch > kEpisodeGap_s) ++m.episodes;
      last_touch = s.t_s;
      const Vector3 n = surface.normalAt(tip_W);
      angle = std::acos(std::clamp(z_t.dot(-n), -1.0, 1.0));
      m.worst_normal_angle_rad = std::max(m.worst_normal_angle_rad, angle);
      if (s.t_s < from_s) m.worst_angle_before_line_rad = std::max(m.worst_angle_before_line_rad, angle);
      const Vector3 x_t = s.q_WB * vehicle.R_BT().col(0);
      const double about_x = std::asin(std::clamp(z_t.cross(-n).dot(x_t), -1.0, 1.0));
      m.worst_tilt_about_x_t_rad = std::max(m.worst_tilt_about_x_t_rad, std::abs(about_x));
    }
    if (s.t_s < from_s || s.t_s > to_s) continue;
    ++m.samples;
    force_sum += -s.contact_force_T.z();
    if (touching) {
      ++kept;
      angle_sum += angle;
      ++angles;
      if (previous != nullptr && previous->contact_force_T.norm() > 0.0) {
        m.traced_m += (tip_W - previous_tip_W).norm();
        m.contact_time_s += s.t_s - previous->t_s;
      }
    }
    previous = &s;
    previous_tip_W = tip_W;
  }
  if (m.samples > 0) {
    m.kept_fraction = static_cast<double>(kept) / m.samples;
    m.mean_normal_force_n = force_sum / m.samples;
  }
  if (angles > 0) m.mean_normal_angle_rad = angle_sum / angles;
  if (m.contact_time_s > 0.0) m.mean_speed_m_s = m.traced_m / m.contact_time_s;
  return m;
}

}  // namespace omav_inspection
