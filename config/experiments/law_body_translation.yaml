# Law check (issue 9), body frame, translation: clean body-fixed pulls at the tool tip along x_b, y_b and z_b,
# the compliant preset of rope pull 1 (m*_x = m*_y = 0.25 m, m*_z = I* = 1). The realistic plant (lags, thrust
# spread, servo dynamics, odometry latency, the airframe's model errors of config/plant.yaml) flies it: the
# model errors are a true wrench the estimator must report and the controller yields to, so the law is applied
# to the pull plus the model-error wrench, on EVERY axis — the unpulled ones included (z sags under the weight
# the model does not know; a y pull at the tip is also a yaw torque, a z pull a pitch torque).
# Schema: config/experiments/README.md.
name: law_body_translation
description: three clean 3-5 N pulls along x_b, y_b, -z_b at the tip; every axis against K~^-1 M~^-1 tau_e
paper: "Eq. (4) at rest: K~ x = M~^-1 tau_e per axis (Section IV-B)"
scene: free_flight
arm_pitch_deg: 90.0          # [deg] phi_t
preset: rope_pull_1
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
    - {force_n: [-5.0, 0.0, 0.0]}   # along the arm: no torque
    - {force_n: [0.0, 3.0, 0.0]}    # across it: also 1.65 N m about z_b
    - {force_n: [0.0, 0.0, -3.0]}   # down: also 1.65 N m about y_b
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
