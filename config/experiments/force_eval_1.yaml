name: force_eval_1
description: >
  Section VI-F, the first contact event against the force sensor wall (WIP, issue 13): onboard estimation, the
  realistic plant (CoM offset on), preset force_eval_1 (m*_z 0.25); the set point 0.6 m behind the wall
  (m*_z K~_z d = 0.25 x 72 N/m x 0.6 m = 10.8 N). Pinned timing: 5 s hover, the approach, 10 s in contact, the
  retreat, 5 s hover.
paper: "VI-F: force estimate RMSE fx 1.62, fy 0.91, fz 0.93 N against the wall's force sensor"
scene: force_wall
arm_pitch_deg: 90.0
preset: force_eval_1
estimation: onboard
duration_s: 42.0
start: hover
reference: {position_m: [0.0, 0.0, 1.2], yaw_deg: 0.0}
mission_start_s: 1.0
mission:
  - {step: dwell, duration_s: 5.0}
  - {step: approach, position_m: [0.25, 0.0, 1.2], yaw_deg: 0.0, standoff_m: 0.1}
  - {step: contact, depth_m: 0.6, speed_m_s: 0.1}
  - {step: dwell, duration_s: 10.0}
  - {step: retreat, standoff_m: 0.2}
  - {step: dwell, duration_s: 5.0}
checks:
  - {quantity: "mission.done", eq: 1, source: "the mission ends: hover, approach, contact, 10 s, retreat, hover"}
