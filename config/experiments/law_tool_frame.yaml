# Law check (issue 9), tool frame: the ToF-servoing preset (Table III: m*_x = m*_y = 5 m, m*_z = 0.5 m, I* = 5 I,
# in the tool frame, phi_t = 30 deg), clean pulls at the tip along z_t and across it (x_t): the apparent inertia
# rotated into the tool frame must give displacements in the ratio x_z / x_x = m*_x / m*_z = 10 for equal
# forces, and the law per body axis is R_BT M~^-1 R_BT^T tau_e / K~. It starts in hover (the tip hangs below
# the landing gear at 30 deg, as the paper's pilot placed the vehicle). The realistic plant (lags, thrust
# spread, servo dynamics, odometry latency, the airframe's model errors of config/plant.yaml) flies it: the
# model errors are a true wrench the estimator must report and the controller yields to, so the law is applied
# to the pull plus the model-error wrench, on EVERY axis — the unpulled ones included (z sags under the weight
# the model does not know; a y pull at the tip is also a yaw torque, a z pull a pitch torque).
# Schema: config/experiments/README.md.
name: law_tool_frame
description: clean pulls along z_t, x_t and y_t at the tip, tool-frame preset; every axis against the law
paper: "Eq. (4) at rest: K~ x = M~^-1 tau_e per axis (Section IV-B)"
scene: free_flight
arm_pitch_deg: 30.0          # [deg] phi_t: the arm declined 30 deg from -z_b
preset: tof_servoing
estimation: external
duration_s: 37.0             # [s] sim time
reference:
  position_m: [0.0, 0.0, 1.0]  # [m] world
  yaw_deg: 0.0
start: hover                 # the tip hangs 0.48 m below O_b, under the landing gear: placed in hover
measure_from_s: 2.0          # [s] estimate RMSE from here
pulls:
  first_pull_s: 4.0          # [s]
  ramp_s: 0.5                # [s]
  hold_s: 5.0                # [s]
  rest_s: 5.0                # [s]
  sequence:                  # [N] at the tool tip (0.55 z_t), fixed in base_link; at phi_t = 30 deg
                             # z_t = (sin 30, 0, -cos 30) and x_t = y_t x z_t = (-cos 30, 0, -sin 30)
    - {force_n: [2.0, 0.0, -3.4641016]}   # 4 N along +z_t: no torque
    - {force_n: [-3.4641016, 0.0, -2.0]}  # 4 N along +x_t: also 2.2 N m about y_t
    - {force_n: [0.0, 2.0, 0.0]}          # 2 N along y_t = y_b: also roll and yaw torque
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
