# Issue 16: a rotor fails during a rope pull. rope_pull_3's first pull (25 N along z_t = +x_b, the rope, its
# tremor, the plant's lags and model errors), held 10 s instead of 5, and rotor 2 (group 1 at azimuth 90 deg, upper
# rotor) stops at 14.5 s, 6 s into the hold (the estimate has converged on the pull: 25 N e^-6 = 0.06 N left of its
# lag); the stack is told 50 ms later. Holding 25 N, group 1 carries 11.4 N (lateral 25 / 3 = 8.3 N
# beside its 7.8 N of weight): more than its partner alone can give (10 N), so the partner is held at its limit and
# the other five groups take the rest (the redistributed pseudo-inverse).
#
# The bounds, derived before the run (the method of rotor_out_hover.yaml, ARCHITECTURE.md "Flying on eleven
# rotors"):
#  - the lost rotor carried 11.4 / 2 = 5.7 N along its tilted axis (47 deg), 0.3 m x 5.7 N = 1.71 N m about the arm's
#    normal; over T = 0.095 s an impulse of 0.162 N m s, through the plain attitude PD (w_n 7.4 rad/s, zeta 0.8)
#    0.424 x 0.162 / (0.1 x 7.4) = 0.093 rad;
#  - the partner (the downstream rotor of the coaxial pair, 0.889 of the stack's k_f in the plant) held at 10 N
#    gives 8.9 N: 1.1 N less than allocated, 0.33 N m, until the estimator has learned it (1/K_I = 1 s): at most
#    0.33 / 5.5 = 0.06 rad through the PD; 0.15 rad with both, bound 0.2 rad;
#  - translation: 5.7 N x 0.095 s = 0.54 N s, 0.114 m/s, 0.424 x 0.114 / 3.9 = 0.012 m, plus 1.1 N / 72 N/m =
#    0.015 m: 0.027 m, plus the rope's own motion (tremor 0.3 N RMS: the `before_` window), bound 0.05 m;
#  - the estimate: the observer's lag behind the partner's 1.1 N step plus the 0.54 N s impulse, at most 1.6 N
#    beyond the tremor's own error: large = 2 N, at most 0.1 s above it.
# The law's end of hold (rope_pull_3's checks) still holds 3 s after the failure.
name: rotor_out_rope_pull
description: rotor 2 stops mid-hold of a 25 N rope pull, declared failed 50 ms later; the partner saturates
paper: "beyond the paper (issue 16); the pull is VI-B test 3"
scene: free_flight
arm_pitch_deg: 90.0          # [deg] phi_t
preset: rope_pull_3
estimation: external         # Vicon + IMU in the paper
duration_s: 24.0             # [s] sim time: one pull
start: ground                # landed at the scene's start, rotors at idle; the controller's shaped take-off
measure_from_s: 6.0          # [s] take-off (0.75 m at <= 0.5 m/s, 2.8 s) has settled; estimate RMSE from here
reference:
  position_m: [0.0, 0.0, 1.0]  # [m] world, 1 m above the ground
  yaw_deg: 0.0
# plant: config/plant.yaml as it is — lags, delays, thrust spread, servo dynamics, odometry latency and the
# airframe's model errors all on (the paper names no model error for the rope pulls; a real vehicle has them)
pulls:
  first_pull_s: 8.0          # [s] after the take-off has settled
  ramp_s: 0.5                # [s] up and down
  hold_s: 10.0               # [s] (rope_pull_3: 5 s)
  rest_s: 5.0                # [s] after each pull
  rope: {length_m: 3.0, tremor_rms_n: 0.3}  # a person 3 m away along the pull, a hand's tremor (1-4 Hz)
  sequence:                  # [N] at the tool tip, in base_link at the reference pose: where the rope points.
                             # Along z_t, away from the body (the paper's figure: "along the z_t-axis"): a
                             # rope pulled from the tip toward the body (-x_b) is compressive and buckles the
                             # attitude loop once F L (13.8 N m/rad at 25 N) exceeds I* K~_r (5.5 N m/rad)
    - {force_n: [25.0, 0.0, 0.0]}
rotor_failure:
  rotor: 2                   # [-] 2 g + r: group 1, rotor 0
  at_s: 14.5                 # [s] in the hold (8.5 .. 18.5 s)
  declared_at_s: 14.55       # [s]
  window_s: 2.0              # [s] within the hold, both before and after
  large_force_n: 2.0         # [N]
checks:
  - {quantity: "rotor_failure.peak_attitude_rad", lt: 0.2,
     source: "derived bound (file header): 0.093 rad impulse + 0.06 rad the partner's coefficient"}
  - {quantity: "rotor_failure.peak_translation_m", lt: 0.05,
     source: "derived bound (file header): 0.012 m impulse + 0.015 m the partner's coefficient + the rope's motion"}
  - {quantity: "rotor_failure.estimate_error_above_s", le: 0.1,
     source: "derived: the observer lags at most 1.6 N beyond the tremor's error, below 2 N"}
  - {quantity: "pulls[*].end_hold_along_pull_m", near: "pulls[*].law_end_hold_along_pull_m", rel_tol: 0.15,
     source: "law: end of hold = K~^-1 M~^-1 F (Eq. 4 at rest), within 15 % (as rope_pull_3), on eleven rotors"}
  - {quantity: "pulls[*].end_hold_estimate[0]", near: "pulls[*].end_hold_expected_estimate[0]", rel_tol: 0.05,
     source: "estimator: end-of-hold fx within 5 % of what it should see (as rope_pull_3), on eleven rotors"}
  - {quantity: "pulls[*].peak_translation_m", lt: 0.3, source: "paper VI-B test 3: movement < 0.3 m under 25 N"}
