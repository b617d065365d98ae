# omav_inspection vehicle model: Table I of Bodie et al. (RSS 2019) plus what the paper leaves out.
# Every value carries its unit and where it comes from. "assumption" = not in the paper; chosen to be
# physically consistent with Table I (a 4.75 kg, 0.83 m hexarotor with 20 N groups).
# Loaded by omav_inspection::loadVehicleModel (no ROS needed); the nodelets take its path as the
# `vehicle_config` parameter and the arm declination as `arm_pitch_deg` (the arm is hardware).

body:
  mass_kg: 4.75                    # [kg] Table I
  inertia_kg_m2: [0.10, 0.10, 0.18]  # [kg m^2] principal Jxx Jyy Jzz about O_b. assumption: six 0.3 kg
                                   # groups at 0.3 m (Jzz 0.16) + 2.5 kg core and batteries
  diameter_m: 0.83                 # [m] Table I, over the rotor discs = 2 (arm_length + rotor_radius)
  gravity_m_s2: 9.81               # [m/s^2]

rotor_groups:                      # six tilting double-rotor groups, equally spaced about z_b
  arm_length_m: 0.3                # [m] Table I, O_b to the group's tilt axis
  first_group_azimuth_deg: 30.0    # [deg] assumption: groups at 30, 90, ... so the tool arm (x_b)
                                   # passes between two groups
  rotor_radius_m: 0.115            # [m] 9 in propeller; 0.3 + 0.115 = 0.415 = Table I diameter / 2
  rotor_axial_offset_m: 0.04       # [m] assumption: each rotor sits 4 cm above/below the tilt axis
  thrust_coefficient_n_s2: 1.0e-5  # [N/(rad/s)^2] assumption: per rotor; 10 N at 1000 rad/s,
                                   # typical of a 9 in propeller
  drag_coefficient_nm_s2: 1.6e-7   # [N m/(rad/s)^2] assumption: k_d/k_f = 0.016 m, typical
  rotor_speed_min_rad_s: 150.0     # [rad/s] assumption: ESC idle (0.23 N per rotor)
  rotor_speed_max_rad_s: 1000.0    # [rad/s] assumption: 2 x 10 N = Table I 20 N per group
  max_group_thrust_n: 20.0         # [N] Table I
  rotor_spin_direction: [1, -1]    # assumption: coaxial counter-rotating pair (+1 = CCW about the
                                   # thrust axis); equal speeds cancel the drag torque
  rotor_time_constant_s: 0.03      # [s] assumption: first-order speed response of a 9 in rotor
  command_delay_s: 0.004           # [s] assumption: one 250 Hz control sample to the flight controller

tilt:                              # one servo per group, tilting it about its arm
  min_deg: -360.0                  # [deg] assumption: two full turns of travel (cable wrap);
  max_deg: 360.0                   # [deg] must span >= 360 so any direction is reachable
  rate_max_rad_s: 3.0              # [rad/s] assumption: loaded servo (a Dynamixel XM430 is ~4.8
                                   # no-load); the plant's realism floor is pi rad/s

tool:                              # rigid arm, z_t through O_b, declined from -z_b toward +x_b
  pitch_deg: 90.0                  # [deg] Table I phi_t: 90 (rope pull, contact) or 30 (ToF servoing)
  length_m: 0.55                   # [m] assumption: O_b to tip; clears the rotor discs (0.415 m)
  tip_radius_m: 0.02               # [m] assumption: contact sphere / roller at the tip

tof:                               # pmd picoflexx-like ToF camera near the arm base, oriented like the tool
  offset_in_tool_axes_m: [-0.06, 0.0, 0.12]  # [m] assumption: position from O_b in tool axes (x_t, y_t, z_t):
                                   # 12 cm out along the arm, 6 cm to its -x_t side (above it at phi_t = 90)
