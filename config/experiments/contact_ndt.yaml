name: contact_ndt
description: >
  Section VI-E, NDT on the concrete block: external estimation, the realistic plant (CoM offset, mass, thrust
  and actuator errors), phi_t = 90 deg. Nine points 5 cm apart along the block's face (y = -0.20 .. +0.20 m at
  z = 1.2 m): at each the planner approaches, goes into contact with the set point 10 cm behind the surface (the
  first contact after a 1 s tare at the stand-off), holds the contact until the NDT sensor's reading is accepted
  (in contact for 2 s by the contact detector, the tip at the surface by the ToF: planning/ndt_gate.h), releases
  and moves on. The scene's corrosion spot lies between
  points 2 and 3 (config/scenes/concrete_block.yaml), where the paper found it.
paper: "VI-E: 9 points at 5 cm, about 1.8 N in contact, corrosion at points 2 and 3"
scene: concrete_block
arm_pitch_deg: 90.0
preset: contact_ndt
estimation: external
duration_s: 110.0
start: hover
reference: {position_m: [0.0, 0.0, 1.2], yaw_deg: 0.0}   # the hold pose until the mission's first update
mission_start_s: 1.0
mission:                         # planning/mission.h; base_link at x = 0.25 m puts the tip 0.18 m from the face
  # point 1: y = -0.20 m
  - {step: approach, position_m: [0.25, -0.20, 1.2], yaw_deg: 0.0, standoff_m: 0.1}
  - {step: contact, depth_m: 0.1, speed_m_s: 0.08, tare_s: 1.0}
  - {step: measure, timeout_s: 4.0, attempts: 2}
  - {step: retreat, standoff_m: 0.1}
  # point 2: y = -0.15 m
  - {step: approach, position_m: [0.25, -0.15, 1.2], yaw_deg: 0.0, standoff_m: 0.1}
  - {step: contact, depth_m: 0.1, speed_m_s: 0.08}
  - {step: measure, timeout_s: 4.0, attempts: 2}
  - {step: retreat, standoff_m: 0.1}
  # point 3: y = -0.10 m
  - {step: approach, position_m: [0.25, -0.10, 1.2], yaw_deg: 0.0, standoff_m: 0.1}
  - {step: contact, depth_m: 0.1, speed_m_s: 0.08}
  - {step: measure, timeout_s: 4.0, attempts: 2}
  - {step: retreat, standoff_m: 0.1}
  # point 4: y = -0.05 m
  - {step: approach, position_m: [0.25, -0.05, 1.2], yaw_deg: 0.0, standoff_m: 0.1}
  - {step: contact, depth_m: 0.1, speed_m_s: 0.08}
  - {step: measure, timeout_s: 4.0, attempts: 2}
  - {step: retreat, standoff_m: 0.1}
  # point 5: y = +0.00 m
  - {step: approach, position_m: [0.25, 0.00, 1.2], yaw_deg: 0.0, standoff_m: 0.1}
  - {step: contact, depth_m: 0.1, speed_m_s: 0.08}
  - {step: measure, timeout_s: 4.0, attempts: 2}
  - {step: retreat, standoff_m: 0.1}
  # point 6: y = +0.05 m
  - {step: approach, position_m: [0.25, 0.05, 1.2], yaw_deg: 0.0, standoff_m: 0.1}
  - {step: contact, depth_m: 0.1, speed_m_s: 0.08}
  - {step: measure, timeout_s: 4.0, attempts: 2}
  - {step: retreat, standoff_m: 0.1}
  # point 7: y = +0.10 m
  - {step: approach, position_m: [0.25, 0.10, 1.2], yaw_deg: 0.0, standoff_m: 0.1}
  - {step: contact, depth_m: 0.1, speed_m_s: 0.08}
  - {step: measure, timeout_s: 4.0, attempts: 2}
  - {step: retreat, standoff_m: 0.1}
  # point 8: y = +0.15 m
  - {step: approach, position_m: [0.25, 0.15, 1.2], yaw_deg: 0.0, standoff_m: 0.1}
  - {step: contact, depth_m: 0.1, speed_m_s: 0.08}
  - {step: measure, timeout_s: 4.0, attempts: 2}
  - {step: retreat, standoff_m: 0.1}
  # point 9: y = +0.20 m
  - {step: approach, position_m: [0.25, 0.20, 1.2], yaw_deg: 0.0, standoff_m: 0.1}
  - {step: contact, depth_m: 0.1, speed_m_s: 0.08}
  - {step: measure, timeout_s: 4.0, attempts: 2}
  - {step: retreat, standoff_m: 0.1}
evaluation:                      # the block as config/scenes/concrete_block.yaml places it: face x = 1.0 m
  ndt:
    surface_normal: [-1.0, 0.0, 0.0]
    points:                      # where each measure step's point is meant to be on the face
      - {position_m: [1.0, -0.20, 1.2]}   # point 1
      - {position_m: [1.0, -0.15, 1.2]}   # point 2
      - {position_m: [1.0, -0.10, 1.2]}   # point 3
      - {position_m: [1.0, -0.05, 1.2]}   # point 4
      - {position_m: [1.0, 0.00, 1.2]}   # point 5
      - {position_m: [1.0, 0.05, 1.2]}   # point 6
      - {position_m: [1.0, 0.10, 1.2]}   # point 7
      - {position_m: [1.0, 0.15, 1.2]}   # point 8
      - {position_m: [1.0, 0.20, 1.2]}   # point 9
checks:
  - {quantity: "mission.done", eq: 1, source: "the mission ends: nine points, each approached, touched, read, left"}
  - {quantity: "ndt.measured", eq: 9, source: "issue 12: 9/9 points measured"}
  - {quantity: "ndt.readings_without_contact", eq: 0,
     source: "issue 12: no reading recorded that was taken out of contact (ground truth at the reading)"}
  - {quantity: "ndt.worst_force_rel_error", le: 0.15,
     source: "issue 12: the force at each point within 15 % of the law's, m*_z K~_z d = 0.25 * 72 N/m * 0.1 m =
       1.8 N (paper VI-E: about 1.8 N); ground truth, mean over the 0.5 s before the reading"}
  - {quantity: "ndt.worst_along_face_error_m", le: 0.01,
     source: "issue 12: each point within 1 cm of where it was meant to be along the face (ground truth)"}
  - {quantity: "ndt.misclassified", eq: 0,
     source: "issue 12: ASTM C876 high exactly at the points the scene's field corrodes (points 2 and 3)"}
  - {quantity: "ndt.corroded_measured", eq: 2, source: "paper VI-E: corrosion at contact points 2 and 3"}
