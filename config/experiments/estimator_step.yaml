# Estimator check (issue: closed loop): a 10 N step (no ramp) at the tool tip along -x_b; the estimate must
# reach 63 % of the ground truth after 1/K_I = 1 s (Eq. 3).
name: estimator_step
description: one 10 N step pull along -x_b, stiff preset
paper: "first-order low-pass estimate of the external wrench, Eq. (3)"
scene: free_flight
arm_pitch_deg: 90.0
preset: rope_pull_5
estimation: external
duration_s: 16.0
start: ground                # landed, rotors at idle, shaped take-off
measure_from_s: 6.0          # [s] after the take-off
reference: {position_m: [0.0, 0.0, 1.0], yaw_deg: 0.0}
pulls:
  first_pull_s: 8.0
  ramp_s: 0.0                # [s] a step
  hold_s: 6.0
  rest_s: 1.0
  sequence:
    - {force_n: [-10.0, 0.0, 0.0]}
checks:                      # asserted by the closed-loop test (schema: README.md); zero missed steps is implied
  - {quantity: {column: est_fx, divided_by: gt_fx, at_s: 9.0}, near: 0.6321206, rel_tol: 0.15,
     source: "Eq. (3): 1 - 1/e of the step after 1/K_I = 1 s (step at 8 s), within 15 %"}
  - {quantity: "pulls[*].end_hold_estimate[0]", near: "pulls[*].end_hold_expected_estimate[0]", rel_tol: 0.05,
     source: "estimator: end-of-hold fx within 5 % of what it should see: ground truth + the model-error wrench (issues 4, 9)"}
