# rope_pull_3, fast estimator (issue 13): Section VI-B, test 3 (Table III row "Rope pull 3"): stiff in x_b, y_b (m* = 5).
# Schema: config/experiments/README.md. The pull profile is pinned by the issue, not tuned. The realistic run:
# the law itself, axis by axis on clean pulls, is checked by law_body_*.yaml.
name: rope_pull_3_fast
description: two 25 N rope pulls at the tool tip along z_t (+x_b), high apparent mass in x_b and y_b, with the fast estimator (issue 13)
paper: "positional movement < 0.3 m under 25 N"
scene: free_flight
arm_pitch_deg: 90.0          # [deg] phi_t
preset: rope_pull_3
estimation: external         # Vicon + IMU in the paper
estimator: fast              # controller.yaml wrench_estimator.configurations.fast (issue 13)
duration_s: 31.0             # [s] sim time
start: ground                # landed at the scene's start, rotors at idle; the controller's shaped take-off
measure_from_s: 6.0          # [s] take-off (0.75 m at <= 0.5 m/s, 2.8 s) has settled; estimate RMSE from here
reference:
  position_m: [0.0, 0.0, 1.0]  # [m] world, 1 m above the ground
  yaw_deg: 0.0
# plant: config/plant.yaml as it is — lags, delays, thrust spread, servo dynamics, odometry latency and the
# airframe's model errors all on (the paper names no model error for the rope pulls; a real vehicle has them)
pulls:
  first_pull_s: 8.0          # [s] after the take-off has settled
  ramp_s: 0.5                # [s] up and down
  hold_s: 5.0                # [s]
  rest_s: 5.0                # [s] after each pull
  rope: {length_m: 3.0, tremor_rms_n: 0.3}  # a person 3 m away along the pull, a hand's tremor (1-4 Hz)
  sequence:                  # [N] at the tool tip, in base_link at the reference pose: where the rope points.
                             # Along z_t, away from the body (the paper's figure: "along the z_t-axis"): a
                             # rope pulled from the tip toward the body (-x_b) is compressive and buckles the
                             # attitude loop once F L (13.8 N m/rad at 25 N) exceeds I* K~_r (5.5 N m/rad)
    - {force_n: [25.0, 0.0, 0.0]}
    - {force_n: [25.0, 0.0, 0.0]}
checks:                      # asserted by the closed-loop test (schema: README.md); zero missed steps is implied
  - {quantity: "pulls[*].end_hold_along_pull_m", near: "pulls[*].law_end_hold_along_pull_m", rel_tol: 0.15,
     source: "law: end of hold = K~^-1 M~^-1 F (Eq. 4 at rest), within 15 % (issue 4)"}
  - {quantity: "pulls[*].end_hold_estimate[0]", near: "pulls[*].end_hold_expected_estimate[0]", rel_tol: 0.05,
     source: "estimator: end-of-hold fx within 5 % of what it should see: ground truth + the model-error wrench (issues 4, 9)"}
  - {quantity: "pulls[*].peak_translation_m", lt: 0.3, source: "paper VI-B test 3: movement < 0.3 m under 25 N"}
