# Section VI-B, test 2 (Table III row "Rope pull 2"): more compliant in x_b, y_b (m* = 0.1).
# Schema: config/experiments/README.md. The pull profile is pinned by the issue, not tuned.
name: rope_pull_2
description: two 3 N pulls at the tool tip along -x_b, compliant apparent mass in x_b and y_b
paper: "larger movement than test 1 under a smaller force"
scene: free_flight
arm_pitch_deg: 90.0          # [deg] phi_t
preset: rope_pull_2
estimation: external         # Vicon + IMU in the paper
duration_s: 27.0             # [s] sim time
reference:
  position_m: [0.0, 0.0, 1.0]  # [m] world, 1 m above the ground
  yaw_deg: 0.0
plant:                       # overrides of config/plant.yaml: no model errors in the rope pulls
  model_errors: {com_offset_m: [0.0, 0.0, 0.0], mass_error: 0.0, inertia_error: 0.0, thrust_coefficient_error: 0.0}
pulls:
  first_pull_s: 4.0          # [s] settle first
  ramp_s: 0.5                # [s] up and down
  hold_s: 5.0                # [s]
  rest_s: 5.0                # [s] after each pull
  sequence:                  # force at the tool tip, direction fixed in base_link [N]
    - {force_n: [-3.0, 0.0, 0.0]}
    - {force_n: [-3.0, 0.0, 0.0]}
checks:                      # asserted by the closed-loop test (schema: README.md); zero missed steps is implied
  - {quantity: "pulls[*].end_hold_along_pull_m", near: "pulls[*].law_end_hold_along_pull_m", rel_tol: 0.15,
     source: "law: end of hold = K~^-1 M~^-1 F (Eq. 4 at rest), within 15 % (issue 4)"}
  - {quantity: "pulls[*].end_hold_estimate[0]", near: "pulls[*].end_hold_truth[0]", rel_tol: 0.05,
     source: "estimator: end-of-hold fx within 5 % of ground truth (issue 4)"}
  - {quantity: "pulls[*].end_hold_along_pull_m", gt: {experiment: rope_pull_1, quantity: "pulls[*].end_hold_along_pull_m"},
     source: "paper VI-B test 2: larger movement than test 1 under a smaller force (3 N vs 5 N)"}
