// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>
#include <vector>

#include "omav_inspection/common/types.h"
#include "omav_inspection/common/vehicle_model.h"
#include "omav_inspection/experiments/checks.h"
#include "omav_inspection/experiments/contact_metrics.h"
#include "omav_inspection/planning/surface_planner.h"

namespace YAML {
class Node;
}

namespace omav_inspection {

// One pinned pull of an experiment (the paper's rope pull): a force at the tool tip. Trapezoid: ramp up, hold,
// ramp down. Two kinds:
// - body-fixed (no `rope:` in the file): the direction stays fixed in base_link, noise-free — the law checks;
// - a rope (`rope:`): a person pulling a rope tied at the tip from a point fixed in the world, rope_length_m
//   from the tip along force_B_n at the reference pose; the direction follows the rope as the vehicle moves and
//   yaws, the tension has a hand's tremor (tremor_rms_n at 1-4 Hz, seeded).
struct PullSpec {
  Vector3 force_B_n = Vector3::Zero();  // [N] at the tool tip, base_link (at the reference attitude for a rope)
  double yaw_torque_nm = 0.0;           // [N m] as written in the file (0 for force pulls); force = torque / arm
  bool rope = false;                    // true: pulled through a rope from a world-fixed anchor
  double rope_length_m = 0.0;           // [m] tip to the anchor at the reference pose
  double tremor_rms_n = 0.0;            // [N] RMS of the hand's tremor on the rope tension
  double start_s = 0.0;                 // [s] sim time the ramp starts
  double ramp_s = 0.5;                  // [s]
  double hold_s = 5.0;                  // [s]
  double holdEnd_s() const { return start_s + ramp_s + hold_s; }
  double end_s() const { return holdEnd_s() + ramp_s; }
};

// An experiment file (config/experiments/<name>.yaml): everything a run needs; a new experiment is a new
// file, never new code. Schema, with units, in config/experiments/README.md.
struct ExperimentSpec {
  std::string name;
  std::string description;
  std::string scene;                               // scene name (config/scenes/<scene>.yaml) or path
  std::string preset;                              // impedance preset name (config/impedance_presets.yaml)
  std::string estimation;                          // "external" | "onboard"
  std::string estimator = "paper";                 // the wrench estimator's K_I: a configuration of controller.yaml
  std::string analysis;                            // "" | "force_eval": the offline analysis of its results
  double arm_pitch_deg = 90.0;                     // [deg] phi_t
  double duration_s = 0.0;                         // [s] sim time of the run
  Vector3 reference_position_W = Vector3::Zero();  // [m] pose held by the controller
  double reference_yaw_rad = 0.0;                  // [rad]
  // How the run starts: on the ground at the scene's start (x, y, yaw), rotors at idle, then the controller's
  // shaped take-off to `reference`; or in hover at the scene's start, rotors at hover speed (phi_t = 30 deg: the
  // tip hangs below the landing gear, so the paper's pilot placed the vehicle in the air).
  enum class Start { kHover, kGround };
  Start start = Start::kHover;
  double measure_from_s = 0.0;  // [s] start of the measured window (after take-off has settled): estimate RMSE
  std::vector<PullSpec> pulls;
  // The surface planner's mission (`mission:`, planning/mission.h), empty for none, and the same steps as YAML
  // text for the planner's ~mission_yaml; its first update at mission_start_s.
  std::vector<MissionStep> mission;
  std::string mission_yaml;
  double mission_start_s = 1.0;  // [s]
  // `evaluation:` of a contact experiment: the surface's true normal (out of it, toward the vehicle) and the
  // drawing's origin on it, what the recorder measures the path step's drawing and attitude against.
  bool has_evaluation = false;
  Vector3 surface_normal_W = -Vector3::UnitX();
  Vector3 drawing_origin_W = Vector3::Zero();  // [m]
  // or, `evaluation: {surface_cylinder: {axis_point_m, axis_direction, radius_m}}`: a curved surface (the vault),
  // what the recorder measures the slide step's line and z_t against (experiments/contact_metrics.h)
  bool has_servoing_evaluation = false;
  SurfaceCylinder surface_cylinder;
  // or, `evaluation: {ndt: {surface_normal, points: [{position_m: [x, y, z]}, ...]}}`: the NDT mission's points
  // as placed on the face (the k-th entry is the k-th measure step's), what the recorder measures the readings'
  // positions, forces and classes against (experiments/ndt_metrics.h); surface_normal into surface_normal_W
  bool has_ndt_evaluation = false;
  std::vector<Vector3> ndt_points_W;  // [m]
  // `rotor_failure:` (issue 16): rotor 2 g + r stops at at_s (the plant spins it down with the rotor time
  // constant) and the stack is told at declared_at_s >= at_s (the allocator's ~declared_failure_*, standing in
  // for ESC telemetry and its detection delay). The recorder's rotor_failure metrics cover [at_s, at_s +
  // window_s]; an estimate error beyond large_force_n there is the failure mistaken for an external force.
  struct RotorFailure {
    int rotor = -1;              // -1: none
    double at_s = 0.0;           // [s] sim time
    double declared_at_s = 0.0;  // [s] sim time
    double window_s = 3.0;       // [s]
    double large_force_n = 1.0;  // [N]
  } rotor_failure;
  std::vector<Check> checks;  // what the closed-loop test asserts on the results (besides universalChecks())
};

// Reads an experiment; `name_or_path` is a file path or a name looked up in `experiments_dir`. Pull starts are
// laid out from `first_pull_s`, each pull followed by `rest_s`; a yaw-torque pull becomes a tip force along
// +y_b of torque / tool_length_m. Every missing or malformed key is reported in one std::invalid_argument
// naming the file.
ExperimentSpec loadExperiment(const std::string& name_or_path, const std::string& experiments_dir,
                              double tool_length_m);
ExperimentSpec experimentFromYaml(const YAML::Node& root, const std::string& source, double tool_length_m);

// The world point a rope pull is pulled from: rope_length_m beyond the tool tip along the pull's direction, both
// taken at the experiment's reference pose (the person stands where the pull points when the vehicle holds it).
Vector3 ropeAnchor_W(const ExperimentSpec& spec, const PullSpec& pull, const VehicleModel& vehicle);

// Throws std::invalid_argument (naming both, in degrees) unless the experiment's arm_pitch_deg is the vehicle's
// arm within 0.5 deg: the plant and the recorder must fly the arm the stack was given.
void checkArmPitch(const ExperimentSpec& spec, const VehicleModel& vehicle);

// The `plant:` section of the experiment file (model errors, delays) as YAML text, "" when absent; merged over
// config/plant.yaml by the plant.
std::string experimentPlantOverrides(const std::string& name_or_path, const std::string& experiments_dir);

}  // namespace omav_inspection
