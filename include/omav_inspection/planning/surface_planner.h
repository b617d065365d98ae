// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "omav_inspection/common/types.h"
#include "omav_inspection/common/vehicle_model.h"
#include "omav_inspection/planning/trajectory.h"

namespace omav_inspection {

// The surface as the planner sees it, in world: a point on it and its unit normal toward the vehicle (n_t of
// Section IV-D turned into world), from the ToF estimate or a plane given by the mission.
struct SurfaceObservation {
  double t_s = 0.0;  // [s] the stamp of the cloud it came from
  bool valid = false;
  Vector3 point_W = Vector3::Zero();    // [m] contact point: where z_t meets the surface
  Vector3 normal_W = Vector3::UnitZ();  // [-] unit, toward the vehicle
};

// Limits of the planner (controller.yaml, `surface_planner`). Every field has its unit; validate() refuses
// impossible values naming the field.
struct SurfacePlannerParams {
  double horizon_s = 1.2;                // [s] length of each trajectory sent (>= 2 updates: a missed one is absorbed)
  double knot_dt_s = 0.02;               // [s] knot spacing of the trajectory sent
  double max_speed_m_s = 0.3;            // [m/s] peak speed of a transfer (approach, contact, retreat, land)
  double max_acceleration_m_s2 = 0.4;    // [m/s^2] peak acceleration of a transfer
  double max_rotation_rate_rad_s = 0.4;  // [rad/s] peak angular rate of a transfer
  double blend_s = 0.6;                  // [s] a slide or path rejoins its ideal point along the surface over this
  double max_depth_m = 0.6;              // [m] no target deeper behind the surface than this (>= 0.6 m)
  double stable_normal_deg = 3.0;        // [deg] the normal may move this much over `stable_updates` updates
  double stable_distance_m = 0.03;       // [m] and the contact point this much along the normal
  int stable_updates = 3;                // [-] consecutive valid updates that must agree
  double max_estimate_age_s = 0.5;       // [s] an estimate older than this at an update is not used
  double lost_hold_s = 0.4;              // [s] estimate lost in contact this long: hold the reference
  double lost_retreat_s = 1.0;           // [s] and this long: retreat along the last good normal
  double reached_m = 0.01;               // [m] a transfer's target is reached within this (and at rest)
  double vertical_deg = 10.0;            // [deg] z_t this close to vertical: y_b is taken from the heading
  // [-] a contact push (a depth's law force or a step's force_n) is refused above this fraction of the largest
  // force along z_t the (minimum-norm) allocation gives on top of the weight at the level attitude
  // (ContactLaw::max_push_n): the push overshoots the law by up to 40 % while the K_I = 1 estimate rises
  // (contact_ndt: 2.5 N for 1.8 N), 0.7 x 1.4 < 1
  double max_push_fraction = 0.7;
  void validate() const;  // throws std::invalid_argument naming the field and value
};

// One step of a mission (Section IV-E). Directions in the surface plane are in the tool axes (x_t, y_t), as
// the paper's figure draws them, projected onto the current estimate's plane.
struct MissionStep {
  enum class Kind { kApproach, kContact, kSlide, kPath, kDwell, kMeasure, kRetreat, kLand };
  Kind kind = Kind::kDwell;
  // approach: fly to `position_W` (base_link) with the attitude `attitude_WB` (the pilot's start pose, facing
  // the surface); once there and the surface is seen and stable, to `standoff_m` in front of it, z_t along -n_t.
  // A surface seen before the commanded pose is reached is not used.
  Vector3 position_W = Vector3::Zero();             // [m]
  Quaternion attitude_WB = Quaternion::Identity();  // commanded attitude while no surface is seen
  double standoff_m = 0.3;                          // [m] tip to surface along n_t (approach, retreat)
  double depth_m = 0.1;                             // [m] target behind the surface along -n_t (contact, slide, path)
  // [N] contact: > 0 asks for this push instead of depth_m; setMission turns it into the depth of the impedance
  // law's steady state along z_t, d = F / (m*_z K~_z) (ContactLaw), and refuses what needs more than
  // max_depth_m or more than max_push_fraction of the vehicle's force along z_t
  double force_n = 0.0;
  Vector2 direction_T = Vector2(-1.0, 0.0);  // slide: in (x_t, y_t)
  double speed_m_s = 0.1;                    // [m/s] slide, path; contact: the peak speed going in
  // [s] contact: first hold at the stand-off this long and take a tare over its second half (tareRequest());
  // 0: no tare, go in at once
  double tare_s = 0.0;
  double length_m = 0.5;        // [m] slide
  std::vector<Vector2> path_T;  // [m] path: points in the plane, (x_t, y_t) from the contact point
  double duration_s = 1.0;      // [s] dwell
  // measure (directly after a contact step): hold the contact until the caller reports an accepted reading
  // (reportMeasurement); contact lost for two updates, or no reading within timeout_s, repeats the contact step
  // (out to the approach's stand-off along the normal, then in again: a new touch), up to `attempts` contacts at
  // this point, then skips the point (counted, the reason in lastEvent())
  double timeout_s = 5.0;       // [s]
  int attempts = 2;             // [-] contacts at one point, in [1, 10]
  double land_height_m = 0.25;  // [m] land: base_link height at touch-down
};

const char* kindName(MissionStep::Kind kind);

// The impedance law along z_t, for contact forces (from the preset and the gains, not from the controller).
struct ContactLaw {
  double push_n_per_m = 0.0;  // [N/m] m*_z K~_z; 0: unknown (a step's force_n is refused)
  double max_push_n = 0.0;    // [N] the largest force along z_t the vehicle adds to its weight (maxForceAlong,
                              // allocation/force_envelope.h); 0: unknown (not checked)
};

// The 5 Hz surface pure-pursuit planner of Section IV-E. ROS-free and deterministic: the caller gives the
// time (the odometry stamp of every 50th sample), the newest surface observation stamped <= that time and
// whether the tool is in contact; the planner answers with a trajectory that starts at the state its previous
// trajectory had at that time (continuous in p, v, a) and covers `horizon_s`.
//  - the target of contact: the tool tip (its sphere's touching point) at the contact point moved depth_m
//    behind the surface along -n,
//    z_t = -n, y_b level (y_b perpendicular to z_W); where z_t is within vertical_deg of vertical the rotation
//    about z_t is free: the current heading's y_b is kept (projected), never flipped;
//  - the attitude that puts z_t along -n is chosen nearest to the current one (y_b keeps its sign);
//  - slide / path: the set point moves tangent to the current estimate at the commanded speed and rejoins its
//    ideal point (arc length s(t) along the surface, depth_m behind it) over blend_s;
//  - safety: no contact step is entered without a valid, stable estimate (it waits, counting
//    `waiting_for_surface`); a target deeper than max_depth_m is refused (the step is clamped and counted);
//    an estimate lost in contact for lost_hold_s holds the reference, for lost_retreat_s retreats along the
//    last good normal to the stand-off (the mission is then aborted).
class SurfacePlanner {
 public:
  enum class Refusal {
    kNoValidEstimate,
    kUnstableEstimate,
    kStaleEstimate,
    kTooDeep,
    kLostInContact,
    kPointRepeated,
    kPointSkipped,
    kCount
  };

  SurfacePlanner(const VehicleModel& vehicle, const SurfacePlannerParams& params, const ContactLaw& law = ContactLaw());
  const SurfacePlannerParams& params() const { return params_; }
  const ContactLaw& contactLaw() const { return law_; }
  // [N] the law's push of step `index` (its force_n, or m*_z K~_z depth_m); 0 for a step that pushes nothing or
  // without a contact law
  double expectedForce_n(int index) const;
  // The measure step's point (1 = the mission's first measure step), 0 outside one; and its contact attempt.
  int measurePoint() const;
  int measureAttempt() const { return attempt_ + 1; }
  // An accepted NDT reading at the current measure step: the step ends at the next update ("measured").
  void reportMeasurement() { measurement_reported_ = true; }

  // A new mission, starting at the reference `start` at t_s. Throws std::invalid_argument for a step whose
  // values are impossible (naming the step and field); the previous mission is then kept.
  void setMission(const std::vector<MissionStep>& steps, const ControlReference& start, double t_s);

  // One update at t_s (strictly after the previous one). Returns the trajectory to send.
  const Trajectory& update(double t_s, const SurfaceObservation& surface, bool in_contact);

  // The state the last trajectory gives at t_s: where the next update starts.
  ControlReference reference(double t_s) const { return trajectory_.sample(t_s); }

  bool active() const { return step_ < static_cast<int>(steps_.size()); }
  bool aborted() const { return aborted_; }
  int stepIndex() const { return step_; }
  std::string stepName() const;
  unsigned long refusals(Refusal r) const { return refusals_[static_cast<int>(r)]; }
  static const char* refusalName(Refusal r);
  const std::string& lastEvent() const { return last_event_; }  // the last step change or refusal, for the log
  // A contact step's tare window [from_s, to_s] (planner time, the update's t_s), set by the update that ended
  // the hold and cleared by the next update: the caller averages the wrench estimate over it and has it
  // cancelled as the vehicle's own model error (command/wrench_bias) before the tool goes in.
  struct TareWindow {
    double from_s = 0.0, to_s = 0.0;
  };
  const std::optional<TareWindow>& tareRequest() const { return tare_request_; }

  // Geometry, public for tests: the base_link attitude with z_t = -n_W, y_b level and nearest to q_near, and
  // the base_link position that puts the tool tip at tip_W in that attitude.
  Quaternion alignedAttitude(const Vector3& n_W, const Quaternion& q_near) const;
  Vector3 bodyForTip(const Vector3& tip_W, const Quaternion& q_WB) const;
  Vector3 tipOf(const ControlReference& r) const;  // the tip sphere's centre
  // [m] Stand-offs and depths are measured from the tip sphere's surface (where it touches), not its centre: a
  // set point `depth_m` behind the surface deflects the impedance by depth_m, so it pushes m* K~ depth_m.
  double tipRadius() const { return vehicle_.tool_tip_radius_m; }
  // Where the reference's tool axis meets the observed plane (the tip's foot on it when the axis grazes it).
  // The targets are placed from the reference, not from the measured contact point: that one moves with the
  // vehicle's tracking error (a sag under a heavier airframe), and a target taken from it would follow the
  // vehicle away.
  Vector3 axisOnPlane(const ControlReference& r, const SurfaceObservation& s) const;

 private:
  struct Pose {
    Vector3 p_W;
    Quaternion q_WB;
  };
  void advance(double t_s, const std::string& why);
  void refuse(Refusal r, const std::string& why);
  bool stable(const SurfaceObservation& s) const;
  // The trajectory of the current step from `from` at t_s (dt since the last update) on the surface `s`.
  void plan(double t_s, double dt, const ControlReference& from, const SurfaceObservation& s, bool is_stable,
            bool in_contact);
  // A transfer from `from` at t_s to the pose at rest, limited by the max_* params (the speed also by
  // max_speed_m_s when > 0); knots every knot_dt_s up
  // to t_s + horizon_s.
  Trajectory transfer(const ControlReference& from, double t_s, const Pose& to, double max_speed_m_s = 0.0) const;
  // A slide or path: from `from` at t_s rejoining the moving state `target` at t_s + blend_s, then moving on
  // with `target`'s velocity (along `tangent_W` on the plane), knots to t_s + horizon_s.
  Trajectory glide(const ControlReference& from, double t_s, const Pose& rejoin, const Vector3& velocity_W) const;
  bool reached(const ControlReference& r, const Pose& target) const;

  VehicleModel vehicle_;
  SurfacePlannerParams params_;
  ContactLaw law_;
  std::vector<MissionStep> steps_;
  int step_ = 0;
  bool step_fresh_ = true;          // the current step has not had an update yet
  bool at_commanded_pose_ = false;  // approach: its commanded pose has been reached
  bool tare_taken_ = false;         // contact: its hold for the tare is over
  bool repeat_contact_ = false;     // contact: entered again from a measure step (no second tare)
  bool backing_off_ = false;        // contact: a repeat's way out to the stand-off before it goes in again
  double repeatStandoff_m() const;
  bool measurement_reported_ = false;
  int attempt_ = 0;         // measure: contacts at this point before the current one
  int out_of_contact_ = 0;  // measure: consecutive updates without contact
  void repeatOrSkip(double t_s, const std::string& why);
  std::optional<TareWindow> tare_request_;
  bool aborted_ = false;
  double step_start_s_ = 0.0;
  double last_update_s_ = 0.0;
  Trajectory trajectory_;
  std::vector<SurfaceObservation> history_;  // the last stable_updates valid observations
  SurfaceObservation last_good_;
  double lost_since_s_ = -1.0;  // [s] < 0: not lost
  bool retreating_after_loss_ = false;
  // slide / path progress
  double arc_s_m_ = 0.0;  // [m] along the surface since the step began
  Vector3 path_origin_W_ = Vector3::Zero();
  Vector3 path_u_W_ = Vector3::UnitX(), path_v_W_ = Vector3::UnitY();
  Pose hold_;
  unsigned long refusals_[static_cast<int>(Refusal::kCount)] = {};
  std::string last_event_;
};

}  // namespace omav_inspection
