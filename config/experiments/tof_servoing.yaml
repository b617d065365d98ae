name: tof_servoing
description: >
  Section VI-D, the ceiling vault: phi_t = 30 deg, onboard estimation with its drift, no map. The mission's
  approach puts the vehicle where the paper's pilot did (below the vault, turned so that z_t points up at it),
  then the planner orients z_t to the ToF normal, holds at the stand-off for a tare of the wrench estimate (the
  plant's mass and thrust errors would otherwise sag the compliant axis by 8 cm when inverted), goes into contact
  with the set point 10 cm behind the surface, traces a 0.6 m line along the vault at 0.17 m/s and leaves. The
  realistic plant (config/plant.yaml: CoM offset, mass, thrust and actuator errors), friction 0.5 on the vault
  (config/scenes/ceiling_vault.yaml says why).
paper: "VI-D: 0.53 m traced in contact at 0.17 m/s on average, z_t oriented to the observed normal"
scene: ceiling_vault
arm_pitch_deg: 30.0
preset: tof_servoing
estimation: onboard
duration_s: 40.0
start: hover
reference: {position_m: [0.0, 0.0, 2.5], yaw_deg: 0.0}   # the hold pose until the mission's first update
mission_start_s: 1.0
mission:                         # planning/mission.h
  - {step: approach, position_m: [0.0, 0.0, 3.0], attitude_rpy_deg: [0.0, -150.0, 0.0], standoff_m: 0.3}
  - {step: contact, depth_m: 0.1, speed_m_s: 0.05, tare_s: 1.0}
  - {step: slide, depth_m: 0.1, direction_t: [1.0, 0.0], speed_m_s: 0.17, length_m: 0.6}
  - {step: retreat, standoff_m: 0.3}
evaluation:                      # the vault as config/scenes/ceiling_vault.yaml builds it
  surface_cylinder: {axis_point_m: [0.0, 0.0, 7.0], axis_direction: [0.0, 1.0, 0.0], radius_m: 3.0}
checks:
  - {quantity: "mission.done", eq: 1, source: "the mission ends: approach, tare, contact, line, retreat"}
  - {quantity: "servoing.traced_m", ge: 0.53, source: "paper VI-D: 0.53 m traversed on the surface in contact"}
  - {quantity: "servoing.mean_speed_m_s", near: 0.17, rel_tol: 0.2,
     source: "paper VI-D: an average of 0.17 m/s (ours over the whole line, its breakaway at the start included)"}
  - {quantity: "servoing.kept_fraction", ge: 0.98, source: "issue 11: contact kept over >= 98 % of the line"}
  - {quantity: "servoing.episodes", eq: 1, source: "paper VI-D: contact is made, a line traced, then it leaves"}
  - {quantity: "servoing.worst_angle_before_line_deg", le: 3.0,
     source: "issue 11: z_t within 3 deg of the true normal, in the static contact the ToF servoing set (along
       the line the breakaway's friction torque meets the bare PD before the K_I = 1 estimate catches up:
       mu N L / K~_r = 0.5 * 3.6 N * 0.55 m / 5.5 N m/rad = 10 deg, reported, not bounded)"}
  - {quantity: "servoing.worst_tilt_about_x_t_deg", le: 3.0,
     source: "paper VI-D: the change of attitude during the translation only affects rotation about y_t"}
  - {quantity: "servoing.mean_normal_force_n", near: "servoing.law_force_n", rel_tol: 0.15,
     source: "law: m*_z K~_z d = 0.5 * 72 N/m * 0.1 m = 3.6 N once the tare cancels the model error"}
