# rope_pull_5, fast estimator (issue 13): Section VI-B, test 5 (Table III row "Rope pull 5"): stiff in all axes (multipliers 5).
# Schema: config/experiments/README.md. The pull profile is pinned by the issue, not tuned. The realistic run:
# the law itself, axis by axis on clean pulls, is checked by law_body_*.yaml.
name: rope_pull_5_fast
description: two 3 N m yaw pulls, then one 8 N rope pull along z_t (+x_b), with the fast estimator (issue 13)
paper: "yaw deviation reduced to 0.5 rad under 3 N m; < 0.1 m under 8 N"
scene: free_flight
arm_pitch_deg: 90.0          # [deg] phi_t
preset: rope_pull_5
estimation: external         # Vicon + IMU in the paper
estimator: fast              # controller.yaml wrench_estimator.configurations.fast (issue 13)
duration_s: 42.0             # [s] sim time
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
  sequence:                  # yaw_torque_nm: a rope along +y_b at the tip of torque / tool length (0.55 m),
                             # a torque about z_b at the reference pose that falls as the vehicle yields [N m]
    - {yaw_torque_nm: 3.0}
    - {yaw_torque_nm: 3.0}
    - {force_n: [8.0, 0.0, 0.0]}
checks:                      # asserted by the closed-loop test (schema: README.md); zero missed steps is implied
  - {quantity: "pulls[0].end_hold_yaw_rad", near: "pulls[0].law_end_hold_yaw_rad", rel_tol: 0.15,
     source: "law: end-of-hold yaw = tau_z / (I*_zz K~_r), within 15 % (issue 4)"}
  - {quantity: "pulls[1].end_hold_yaw_rad", near: "pulls[1].law_end_hold_yaw_rad", rel_tol: 0.15,
     source: "law: end-of-hold yaw = tau_z / (I*_zz K~_r), within 15 % (issue 4)"}
  - {quantity: "pulls[2].end_hold_along_pull_m", near: "pulls[2].law_end_hold_along_pull_m", rel_tol: 0.15,
     source: "law: end of hold = K~^-1 M~^-1 F, within 15 % (issue 4)"}
  - {quantity: "pulls[0].end_hold_estimate[5]", near: "pulls[0].end_hold_expected_estimate[5]", rel_tol: 0.05,
     source: "estimator: end-of-hold tz within 5 % of what it should see: ground truth + the model-error wrench (issues 4, 9)"}
  - {quantity: "pulls[1].end_hold_estimate[5]", near: "pulls[1].end_hold_expected_estimate[5]", rel_tol: 0.05,
     source: "estimator: end-of-hold tz within 5 % of what it should see: ground truth + the model-error wrench (issues 4, 9)"}
  - {quantity: "pulls[2].end_hold_estimate[0]", near: "pulls[2].end_hold_expected_estimate[0]", rel_tol: 0.05,
     source: "estimator: end-of-hold fx within 5 % of what it should see: ground truth + the model-error wrench (issues 4, 9)"}
  - {quantity: "pulls[0].peak_yaw_rad", le: 0.5, source: "paper VI-B test 5: yaw deviation reduced to 0.5 rad under 3 N m"}
  - {quantity: "pulls[1].peak_yaw_rad", le: 0.5, source: "paper VI-B test 5: yaw deviation reduced to 0.5 rad under 3 N m"}
  - {quantity: "pulls[2].peak_translation_m", lt: 0.1, source: "paper VI-B test 5: < 0.1 m under 8 N"}
