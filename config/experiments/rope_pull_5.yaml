# Section VI-B, test 5 (Table III row "Rope pull 5"): stiff in all axes (multipliers 5).
# Schema: config/experiments/README.md. The pull profile is pinned by the issue, not tuned.
name: rope_pull_5
description: two 3 N m yaw pulls, then one 8 N pull along -x_b
paper: "yaw deviation reduced to 0.5 rad under 3 N m; < 0.1 m under 8 N"
scene: free_flight
arm_pitch_deg: 90.0          # [deg] phi_t
preset: rope_pull_5
estimation: external         # Vicon + IMU in the paper
duration_s: 38.0             # [s] sim time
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
  sequence:                  # at the tool tip, direction fixed in base_link; yaw_torque_nm: a pull along
                             # +y_b of torque / tool length (0.55 m), i.e. a torque about z_b [N m]
    - {yaw_torque_nm: 3.0}
    - {yaw_torque_nm: 3.0}
    - {force_n: [-8.0, 0.0, 0.0]}
checks:                      # asserted by the closed-loop test (schema: README.md); zero missed steps is implied
  - {quantity: "pulls[0].end_hold_yaw_rad", near: "pulls[0].law_end_hold_yaw_rad", rel_tol: 0.15,
     source: "law: end-of-hold yaw = tau_z / (I*_zz K~_r), within 15 % (issue 4)"}
  - {quantity: "pulls[1].end_hold_yaw_rad", near: "pulls[1].law_end_hold_yaw_rad", rel_tol: 0.15,
     source: "law: end-of-hold yaw = tau_z / (I*_zz K~_r), within 15 % (issue 4)"}
  - {quantity: "pulls[2].end_hold_along_pull_m", near: "pulls[2].law_end_hold_along_pull_m", rel_tol: 0.15,
     source: "law: end of hold = K~^-1 M~^-1 F, within 15 % (issue 4)"}
  - {quantity: "pulls[0].end_hold_estimate[5]", near: "pulls[0].end_hold_truth[5]", rel_tol: 0.05,
     source: "estimator: end-of-hold tz within 5 % of ground truth (issue 4)"}
  - {quantity: "pulls[1].end_hold_estimate[5]", near: "pulls[1].end_hold_truth[5]", rel_tol: 0.05,
     source: "estimator: end-of-hold tz within 5 % of ground truth (issue 4)"}
  - {quantity: "pulls[2].end_hold_estimate[0]", near: "pulls[2].end_hold_truth[0]", rel_tol: 0.05,
     source: "estimator: end-of-hold fx within 5 % of ground truth (issue 4)"}
  - {quantity: "pulls[0].peak_yaw_rad", le: 0.5, source: "paper VI-B test 5: yaw deviation reduced to 0.5 rad under 3 N m"}
  - {quantity: "pulls[1].peak_yaw_rad", le: 0.5, source: "paper VI-B test 5: yaw deviation reduced to 0.5 rad under 3 N m"}
  - {quantity: "pulls[2].peak_translation_m", lt: 0.1, source: "paper VI-B test 5: < 0.1 m under 8 N"}
