# Section VI-B, test 4 (Table III row "Rope pull 4"): compliant in yaw (I*_zz = 0.25), stiff elsewhere.
# Schema: config/experiments/README.md. The pull profile is pinned by the issue, not tuned.
name: rope_pull_4
description: three pulls perpendicular to the arm, 1 N m about z_b
paper: "rotational compliance in yaw; other axes rejected"
scene: free_flight
arm_pitch_deg: 90.0          # [deg] phi_t
preset: rope_pull_4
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
    - {yaw_torque_nm: 1.0}
    - {yaw_torque_nm: 1.0}
    - {yaw_torque_nm: 1.0}
checks:                      # asserted by the closed-loop test (schema: README.md); zero missed steps is implied
  - {quantity: "pulls[*].end_hold_yaw_rad", near: "pulls[*].law_end_hold_yaw_rad", rel_tol: 0.15,
     source: "law: end-of-hold yaw = tau_z / (I*_zz K~_r) (Eq. 4 at rest), within 15 % (issue 4)"}
  - {quantity: "pulls[*].end_hold_estimate[5]", near: "pulls[*].end_hold_truth[5]", rel_tol: 0.05,
     source: "estimator: end-of-hold tz within 5 % of ground truth (issue 4)"}
  - {quantity: "pulls[*].end_hold_yaw_rad", gt: 0.5, source: "paper VI-B test 4: the yaw yields to 1 N m (I*_zz = 0.25)"}
  - {quantity: "pulls[*].peak_translation_m", lt: 0.05, source: "paper VI-B test 4: other axes rejected"}
