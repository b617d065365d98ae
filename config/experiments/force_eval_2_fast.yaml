# force_eval_2_fast: Section VI-F (issue 13). Schema: README.md.
name: force_eval_2_fast
description: >
  Section VI-F, the second contact event, with the fast estimator (controller.yaml
  wrench_estimator.configurations.fast, the K_I sweep's: scripts/estimator_sweep.py): onboard estimation, the
  realistic plant (CoM offset, mass, thrust and actuator errors on), preset force_eval_2 (m*_z 2.0), phi_t = 90
  deg. A trajectory along x_W into and out of contact with the force sensor wall (config/scenes/force_wall.yaml,
  face at x = 1.0 m): 10 s of hover before the mission (ten time constants of K_I = 1: the window starts
  converged), then 5 s hover, the approach to a 0.2 m stand-off (the compliant axis sits model error / (m*_z K~_z)
  = 0.11 m closer until the tare), a 2 s tare, in at 0.1 m/s to the set point 0.075 m behind the wall (m*_z K~_z d
  = 2.0 x 72 N/m x 0.075 m = 10.8 N, the same push; 0.6 m would ask 86 N, beyond the 55 N the allocation can add
  along x_b in hover: allocation/force_envelope.h), 10 s in contact, the retreat, 5 s hover. scripts/force_eval.py
  compares the estimate with the sensor filtered as the paper did.
paper: "VI-F, Table IV: force estimate RMSE fx 1.62, fy 0.91, fz 0.93 N against the wall's force sensor"
scene: force_wall
arm_pitch_deg: 90.0
preset: force_eval_2
estimation: onboard
estimator: fast
analysis: force_eval             # scripts/force_eval.py: adds force_eval: to the results (run by the test, make demo)
duration_s: 62.0
start: hover
reference: {position_m: [0.0, 0.0, 1.2], yaw_deg: 0.0}
mission_start_s: 10.0
mission:                         # base_link at x = 0.25 m: the tip 0.18 m from the face
  - {step: dwell, duration_s: 5.0}
  - {step: approach, position_m: [0.25, 0.0, 1.2], yaw_deg: 0.0, standoff_m: 0.2}
  - {step: contact, depth_m: 0.075, speed_m_s: 0.1, tare_s: 2.0}
  - {step: dwell, duration_s: 10.0}
  - {step: retreat, standoff_m: 0.2}
  - {step: dwell, duration_s: 5.0}
checks:                          # the paper's figures are printed beside ours by the analysis
  - {quantity: "mission.done", eq: 1, source: "the mission ends: hover, approach, tare, contact, 10 s, retreat, hover"}
  - {quantity: "force_eval.hold_sensor_n[0]", near: 10.8, rel_tol: 0.1, abs_tol: 1.44,
     source: "law: the wall sees m*_z K~_z d = 10.8 N at rest in contact (the sensor, filtered), within 10 % + 144 N/m x 1 cm (the set point is placed from the ToF surface)"}
  - {quantity: "force_eval.hover_std_n[*]", le: 0.3, source: "issue 13: hover estimate std <= 0.3 N per force axis"}
  - {quantity: "force_eval.rmse_n[0]", le: {experiment: force_eval_2, quantity: "force_eval.rmse_n[0]", times: 0.5},
     source: "issue 13: on the contact axis at most half of the K_I = 1 RMSE on the same mission (measured 0.39 N)"}
  - {quantity: "force_eval.rmse_n[1]", lt: 0.62,
     source: "measured 0.35 N (seed 1) + 50 % + 0.1 N (runs of one file differ by up to 35 % on a small axis: the ToF path, ARCHITECTURE); paper Table IV fy 0.91 N"}
  - {quantity: "force_eval.rmse_n[2]", lt: 0.64,
     source: "measured 0.36 N (seed 1) + 50 % + 0.1 N (runs of one file differ by up to 35 % on a small axis: the ToF path, ARCHITECTURE); paper Table IV fz 0.93 N"}
