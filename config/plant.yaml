# omav_inspection MuJoCo plant: the "real" vehicle the stack flies in simulation. Loaded by
# omav_inspection::loadPlantParams (no ROS). Every value has its unit; "assumption" = not in the paper.
# The stack keeps believing config/vehicle.yaml; model_errors make the plant differ from it like a real airframe.

physics:
  dt_s: 0.0005                     # [s] MuJoCo timestep (<= 0.001 for the stiff tool contact)
  seed: 1                          # [-] odometry noise, ToF noise and rotor thrust spread seed
  contact_time_constant_s: 0.005   # [s] MuJoCo solref[0]: stiff, still >= 2 dt (assumption)
  contact_damping_ratio: 4.0       # [-] MuJoCo solref[1], overdamped: a felt marker tip on a board, a landing
                                   # gear on a floor barely rebound (assumption). Critically damped (1.0), the
                                   # tool's touch at 0.05 m/s rebounded at about 0.6 of that speed and bounced
                                   # off for 0.15 s (push_and_slide)

model_errors:                      # plant minus what vehicle.yaml says (all assumptions, a well-built airframe)
  com_offset_m: [0.004, -0.003, -0.008]  # [m] true COM from O_b in base_link (battery placement); Section VI-F
                                   # attributes the roll/pitch estimation bias to such an offset
  mass_error: 0.03                 # [-] +3 % (cables, tape)
  inertia_error: 0.10              # [-] +10 % (inertia is the least known value)
  thrust_coefficient_error: -0.03  # [-] -3 % (propeller wear, battery sag)

actuators:                         # the plant's actuators differ from the stack's model (vehicle.yaml) like real hardware.
                                   # null = the vehicle's value; the plant refuses values beyond the realism floors
  rotor_time_constant_s: 0.035     # [s] >= 0.020; assumption: the real rotors are slower than the stack's 0.030 s model
  tilt_rate_max_rad_s: null        # [rad/s] <= pi (null: vehicle.yaml 3.0)
  command_delay_s: 0.006           # [s] >= 0.004, rounded to whole physics steps; assumption: ESC/servo bus latency on
                                   # top of the stack's 0.004 s model
  thrust_spread_rel: 0.02          # [-] 1 sigma per-rotor k_f spread, clamped to +/- 3 sigma, drawn from physics.seed;
                                   # assumption: production spread of propellers and motors
  coaxial_lower_thrust_ratio: 0.8  # [-] thrust of the downstream rotor (rotor 1, in rotor 0's wake) / upstream at the
                                   # same speed; assumption: a coaxial pair gives roughly 1.6-1.8x a single rotor at
                                   # equal speed, i.e. the lower rotor 0.6-0.8 of the upper. vehicle.yaml's k_f is read
                                   # as the pair's mean, so the group keeps 20 N at w_max (Table I):
                                   # k_up = 2 k_f / 1.8 = 1.11 k_f, k_down = 0.89 k_f
  tilt_bandwidth_hz: 6.0           # [Hz] natural frequency of the servo position loop (null or 0: pure rate limit);
                                   # assumption: a loaded Dynamixel-class servo
  tilt_damping_ratio: 0.8          # [-] position loop damping; assumption (slight overshoot)
  tilt_deadband_deg: 0.2           # [deg] half-width of the servo deadband; assumption (about 2 encoder ticks of a
                                   # 4096-count servo, 0.088 deg each)

aerodynamics:                      # body drag on the air-relative velocity of O_b: F = -(c1 + c2 |v|) v
  drag_linear_n_s_m: 0.5           # [N/(m/s)] assumption (rotor-induced drag of a 0.83 m hexarotor)
  drag_quadratic_n_s2_m2: 0.3      # [N/(m/s)^2] assumption (~0.5 rho Cd A with A ~0.5 m^2, Cd ~1)
  wind_mean_m_s: [0.0, 0.0, 0.0]   # [m/s] world; indoor flight arena
  wind_gust_amplitude_m_s: [0.0, 0.0, 0.0]  # [m/s] world, sinusoidal
  wind_gust_frequency_hz: 0.0      # [Hz]

odometry:
  rate_hz: 250                     # [Hz] Section VI-A: IMU-rate state estimate
  mode: external                   # external (Vicon + IMU) | onboard (Rovio VI estimator)
  external:                        # white noise only (assumption: mocap + IMU fusion)
    latency_s: 0.010               # [s] assumption: mocap frame + fusion + radio link to the vehicle; a sample
                                   # keeps its measurement stamp and reaches the stack this much later
    position_std_m: 0.0005         # [m] per axis
    attitude_std_rad: 0.0015       # [rad] per axis, small body-frame rotation
    velocity_std_m_s: 0.005        # [m/s] per axis
    omega_std_rad_s: 0.01          # [rad/s] per axis (gyro)
  onboard:                         # tuned to Table IV: RMSE x 12.3, y 10.6, z 9.3 mm; roll 0.058, pitch 0.049, yaw 0.013 rad
    latency_s: 0.005               # [s] assumption: VI filter update on the vehicle computer (no radio link)
    position_drift_std_m: [0.01226, 0.01055, 0.00925]  # [m] world; sqrt(RMSE^2 - white^2)
    position_drift_time_constant_s: 1.5   # [s] second-order Gauss-Markov drift (a 300 s run samples it well)
    position_white_std_m: 0.001    # [m] per axis
    yaw_drift_std_rad: 0.01285     # [rad] sqrt(0.013^2 - white^2)
    roll_pitch_drift_std_rad: 0.004  # [rad]
    attitude_drift_time_constant_s: 2.0  # [s]
    attitude_white_std_rad: 0.002  # [rad] per axis
    roll_pitch_bias_rad: [0.0578, 0.0488]  # [rad] magnitudes, random sign per seed: sqrt(RMSE^2 - drift^2 - white^2)
    velocity_white_std_m_s: 0.003  # [m/s] per axis, on top of the drift rate (std/tau = 4..6 mm/s)
    omega_white_std_rad_s: 0.005   # [rad/s] per axis, on top of the drift rate

tof:                               # pmd picoflexx-like (Section IV-D)
  width_px: 224                    # [px]
  height_px: 171                   # [px]
  fov_x_deg: 62.0                  # [deg]
  fov_y_deg: 45.0                  # [deg]
  range_min_m: 0.1                 # [m] radial
  range_max_m: 4.0                 # [m] radial
  depth_noise_rel: 0.01            # [-] 1 sigma, relative to the range
  rate_hz: 45.0                    # [Hz]
  flying_pixel_depth_jump_m: 0.05  # [m] a pixel whose range differs from a 4-neighbour's by more than this is a
                                   # mixed pixel, its range uniform between the two (points floating between the
                                   # surfaces); assumption: a depth edge smeared over one pixel footprint, the
                                   # dominant ToF artefact (Royale's flying-pixel filter works on a few cm)
  outlier_fraction: 0.005          # [-] valid returns replaced by a range uniform in [range_min_m, range_max_m];
                                   # assumption: multipath and stray-light returns, 0.5 % of the pixels
  grazing_min_cos: 0.1             # [-] no return where |cos(ray, surface normal)| < this (84 deg incidence);
                                   # assumption: the amplitude there falls below the camera's validity threshold
  see_own_body: true               # the tool arm and tool tip are in view (the camera sits 6 cm off the arm and
                                   # looks along it); hull, rotor groups and landing gear are not seen
  latency_s: 0.02                  # [s] exposure to the cloud reaching the stack, at most 1 / rate_hz; assumption:
                                   # one frame of the camera's depth pipeline (a frame's integration and processing)
  cast_threads: 2                  # simulation only: threads casting a frame (the frame is the same for any count)

ndt_sensor:                        # the tool's NDT contact electrode (Section VI-E): half-cell potential vs a saturated
                                   # Cu/CuSO4 electrode [mV] and electrical resistance to the reinforcement [kOhm]
  min_force_n: 0.8                 # [N] reads only while pressed at least this hard (normal force); assumption, below
                                   # the 1.8 N of the contact_ndt impedance preset
  dwell_s: 0.5                     # [s] in such contact before the first reading (the electrode settles); assumption
  period_s: 0.5                    # [s] then one reading per period while the contact lasts; assumption
  noise_potential_mv: 4.0          # [mV] 1 sigma at reference_force_n and above; assumption
  noise_resistance_kohm: 0.5       # [kOhm] 1 sigma at reference_force_n and above; assumption
  reference_force_n: 1.5           # [N] below it the noise grows as reference_force_n / force (a lighter contact, a
                                   # worse electrode coupling); assumption
