// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>
#include <vector>

#include "omav_inspection/common/types.h"
#include "omav_inspection/common/vehicle_model.h"

namespace omav_inspection {

// What a contact experiment is measured against, all from the experiment file and the paper, never from the
// planner under test: the surface's true normal (toward the vehicle) and the drawing's origin on it, the shape
// the mission draws in the surface plane (the path step's points, (x_t, y_t) at the ideal attitude) and the law's
// force m*_z K~_z d.
struct ContactEvaluationSpec {
  Vector3 surface_normal_W = -Vector3::UnitX();  // [-] unit, out of the surface
  Vector3 drawing_origin_W = Vector3::Zero();    // [m] on the surface: where the path's (0, 0) is
  std::vector<Vector2> path_T;                   // [m] the drawing, (x_t, y_t) in the surface plane
  double law_force_n = 0.0;                      // [N] m*_z K~_z d, the steady push of the impedance law
};

// One ground-truth sample: the body pose and the contact wrench at the tool tip (tool frame, on the vehicle).
struct ContactSample {
  double t_s = 0.0;
  Vector3 p_W = Vector3::Zero();
  Quaternion q_WB = Quaternion::Identity();
  Vector3 contact_force_T = Vector3::Zero();  // [N] on the tool from the surface, tool frame
};

struct ContactMetrics {
  int samples = 0;                   // in the drawing window
  double kept_fraction = 0.0;        // [-] of the window's samples with a contact force (ground truth > 0)
  double mean_normal_force_n = 0.0;  // [N] -f . z_t over the window (the push; friction is not in it)
  double max_normal_force_n = 0.0;   // [N] over the whole run (the touch's impact)
  // [rad] rotation vector of R_ideal^T R_WB per base_link axis (roll, pitch, yaw), its worst |value| and the
  // worst norm, over every sample with a contact force; R_ideal: z_t = -n, y_b level (y_t = z_W x z_t normalised)
  Vector3 worst_attitude_axis_rad = Vector3::Zero();
  double worst_attitude_rad = 0.0;
  double drawing_rms_m = 0.0;  // [m] RMS distance of the tip in the surface plane from the drawing
  double drawing_max_m = 0.0;  // [m] its worst sample
  int episodes = 0;            // ground-truth contacts: force > 0, gaps shorter than kEpisodeGap_s bridged
  std::vector<Vector3> trace;  // (t [s], u [m], v [m]): the tip in the surface plane over the window
};

// The attitude the paper asks for on a surface of normal n: z_t = -n, y_b level (Section IV-E). Written here from
// its definition (not the planner's function); n must not be vertical (|n_z| < 0.99): then it throws.
Quaternion idealContactAttitude(const Vector3& normal_W, const VehicleModel& vehicle);

constexpr double kEpisodeGap_s = 0.1;  // [s] a contact gap shorter than this is the same contact

// Over `samples` (time-ordered), the drawing window [from_s, to_s] (the path step as the planner reported it).
ContactMetrics computeContactMetrics(const std::vector<ContactSample>& samples, double from_s, double to_s,
                                     const ContactEvaluationSpec& spec, const VehicleModel& vehicle);

// Distance from p to the polyline (at least two points).
double distanceToPolyline(const Vector2& p, const std::vector<Vector2>& line);

// A solid cylinder (the ceiling vault as the scene file builds it: a 3 m cylinder whose underside the vehicle
// touches), stated in the experiment's `evaluation:`: its true normal at a point, from the geometry alone.
struct SurfaceCylinder {
  Vector3 axis_point_W = Vector3::Zero();  // [m] a point on the axis
  Vector3 axis_W = Vector3::UnitY();       // [-] unit, the axis direction
  double radius_m = 1.0;                   // [m]
  // [-] unit normal of the surface nearest to p, out of the solid (away from the axis, across it); throws
  // std::invalid_argument within 1 mm of the axis
  Vector3 normalAt(const Vector3& p_W) const;
};

// ToF servoing on a curved surface (Section VI-D), over the line's window [from_s, to_s] (the slide step as the
// planner reported it) and, for the angle, over every sample with a contact force.
struct ServoingMetrics {
  int samples = 0;                      // in the window
  double kept_fraction = 0.0;           // [-] of the window's samples with a contact force
  double traced_m = 0.0;                // [m] length of the tip's path between consecutive touching samples
  double contact_time_s = 0.0;          // [s] time in contact over the window (those same sample pairs)
  double mean_speed_m_s = 0.0;          // [m/s] traced_m / contact_time_s
  double mean_normal_force_n = 0.0;     // [N] -f . z_t over the window
  double worst_normal_angle_rad = 0.0;  // [rad] angle between z_t and -n(tip) over every touching sample
  double mean_normal_angle_rad = 0.0;   // [rad] its mean over the window's touching samples
  // [rad] the same angle over the touching samples before the window: the static contact the ToF servoing set
  double worst_angle_before_line_rad = 0.0;
  // [rad] the worst |component about x_t| of the rotation from z_t to -n over every touching sample: the tilt
  // across the line (the paper: translation only rotates about y_t)
  double worst_tilt_about_x_t_rad = 0.0;
  int episodes = 0;  // as ContactMetrics
};
// A surface estimate in the tool frame (origin at the tip; `normal_T` out of the surface, `point_T` where z_t meets
// the fitted plane) placed in the world with the true pose of its stamp, beside the cylinder's normal there.
struct PlacedNormal {
  Vector3 point_W = Vector3::Zero();    // [m]
  Vector3 normal_W = Vector3::UnitZ();  // [-] unit, the estimate's
  Vector3 true_W = Vector3::UnitZ();    // [-] unit, the cylinder's at point_W
  double error_rad = 0.0;               // [rad] the angle between them
};
PlacedNormal placeNormalEstimate(const Vector3& p_W, const Quaternion& q_WB, const Vector3& normal_T,
                                 const Vector3& point_T, const SurfaceCylinder& surface, const VehicleModel& vehicle);

// [rad] placeNormalEstimate(...).error_rad: the angle between a surface estimate's normal and the true one.
double normalEstimateError(const Vector3& p_W, const Quaternion& q_WB, const Vector3& normal_T, const Vector3& point_T,
                           const SurfaceCylinder& surface, const VehicleModel& vehicle);

ServoingMetrics computeServoingMetrics(const std::vector<ContactSample>& samples, double from_s, double to_s,
                                       const SurfaceCylinder& surface, const VehicleModel& vehicle);

}  // namespace omav_inspection
