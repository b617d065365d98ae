// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "omav_inspection/common/types.h"
#include "omav_inspection/common/vehicle_model.h"
#include "omav_inspection/sim/odometry_noise.h"
#include "omav_inspection/sim/plant_params.h"
#include "omav_inspection/sim/scene.h"
#include "omav_inspection/sim/tilt_servo.h"

namespace omav_inspection {

// An external push on the vehicle with a trapezoid profile: 0 before start_s, linear ramp to full over ramp_s,
// hold for hold_s, linear ramp back to 0 over ramp_s. Applied at the tool tip or at point_B (base_link).
// kBody: force/torque fixed in base_link (turns with the vehicle); kWorld: fixed in world.
// kRope: a rope held by a person at anchor_W pulls the tool tip toward the anchor: the force acts at the tip
// along (anchor_W - tip_W) / |anchor_W - tip_W|, so it turns as the vehicle moves and yaws; its magnitude is
//   scale(t) * max(0, tension_n + tremor(t))   (a rope cannot push),
// tremor(t) = a sum_k sin(2 pi f_k t + phi_k), k = 1..3, the hand's tremor: f_k uniform in
// [tremor_min_hz, tremor_max_hz] (redrawn until no two are closer than 1/8 of the band, so they do not beat
// slower than that), phi_k uniform in [0, 2 pi), both drawn from tremor_seed when the disturbance is added;
// a = tremor_rms_n sqrt(2/3), so the RMS of the tremor is tremor_rms_n (over 10 s in a 1-4 Hz band: within ~9 %). Zero
// while the tip is within kRopeMinLength_m of the anchor. force, torque, at_tool_tip and point_B are not used by a
// rope.
struct Disturbance {
  enum Frame { kBody, kWorld, kRope };
  Vector3 force = Vector3::Zero();    // [N] full-scale force in `frame`
  Vector3 torque = Vector3::Zero();   // [N m] full-scale pure torque in `frame`
  bool at_tool_tip = false;           // true: applied at toolTip_B(), point_B ignored
  Vector3 point_B = Vector3::Zero();  // [m] application point in base_link
  Frame frame = kWorld;
  double start_s = 0.0;  // [s] absolute sim time
  double ramp_s = 0.0;   // [s] ramp up and ramp down duration each (0: step)
  double hold_s = 0.0;   // [s] time at full scale
  // kRope only
  Vector3 anchor_W = Vector3::Zero();  // [m] where the person holds the rope, world
  double tension_n = 0.0;              // [N] steady rope tension at full scale, >= 0
  double tremor_rms_n = 0.0;           // [N] RMS of the hand tremor on the tension, >= 0
  double tremor_min_hz = 1.0;          // [Hz] tremor frequency band, 0 < min <= max
  double tremor_max_hz = 4.0;          // [Hz]
  std::uint64_t tremor_seed = 1;       // [-] draws the tremor's frequencies and phases

  double scale(double t_s) const;  // [-] profile value in [0, 1] at sim time t_s
};

constexpr double kRopeMinLength_m = 0.01;  // [m] tip closer to the anchor: no rope force
constexpr int kRopeTremorComponents = 3;   // [-] sinusoids of the hand tremor

// Tilts 0 and every rotor at sqrt(m g / (12 k_f)) with the vehicle's nominal values: the open-loop hover.
ActuatorState nominalHoverCommand(const VehicleModel& vehicle);

// MuJoCo plant of the hexarotor: stands in for the real vehicle, its drivers and sensors. MuJoCo integrates the
// rigid-body dynamics of Eq. (1), M v' + C v + g = tau_a + tau_e, without the paper's simplifications: rotor
// transients, tilt servo dynamics, command delay, COM offset, mass/inertia/thrust errors, per-rotor thrust spread
// and coaxial loss are all in the plant; externalWrench_B() is the tau_e of Eq. (1).
// Per physics step (dt = physics_dt_s): the command queued command_delay_s ago becomes active; rotor speeds
// follow it first order (exact discretisation exp(-dt/tau)); tilts follow it through the servo model of
// sim/tilt_servo.h (second order of tilt_bandwidth_hz / tilt_damping_ratio with a deadband, rate limit, travel;
// bandwidth 0: the pure rate limit); each rotor's thrust k_i w^2 (k_i: thrustCoefficients(), see
// PlantParams::rotorThrustCoefficients) along its tilted axis d_g at rotorPosition_B and its drag torque
// -s k_d w^2 d_g (the vehicle's k_d), body drag on the air-relative velocity, wind and the active disturbances are
// applied with mj_applyFT; then MuJoCo integrates (mj_step1 / mj_step2, Euler).
// Odometry reports base_link (O_b), which sits com_offset_m away from the true COM.
// Not thread safe; no allocation, clock reads or logging in step()/measureOdometry()/queries.
class PlantSim {
 public:
  static constexpr int kMaxDisturbances = 16;

  // Throws std::invalid_argument on invalid params (PlantParams::validateFor) or a model MuJoCo refuses.
  // Ends in reset(scene start, nominal hover).
  PlantSim(const VehicleModel& vehicle, const PlantParams& params, const Scene& scene);
  ~PlantSim();
  PlantSim(const PlantSim&) = delete;
  PlantSim& operator=(const PlantSim&) = delete;

  // Places O_b at position_W (level, yaw_rad), at rest, with the actuators at `actuators` (clamped) and that
  // also the active command; time 0; clears disturbances and the delay queue; re-seeds the noise.
  void reset(const Vector3& position_W, double yaw_rad, const ActuatorState& actuators);

  // A command that arrives now; active after command_delay_s (whole physics steps). Rotor speeds are clamped
  // to [w_min, w_max], tilts to the travel limits. A later command for the same step replaces the earlier.
  void setCommand(const ActuatorState& command);

  // Integrates whole physics steps up to time() + duration_s (remainders carry over to the next call).
  void step(double duration_s);
  double time() const;  // [s] sim time
  double physicsDt() const { return dt_s_; }
  long stepCount() const { return step_count_; }

  OdometrySample groundTruth() const;  // exact base_link pose and body twist at time()
  OdometrySample measureOdometry();    // groundTruth + estimator noise, advances noise by 1/odometry_rate

  // Returns its id; throws std::invalid_argument on non-finite values, negative times, an unknown frame or (any
  // kind) negative rope values / an empty tremor band, std::length_error beyond kMaxDisturbances. A rope's tremor
  // frequencies and phases are drawn here. Cleared by reset().
  int addDisturbance(const Disturbance& d);
  void clearDisturbances();
  Wrench disturbanceWrench_B() const;  // active disturbances at O_b in base_link, as applied in the last step
  // [N] world force of disturbance `id` as applied in the last step (zero if inactive or no such id).
  Vector3 disturbanceForce_W(int id) const;
  // [N] rope `id`'s tension at sim time t_s: scale(t) max(0, tension_n + tremor(t)), before the kRopeMinLength_m
  // cut-off (0 if `id` is not a rope).
  double ropeTension_n(int id, double t_s) const;

  // Contact force [N] and torque [N m] on the tool tip geom, in the tool frame, about the tip sphere centre:
  // the paper's 6-axis force sensor. From the last step's contacts.
  Wrench contactWrench_T() const;
  // [N] The force the vehicle applies to the scene surface `surface_geom` (surfaceGeomId) in world: what a force
  // sensor mounting that surface measures (the contacts' normal force and the plant's Coulomb friction there,
  // the reaction of what the vehicle feels from it). From the last step's contacts.
  Vector3 forceOnSurface_W(int surface_geom) const;
  // The MuJoCo geom of the scene surface named `name` (SceneSurface::name); throws std::invalid_argument if the
  // scene has none of that name.
  int surfaceGeomId(const std::string& name) const;
  // Everything external at O_b in base_link, as applied in the last step: disturbances + all contacts on the
  // vehicle + body drag and wind. This is what the momentum-based estimator should find.
  Wrench externalWrench_B() const;
  // Rotor thrusts and drag torques at O_b in base_link, summed from the per-rotor world forces the plant applies
  // for the current actuator state and pose.
  Wrench actuatorWrench_B() const;
  // What the stack's model (vehicle.yaml) does not know, at O_b in base_link, for the current pose and ACTUAL
  // actuator state: the wrench a momentum observer built on that model reports as external in steady flight,
  // on top of externalWrench_B():
  //  gravity:   f = -mass_error m g R^T e_z, tau = com_offset x (-(1 + mass_error) m g R^T e_z)
  //             (the plant's weight acts at its true COM, the model's m g at O_b);
  //  actuators: sum_i (k_i - k_f) w_i^2 d_g, tau = sum_i p_i x (k_i - k_f) w_i^2 d_g (plant's per-rotor thrust
  //             coefficients minus the vehicle's, same speeds and tilts; the drag coefficient is the vehicle's
  //             in both, so drag torques cancel).
  // Inertia errors (and the COM offset's effect on rotation) add no static wrench: they act only through the
  // angular velocity and acceleration, so they are not in here. Neither are rotor lag, delay and servo dynamics
  // (the actual state is used).
  Wrench modelErrorWrench_B() const;
  // [N/(rad/s)^2] the plant's true thrust coefficient per rotor (index 2 g + r), fixed at construction.
  const std::array<double, kNumRotors>& thrustCoefficients() const { return thrust_coefficient_; }
  const TiltAngles& tiltRates_rad_s() const { return servos_.rate_rad_s(); }  // [rad/s] actual servo rates

  // A rotor failure (index 2 g + r): from sim time at_s on, the rotor ignores its command and its speed decays
  // with the rotor time constant to 0 (its thrust with half of it); at_s <= time() fails it now. Throws
  // std::invalid_argument for an index outside [0, 12) or a non-finite time. Cleared by reset().
  void failRotor(int rotor, double at_s);
  void restoreRotor(int rotor);       // follows its command again (throws like failRotor)
  bool rotorFailed(int rotor) const;  // at time()

  ActuatorState actuatorState() const { return actual_; }  // real rotor speeds and tilts
  const ActuatorState& activeCommand() const { return active_; }
  const VehicleModel& vehicle() const { return vehicle_; }
  const PlantParams& params() const { return params_; }
  // MuJoCo's count of bad accelerations since reset (it resets the state when it diverges): 0 in a sane run.
  int instabilityCount() const { return d_->warning[mjWARN_BADQACC].number; }

  // For the ToF camera and inspection: MuJoCo model/data and ids.
  const mjModel* model() const { return m_; }
  const mjData* data() const { return d_; }
  int vehicleBodyId() const { return body_id_; }
  // World pose of the ToF camera (position tofPosition_B, orientation R_BT) at time().
  void tofPose_W(Vector3& p_WC, Matrix3& R_WC) const;

 private:
  struct RotorLoads {  // per-rotor forces in world, as applied
    std::array<Vector3, kNumRotors> force_W;
    std::array<Vector3, kNumRotors> torque_W;
    std::array<Vector3, kNumRotors> point_W;
  };
  struct RopeTremor {  // drawn in addDisturbance
    std::array<double, kRopeTremorComponents> omega_rad_s{}, phase_rad{};
    double amplitude_n = 0.0;  // [N] of each sinusoid
  };
  struct SurfaceFriction {  // the plant's Coulomb friction at one vehicle-surface contact, world frame
    Vector3 point_W = Vector3::Zero();
    Vector3 force_W = Vector3::Zero();  // [N] on the vehicle
    bool on_tip = false;
    int surface_geom = -1;  // the scene geom the vehicle touches
  };
  static constexpr int kMaxFrictionContacts = 16;
  struct QueuedCommand {
    long activation_step = 0;
    ActuatorState command;
  };

  static void drawTremor(const Disturbance& d, RopeTremor& tremor);
  void physicsStep();
  void activateDueCommands();
  void updateActuators();
  void computeRotorLoads(const Vector3& p_WB, const Matrix3& R_WB, RotorLoads& loads) const;
  void applyLoads(const Vector3& p_WB, const Matrix3& R_WB);
  void computeSurfaceFriction();
  Wrench contactWrenchAt_W(const Vector3& point_W, bool tip_only) const;  // on the vehicle (tip geom only)
  ActuatorState clampCommand(const ActuatorState& c) const;
  Vector3 bodyPosition_W() const;
  Matrix3 bodyRotation_W() const;

  VehicleModel vehicle_;
  PlantParams params_;
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  int body_id_ = -1;
  int tip_geom_id_ = -1;
  double dt_s_ = 0.0005;
  std::array<double, kNumRotors> thrust_coefficient_{};  // [N/(rad/s)^2] the plant's true k_i per rotor
  double rotor_alpha_ = 0.0;                             // [-] 1 - exp(-dt/tau)
  std::array<double, kNumRotors> rotor_fails_at_s_{};    // [s] sim time each rotor fails (+inf: healthy)
  TiltServos servos_;
  long delay_steps_ = 0;
  long step_count_ = 0;
  double target_time_s_ = 0.0;
  ActuatorState actual_, active_;
  std::vector<QueuedCommand> queue_;  // ring buffer, capacity delay_steps_ + 2
  std::size_t queue_head_ = 0, queue_len_ = 0;
  std::array<Disturbance, kMaxDisturbances> disturbances_;
  std::array<RopeTremor, kMaxDisturbances> tremors_;
  std::array<Vector3, kMaxDisturbances> applied_force_W_;  // [N] last step's force of each disturbance
  int num_disturbances_ = 0;
  RotorLoads loads_;
  // last step's applied external loads about O_b, world frame, and the rotation they were applied with
  Wrench disturbance_W_ = Wrench::Zero();
  Wrench drag_W_ = Wrench::Zero();
  Matrix3 R_WB_applied_ = Matrix3::Identity();
  OdometryNoise noise_;
  std::vector<double> surface_friction_;  // [-] per geom id: the scene surface's coefficient, < 0 for others
  // computed after each step from its contacts, applied during the next (next_), and what the last step applied
  std::array<SurfaceFriction, kMaxFrictionContacts> friction_next_{}, friction_applied_{};
  int num_friction_next_ = 0, num_friction_applied_ = 0;
};

}  // namespace omav_inspection
