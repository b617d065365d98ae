# Robustness: twice the plant's command delay (8 ms) and +20 % mass, through a rope-pull-3-sized pull
# (25 N along -x_b) with the stiff preset. External estimation.
name: robust_delay_mass
description: command delay x2, +20 % mass, one 25 N pull along -x_b
paper: "(no paper number: stability margin of the chosen gains)"
scene: free_flight
arm_pitch_deg: 90.0
preset: rope_pull_5
estimation: external
duration_s: 30.0
start: ground                # landed, rotors at idle, shaped take-off
measure_from_s: 6.0          # [s] after the take-off
reference: {position_m: [0.0, 0.0, 1.0], yaw_deg: 0.0}
plant:
  model_errors: {com_offset_m: [0.0, 0.0, 0.0], mass_error: 0.20, inertia_error: 0.0, thrust_coefficient_error: 0.0}
  actuators: {command_delay_s: 0.008}
pulls:
  first_pull_s: 10.0
  ramp_s: 0.5
  hold_s: 5.0
  rest_s: 5.0
  sequence:
    - {force_n: [-25.0, 0.0, 0.0]}
checks:                      # asserted by the closed-loop test (schema: README.md); zero missed steps is implied
  - {quantity: "pulls[0].peak_translation_m", lt: 0.4, source: "issue 4: stable through a 25 N pull"}
  - {quantity: max_attitude_error_rad, lt: 0.1, source: "issue 4: stable through a 25 N pull"}
  - {quantity: longest_actuator_limit_s, le: 0.5, source: "issue 4: no rotor at a limit for more than 0.5 s"}
  - {quantity: "pulls[*].end_hold_estimate[0]", near: "pulls[*].end_hold_expected_estimate[0]", rel_tol: 0.05,
     source: "estimator: end-of-hold fx within 5 % of what it should see: ground truth + the model-error wrench (issues 4, 9)"}
