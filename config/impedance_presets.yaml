# Selective apparent inertia presets: Table III of Bodie et al. (RSS 2019), one entry per row, by name.
# Loaded by omav_inspection::loadImpedancePresets (no ROS needed); an experiment names its preset and the
# controller refuses a preset whose arm_pitch_deg differs from the vehicle's arm (> 0.5 deg).
#
# multipliers: the paper's "multipliers of the system inertia", M~_v = M^-1 M_v, diagonal in `frame`:
#   m_x m_y m_z   apparent mass / system mass along the frame's x, y, z axes        [-]
#   I_xx I_yy I_zz apparent inertia / system inertia about the frame's x, y, z axes [-]
#   < 1: compliant (the estimated external wrench is amplified, the vehicle gives way);
#   > 1: stiff (the estimated external wrench is rejected).
# frame: body = base_link axes (x_b, y_b, z_b); tool = tool axes (x_t, y_t, z_t; z_t along the arm).
#   The rope pulls are read in the body frame (the text speaks of compliance in x_b, y_b and a torque
#   about z_b with the arm along x_b); the contact experiments in the tool frame (compliant along z_t, the
#   contact normal). At phi_t = 90 deg z_t = x_b, y_t = y_b, x_t = -z_b.

presets:
  rope_pull_1:       # Sec. VI-B tests 1-3: pull along -x_b at the tool tip; compliant in x_b, y_b
    arm_pitch_deg: 90.0   # [deg]
    frame: body
    multipliers: {m_x: 0.25, m_y: 0.25, m_z: 1.0, I_xx: 1.0, I_yy: 1.0, I_zz: 1.0}
  rope_pull_2:       # more compliant than 1: larger motion under a smaller force
    arm_pitch_deg: 90.0   # [deg]
    frame: body
    multipliers: {m_x: 0.1, m_y: 0.1, m_z: 1.0, I_xx: 1.0, I_yy: 1.0, I_zz: 1.0}
  rope_pull_3:       # stiff in x_b, y_b: < 0.3 m under 25 N
    arm_pitch_deg: 90.0   # [deg]
    frame: body
    multipliers: {m_x: 5.0, m_y: 5.0, m_z: 1.0, I_xx: 1.0, I_yy: 1.0, I_zz: 1.0}
  rope_pull_4:       # Sec. VI-B tests 4-5: pull perpendicular to the arm, torque about z_b; compliant in yaw
    arm_pitch_deg: 90.0   # [deg]
    frame: body
    multipliers: {m_x: 5.0, m_y: 5.0, m_z: 5.0, I_xx: 5.0, I_yy: 5.0, I_zz: 0.25}
  rope_pull_5:       # stiff everywhere: 3 N m -> 0.5 rad yaw, 8 N -> < 0.1 m
    arm_pitch_deg: 90.0   # [deg]
    frame: body
    multipliers: {m_x: 5.0, m_y: 5.0, m_z: 5.0, I_xx: 5.0, I_yy: 5.0, I_zz: 5.0}
  push_and_slide:    # Sec. VI-C whiteboard: compliant along z_t only
    arm_pitch_deg: 90.0   # [deg]
    frame: tool
    multipliers: {m_x: 5.0, m_y: 5.0, m_z: 0.25, I_xx: 5.0, I_yy: 5.0, I_zz: 5.0}
  tof_servoing:      # Sec. VI-D ceiling vault, on-board sensing only, arm declined 30 deg from -z_b
    arm_pitch_deg: 30.0   # [deg]
    frame: tool
    multipliers: {m_x: 5.0, m_y: 5.0, m_z: 0.5, I_xx: 5.0, I_yy: 5.0, I_zz: 5.0}
  contact_ndt:       # Sec. VI-E concrete block: 1.8 N contact force with the set point 10 cm behind the surface
    arm_pitch_deg: 90.0   # [deg]
    frame: tool
    multipliers: {m_x: 5.0, m_y: 5.0, m_z: 0.25, I_xx: 5.0, I_yy: 5.0, I_zz: 5.0}
  force_eval_1:      # Sec. VI-F force sensor, first contact event
    arm_pitch_deg: 90.0   # [deg]
    frame: tool
    multipliers: {m_x: 5.0, m_y: 5.0, m_z: 0.25, I_xx: 5.0, I_yy: 5.0, I_zz: 5.0}
  force_eval_2:      # Sec. VI-F force sensor, second contact event (apparent mass in contact direction changed)
    arm_pitch_deg: 90.0   # [deg]
    frame: tool
    multipliers: {m_x: 5.0, m_y: 5.0, m_z: 2.0, I_xx: 5.0, I_yy: 5.0, I_zz: 5.0}
