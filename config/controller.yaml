# The onboard stack: gains of the momentum wrench estimator (Eq. 2-3) and the selective impedance controller
# (Eq. 4-6), the stale-odometry failsafe and the allocator.
# Loaded by omav_inspection::{wrenchEstimator,impedanceController,failsafe,allocator}ParamsFromYaml (one section
# each, no ROS needed). The apparent inertia (Table III) is not here: the `preset` parameter names a row of
# config/impedance_presets.yaml.

wrench_estimator:
  gain_per_s: [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]  # [1/s] K_I diagonal [fx fy fz tx ty tz]; paper Sec. VI-A: unity
                                             # (time constant 1 s, Eq. 3)
  max_dt_s: 0.1                              # [s] assumption: a longer odometry gap (25 samples at 250 Hz)
                                             # restarts the observer instead of integrating across it
  configurations:                            # other named K_I, chosen by the nodelet's ~configuration
                                             # (an experiment's `estimator:`); the default is the paper's above
    fast:                                    # issue 13, scripts/estimator_sweep.py: the highest force-axis K_I
                                             # whose hover estimate (onboard estimation) keeps its std <= 0.3 N
                                             # (0.27 N at 9.5; K_I max_dt_s < 1 caps the sweep below 10). Torque
                                             # axes stay at the paper's 1 (no torque sensor to judge them).
                                             # NOT for contact missions yet: push_and_slide bounces at the touch
                                             # from K_I,x >= 3, tof_servoing from 1.5 (ARCHITECTURE.md)
      gain_per_s: [9.5, 9.5, 9.5, 1.0, 1.0, 1.0]  # [1/s]

impedance_controller:                        # normalised gains of Eq. (6), D~ = M~^-1 D_v, K~ = M~^-1 K_v
  stiffness_translational_n_m: [72.0, 72.0, 72.0]   # [N/m] K~_t, pinned by Sec. VI-E: m* K~ d = 0.25 * 72 * 0.10
                                                    # = 1.8 N contact force with the set point 10 cm behind the wall
  damping_translational_n_s_m: [29.6, 29.6, 29.6]   # [N s/m] D~_t = 2 zeta sqrt(K~ m), zeta = 0.8, m = 4.75 kg.
                                                    # Why 0.8: with K_I = 1 the estimate lags ~1 s, so a pull
                                                    # first meets a plain PD; zeta >= 0.7 keeps rope pull 3
                                                    # (25 N) under 0.3 m (closed loop: 0.23 m). The loop is slow
                                                    # next to the actuators: w_n = sqrt(72 / 4.75) = 3.9 rad/s vs
                                                    # rotors 1/0.03 s = 33 rad/s and a 4 ms delay (0.9 deg of
                                                    # phase at w_n). Velocity noise 5 mm/s -> 0.15 N of command.
  stiffness_rotational_nm_rad: [5.5, 5.5, 5.5]      # [N m/rad] K~_r: Sec. VI-B test 5, 3 N m -> about 0.5 rad of
                                                    # yaw before the estimate catches up (3 / 5.5 = 0.55)
  damping_rotational_nm_s_rad: [1.19, 1.19, 1.59]   # [N m s/rad] D~_r = 2 zeta sqrt(K~_r J), zeta = 0.8,
                                                    # J = (0.10, 0.10, 0.18) kg m^2: w_n = 7.4 / 5.5 rad/s, still
                                                    # 4x below the rotor bandwidth; one gain set for every preset
  max_position_error_m: 1.0                         # [m] assumption: clamp on the position error norm; the
                                                    # attitude error is bounded by pi (rotation vector)
  max_bias_force_n: 10.0                            # [N] the largest tare (command/wrench_bias) accepted: the
                                                    # vehicle's own model error (3 % of mass and thrust is
                                                    # 2.8 N), never a contact force
  max_bias_torque_nm: 3.0                           # [N m] likewise (a 5 cm CoM offset under 46 N is 2.3 N m)

setpoint_shaping:                            # SetpointShaper: a set point (the take-off to the first hold pose, a
                                             # command/pose jump) is flown to on a minimum-jerk segment within:
  max_speed_m_s: 0.5                         # [m/s] assumption: a careful approach near a structure
  max_acceleration_m_s2: 0.5                 # [m/s^2] assumption: ~5 % of g, well inside the thrust margin
  max_rotation_rate_rad_s: 0.5               # [rad/s] assumption: the yaw/tilt of a set point
                                             # (all three 0: a set point is a step; a trajectory bypasses this)

failsafe:                                    # stale state estimate (Section "Time and determinism" of the contract)
  odometry_timeout_s: 0.1                    # [s] assumption: 25 missed samples at 250 Hz; then the controller
                                             # commands a slow level descent and reports ERROR
  thrust_fraction: 0.9                       # [-] of m g along the last known world z: sinks at ~1 m/s^2
  recovery_samples: 5                        # [-] fresh samples in a row (20 ms at 250 Hz) before the controller
                                             # leaves the failsafe: one stray sample does not end it

inputs:                                      # InputWatchdog of every stamped input: a sample is acted on only if
                                             # fresh (newer than the last, not ahead of the clock by more than
                                             # max_future_s, not behind it by more than its max age)
  max_future_s: 0.25                         # [s] assumption: /clock reaches a nodelet manager through its
                                             # main thread; messages from another process (a bag, a test
                                             # harness) overtook it by > 50 ms on a loaded 2-core machine. A
                                             # stamp up to this far ahead is accepted and shadows later
                                             # samples as long: beyond 0.1 s the failsafe engages meanwhile
  clock_reset_s: 0.01                        # [s] the clock going back by more than this (a bag loop, a sim
                                             # restart) starts a new timeline: every nodelet restarts
  sample_max_age_s: 0.05                     # [s] odometry, estimate, wrench_applied, command/wrench: older
                                             # than this at arrival is too late to act on (late)
  command_max_age_s: 0.1                     # [s] command/wrench at the allocator: the sample's age plus the
                                             # chain's latency (the allocator must not drop what the
                                             # controller accepted)
  sample_period_s: 0.004                     # [s] 250 Hz: stamp gaps beyond 1.5 periods count as missed samples
  reference_timeout_s: 0.5                   # [s] command/trajectory: no new point for this long -> stale, the
                                             # controller holds the last position with no feed-forward (2.5
                                             # periods of the 5 Hz planner); also its max age
  reference_period_s: 0.2                    # [s] the 5 Hz planner

allocator:
  hold_force_n: 0.3                          # [N] assumption: below this group force the tilt direction is
                                             # undefined (idle is 0.45 N per group): the tilt is held
  nominal_dt_s: 0.004                        # [s] one 250 Hz sample: the tilt rate limit's step for the first
                                             # command and after a restart
  max_dt_s: 0.1                              # [s] a longer gap between commands counts as 0.1 s

envelope:                                    # physical bounds on the stack's inputs: beyond them a message is a
                                             # fault, refused by the estimator and the controller (and counted)
  position_m: 1000.0                         # [m] |p| from the world origin: the size of an inspection site
  speed_m_s: 20.0                            # [m/s] |v|: 120 N on 4.75 kg against drag; flights here < 2 m/s
  rate_rad_s: 35.0                           # [rad/s] |omega|: the range of a 2000 deg/s gyro
  acceleration_m_s2: 50.0                    # [m/s^2] |a| of a reference: 2x what 120 N gives the vehicle
  angular_acceleration_rad_s2: 200.0         # [rad/s^2] |alpha| of a reference
  force_n: 500.0                             # [N] |F| of a wrench estimate or applied wrench: 4x the actuators
  torque_nm: 100.0                           # [N m] |tau| of one: 3x the actuators' 36 N m about O_b

surface_planner:                             # SurfacePlanner (Sec. IV-E): the 5 Hz pure-pursuit planner on the
                                             # surface estimate; the paper gives only the rate, every limit here
                                             # is an assumption. Loaded by surfacePlannerParamsFromYaml.
  horizon_s: 1.2                             # [s] (assumption) length of each trajectory sent: 6 updates at
                                             # 5 Hz, so a missed update is absorbed
  knot_dt_s: 0.02                            # [s] (assumption) knot spacing of the trajectory sent (<= horizon/10)
  max_speed_m_s: 0.3                         # [m/s] (assumption) peak speed of a transfer (approach, contact,
                                             # retreat, land); also the cap of a slide's or path's speed
  max_acceleration_m_s2: 0.4                 # [m/s^2] (assumption) peak acceleration of a transfer
  max_rotation_rate_rad_s: 0.4               # [rad/s] (assumption) peak angular rate of a transfer
  blend_s: 0.6                               # [s] (assumption) a slide or path rejoins its ideal point along the
                                             # surface over this (< horizon_s)
  max_depth_m: 0.6                           # [m] no target deeper behind the surface than this: in [0.6, 2],
                                             # the force evaluation pushes 0.6 m behind it
  stable_normal_deg: 3.0                     # [deg] (assumption) "a stable normal" (Sec. IV-E): the normal may
                                             # move this much over `stable_updates` updates
  stable_distance_m: 0.03                    # [m] (assumption) and the contact point this much along the normal
  stable_updates: 3                          # [-] (assumption) consecutive valid updates that must agree (0.6 s)
  max_estimate_age_s: 0.5                    # [s] (assumption) an estimate older than this at an update is not
                                             # used (2.5 planner periods)
  lost_hold_s: 0.4                           # [s] (assumption) estimate lost in contact this long: hold the
                                             # reference
  lost_retreat_s: 1.0                        # [s] (assumption) and this long (> lost_hold_s): retreat along the
                                             # last good normal to the stand-off, the mission is aborted
  reached_m: 0.01                            # [m] (assumption) a transfer's target is reached within this (and
                                             # at rest)
  vertical_deg: 10.0                         # [deg] (assumption) z_t this close to vertical: y_b is taken from
                                             # the heading (the rotation about z_t is otherwise free)
  max_push_fraction: 0.7                     # [-] a contact push (a depth's law force m*_z K~_z d or a step's
                                             # force_n) is refused above this fraction of the largest force along
                                             # z_t the minimum-norm allocation adds to the weight at the level
                                             # attitude (55.3 N: 38.7 N at most): measured, the push overshoots
                                             # the law by up to 40 % while the K_I = 1 estimate rises (0.7 x 1.4
                                             # < 1); the CoM offset's torque and a tilted attitude are not in it

contact:                                     # ContactDetector: in contact when the push -f . z_t of the wrench
                                             # estimate (base_link) stays above on_force_n; hysteresis on both
                                             # force and time. Loaded by contactDetectorParamsFromYaml.
  on_force_n: 1.0                            # [N] (assumption) push above this for on_samples: in contact; well
                                             # below the 1.8 N of a 10 cm push (m* K~ d, Sec. VI-E)
  off_force_n: 0.4                           # [N] (assumption) push below this for off_samples: out of contact
                                             # (< on_force_n)
  on_samples: 5                              # [-] (assumption) consecutive estimates (20 ms at 250 Hz)
  off_samples: 25                            # [-] (assumption) consecutive estimates (100 ms at 250 Hz): a
                                             # slide's chatter is not an exit
