name: push_and_slide
description: >
  Section VI-C, the whiteboard: the surface planner's mission approaches the board, goes into contact with the
  set point 10 cm behind it, draws a circle of 0.1 m radius through the contact point at 0.1 m/s and leaves;
  external estimation, the realistic plant (CoM offset, mass, thrust and actuator errors), friction 0.3 on the
  board (config/scenes/whiteboard.yaml).
paper: "VI-C: z_t normal to the board under friction, one contact kept through the drawing, 1.8 N push"
scene: whiteboard
arm_pitch_deg: 90.0
preset: push_and_slide
estimation: external
duration_s: 26.0
start: hover
reference: {position_m: [0.0, 0.0, 1.2], yaw_deg: 0.0}   # the hold pose until the mission's first update
mission_start_s: 1.0
mission:                         # planning/mission.h; the path's points (x_t, y_t) [m] in the board plane:
  - {step: approach, position_m: [0.0, 0.0, 1.2], yaw_deg: 0.0, standoff_m: 0.3}
  - {step: contact, depth_m: 0.1, speed_m_s: 0.05}
  - {step: path, depth_m: 0.1, speed_m_s: 0.1,
     points_t_m: [[0, 0], [-0.0015, 0.0174], [-0.006, 0.0342], [-0.0134, 0.05], [-0.0234, 0.0643],
                  [-0.0357, 0.0766], [-0.05, 0.0866], [-0.0658, 0.094], [-0.0826, 0.0985], [-0.1, 0.1],
                  [-0.1174, 0.0985], [-0.1342, 0.094], [-0.15, 0.0866], [-0.1643, 0.0766], [-0.1766, 0.0643],
                  [-0.1866, 0.05], [-0.194, 0.0342], [-0.1985, 0.0174], [-0.2, 0], [-0.1985, -0.0174],
                  [-0.194, -0.0342], [-0.1866, -0.05], [-0.1766, -0.0643], [-0.1643, -0.0766], [-0.15, -0.0866],
                  [-0.1342, -0.094], [-0.1174, -0.0985], [-0.1, -0.1], [-0.0826, -0.0985], [-0.0658, -0.094],
                  [-0.05, -0.0866], [-0.0357, -0.0766], [-0.0234, -0.0643], [-0.0134, -0.05], [-0.006, -0.0342],
                  [-0.0015, -0.0174], [0, 0]]}   # a circle of 0.1 m radius, centred 0.1 m below the contact point
  - {step: retreat, standoff_m: 0.3}
evaluation:                      # the board as placed (the paper: "positioned in a known location")
  surface_normal: [-1.0, 0.0, 0.0]      # [-] out of the face x = 1.0 m
  drawing_origin_m: [1.0, 0.0, 1.2]     # [m] where the approach axis (z_t from the hold pose) meets the face
checks:
  - {quantity: "mission.done", eq: 1, source: "the mission ends: approach, contact, drawing, retreat"}
  - {quantity: "contact.worst_attitude_axis_rad[*]", le: 0.07,
     source: "paper VI-C (issue 11): attitude error <= 0.07 rad throughout contact, per axis as plotted"}
  - {quantity: "contact.kept_fraction", ge: 0.98, source: "issue 11: contact kept over >= 98 % of the drawing"}
  - {quantity: "contact.mean_normal_force_n", near: "contact.law_force_n", rel_tol: 0.15,
     source: "law: m*_z K~_z d = 0.25 * 72 N/m * 0.1 m = 1.8 N within 15 % (paper VI-E: about 1.8 N)"}
  - {quantity: "contact.drawing_rms_m", le: 0.02, source: "issue 11: drawing error <= 2 cm RMS in the board plane"}
  - {quantity: "contact.episodes", eq: 1, source: "paper VI-C: in and out of contact once, no bouncing (ground truth)"}
  - {quantity: "contact.state_entries", eq: 1, source: "contact_state: one entry"}
  - {quantity: "contact.state_exits", eq: 1, source: "contact_state: one exit"}
