# Section VI-B, test 4 (Table III row "Rope pull 4"): compliant in yaw (I*_zz = 0.25), stiff elsewhere.
# Schema: config/experiments/README.md. The pull profile is pinned by the issue, not tuned. The realistic run:
# the law itself, axis by axis on clean pulls, is checked by law_body_*.yaml.
name: rope_pull_4
description: three pulls perpendicular to the arm, 1 N m about z_b
paper: "rotational compliance in yaw; other axes rejected"
scene: free_flight
arm_pitch_deg: 90.0          # [deg] phi_t
preset: rope_pull_4
estimation: external         # Vicon + IMU in the paper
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
    - {yaw_torque_nm: 1.0}
    - {yaw_torque_nm: 1.0}
    - {yaw_torque_nm: 1.0}
checks:                      # asserted by the closed-loop test (schema: README.md); zero missed steps is implied
  - {quantity: "pulls[*].end_hold_yaw_rad", near: "pulls[*].law_end_hold_yaw_rad", rel_tol: 0.15,
     source: "law: end-of-hold yaw = tau_z / (I*_zz K~_r) (Eq. 4 at rest), within 15 % (issue 4)"}
  - {quantity: "pulls[*].end_hold_estimate[5]", near: "pulls[*].end_hold_expected_estimate[5]", rel_tol: 0.05,
     source: "estimator: end-of-hold tz within 5 % of what it should see: ground truth + the model-error wrench (issues 4, 9)"}
  - {quantity: "pulls[*].end_hold_yaw_rad", gt: {experiment: rope_pull_5, quantity: "pulls[0].end_hold_yaw_rad"},
     source: "paper VI-B test 4: rotational compliance in yaw: 1 N m on I*_zz = 0.25 yields more than test 5's 3 N m on 5"}
  - {quantity: "pulls[*].end_hold_displacement[3]", near: 0.0, abs_tol: 0.05,
     source: "paper VI-B test 4: torques about the remaining axes are rejected (roll within 0.05 rad)"}
  - {quantity: "pulls[*].end_hold_displacement[4]", near: 0.0, abs_tol: 0.05,
     source: "paper VI-B test 4: torques about the remaining axes are rejected (pitch within 0.05 rad)"}
  - {quantity: "pulls[*].peak_translation_m", lt: 0.05, source: "paper VI-B test 4: other axes rejected"}
