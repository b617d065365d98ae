# Law check (issue 9), body frame, rotation: the preset of rope pull 4 (m* = 5 m, I*_xx = I*_yy = 5 I,
# I*_zz = 0.25 I: compliant in yaw only), clean body-fixed pulls at the tool tip: a yaw torque, a pull along the
# arm and one down (pitch). Roll is exercised by the model errors' COM torque here and by law_tool_frame's y pull. The realistic plant (lags, thrust
# spread, servo dynamics, odometry latency, the airframe's model errors of config/plant.yaml) flies it: the
# model errors are a true wrench the estimator must report and the controller yields to, so the law is applied
# to the pull plus the model-error wrench, on EVERY axis — the unpulled ones included (z sags under the weight
# the model does not know; a y pull at the tip is also a yaw torque, a z pull a pitch torque).
# Schema: config/experiments/README.md.
name: law_body_rotation
description: clean yaw, axial and vertical pulls at the tip, compliant yaw; every axis against the law
paper: "Eq. (4) at rest: K~ x = M~^-1 tau_e per axis (Section IV-B)"
scene: free_flight
arm_pitch_deg: 90.0          # [deg] phi_t
preset: rope_pull_4
estimation: external
duration_s: 41.0             # [s] sim time
start: ground                # landed at the scene's start, rotors at idle; the controller's shaped take-off
measure_from_s: 6.0          # [s] take-off (0.75 m at <= 0.5 m/s, 2.8 s) has settled; estimate RMSE from here
reference:
  position_m: [0.0, 0.0, 1.0]  # [m] world
  yaw_deg: 0.0
pulls:
  first_pull_s: 8.0          # [s] after the take-off has settled
  ramp_s: 0.5                # [s]
  hold_s: 5.0                # [s]
  rest_s: 5.0                # [s]
  sequence:                  # [N] at the tool tip (0.55 x_b), fixed in base_link
    - {yaw_torque_nm: 1.0}          # 1.82 N along +y_b: 1 N m about z_b
    - {force_n: [-8.0, 0.0, 0.0]}   # along the arm: no torque (stiff in translation)
    - {force_n: [0.0, 0.0, -8.0]}   # down: 4.4 N m about y_b (stiff in pitch)
checks:                      # asserted by the closed-loop test (schema: README.md); zero missed steps is implied
  - {quantity: "pulls[*].end_hold_displacement[0]", near: "pulls[*].law_end_hold_displacement[0]", rel_tol: 0.15, abs_tol: 0.005,
     source: "law x_b: F / (m* K~), within 15 % (+ 5 mm noise floor) (issue 9)"}
  - {quantity: "pulls[*].end_hold_displacement[1]", near: "pulls[*].law_end_hold_displacement[1]", rel_tol: 0.15, abs_tol: 0.005,
     source: "law y_b: F / (m* K~), within 15 % (+ 5 mm) (issue 9)"}
  - {quantity: "pulls[*].end_hold_displacement[2]", near: "pulls[*].law_end_hold_displacement[2]", rel_tol: 0.15, abs_tol: 0.005,
     source: "law z_b: F / (m* K~), within 15 % (+ 5 mm) (issue 9)"}
  - {quantity: "pulls[*].end_hold_displacement[3]", near: "pulls[*].law_end_hold_displacement[3]", rel_tol: 0.15, abs_tol: 0.01,
     source: "law roll: tau / (I* K~_r), within 15 % (+ 0.01 rad) (issue 9)"}
  - {quantity: "pulls[*].end_hold_displacement[4]", near: "pulls[*].law_end_hold_displacement[4]", rel_tol: 0.15, abs_tol: 0.01,
     source: "law pitch: tau / (I* K~_r), within 15 % (+ 0.01 rad) (issue 9)"}
  - {quantity: "pulls[*].end_hold_displacement[5]", near: "pulls[*].law_end_hold_displacement[5]", rel_tol: 0.15, abs_tol: 0.01,
     source: "law yaw: tau / (I* K~_r), within 15 % (+ 0.01 rad) (issue 9)"}
  - {quantity: "pulls[*].end_hold_estimate[0]", near: "pulls[*].end_hold_expected_estimate[0]", rel_tol: 0.05, abs_tol: 0.15,
     source: "estimator fx: ground truth + model-error wrench, within 5 % + 0.15 N (issue 9)"}
  - {quantity: "pulls[*].end_hold_estimate[1]", near: "pulls[*].end_hold_expected_estimate[1]", rel_tol: 0.05, abs_tol: 0.15,
     source: "estimator fy, within 5 % + 0.15 N (issue 9)"}
  - {quantity: "pulls[*].end_hold_estimate[2]", near: "pulls[*].end_hold_expected_estimate[2]", rel_tol: 0.05, abs_tol: 0.15,
     source: "estimator fz, within 5 % + 0.15 N (issue 9)"}
  - {quantity: "pulls[*].end_hold_estimate[3]", near: "pulls[*].end_hold_expected_estimate[3]", rel_tol: 0.05, abs_tol: 0.05,
     source: "estimator tx, within 5 % + 0.05 N m (issue 9)"}
  - {quantity: "pulls[*].end_hold_estimate[4]", near: "pulls[*].end_hold_expected_estimate[4]", rel_tol: 0.05, abs_tol: 0.05,
     source: "estimator ty, within 5 % + 0.05 N m (issue 9)"}
  - {quantity: "pulls[*].end_hold_estimate[5]", near: "pulls[*].end_hold_expected_estimate[5]", rel_tol: 0.05, abs_tol: 0.05,
     source: "estimator tz, within 5 % + 0.05 N m (issue 9)"}
