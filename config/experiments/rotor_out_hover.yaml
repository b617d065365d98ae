# Issue 16: a rotor fails in hover. Rotor 2 (group 1 at azimuth 90 deg, its upper rotor) stops at 10 s; the stack
# is told 50 ms later (in place of ESC telemetry: a few frames at >= 100 Hz to confirm a stalled motor), and the
# remaining eleven rotors carry the vehicle. Its partner takes the group's whole 7.77 N (of its 10 N) and its
# uncancelled drag torque (0.12 N m of yaw) is compensated by the allocation.
#
# The bounds, derived before the run (hand computation, ARCHITECTURE.md "Flying on eleven rotors"):
#  - the disturbance is the lost rotor's share F_r = m g / 12 = 3.88 N at the arm, 0.3 F_r = 1.165 N m of roll,
#    lasting until the reallocated command has reached the partner: the declaration delay d = 0.05 s, one
#    control sample and the plant's 6 ms command delay (0.01 s), and the partner's spin-up, one plant rotor time
#    constant (0.035 s): T = 0.095 s, an impulse of 1.165 N m x 0.095 s = 0.111 N m s;
#  - it meets the plain PD of the attitude loop first (the estimate lags 1/K_I = 1 s): w_n = sqrt(K~_r / J) =
#    7.4 rad/s, zeta = 0.8, whose impulse response peaks at 0.424 H / (J w_n) = 0.064 rad;
#  - the partner is the downstream rotor of its coaxial pair: in the plant its thrust coefficient is 0.889 of the
#    stack's k_f (coaxial_lower_thrust_ratio 0.8 of plant.yaml; the stopped rotor still sits in its flow), so asked
#    for 7.77 N it gives 6.90 N: a step of 0.86 N and 0.3 x 0.86 = 0.26 N m that the estimator learns over 1/K_I =
#    1 s (a model error: the expected estimate includes it), through the PD at most 0.26 / 5.5 = 0.047 rad;
#    0.111 rad with both, bound 0.13 rad (the thrust spread, 2 % per rotor, and the estimate's false share of
#    the impulse: with I* = 5 J it turns against the roll, (J / I* - 1) < 0);
#  - vertically 3.88 N x 0.095 s = 0.37 N s, 0.078 m/s, peak 0.424 x 0.078 / 3.9 = 0.008 m through the
#    translational PD (w_n = 3.9 rad/s), plus the partner's 0.86 N against 72 N/m, 0.012 m: 0.020 m, bound
#    0.03 m;
#  - the force estimate's error: the observer's lag behind the partner's 0.86 N step plus the 0.37 N s impulse
#    (which pushes the estimate the same way): at most 1.23 N, so never above 1.5 N (at most 0.1 s allowed).
name: rotor_out_hover
description: rotor 2 stops in hover at 10 s, declared failed 50 ms later; eleven rotors carry the vehicle
paper: "beyond the paper (issue 16): a double-rotor group is redundant"
scene: free_flight
arm_pitch_deg: 90.0          # [deg] phi_t
preset: rope_pull_5          # stiff everywhere
estimation: external
duration_s: 14.0             # [s] sim time
start: ground
measure_from_s: 6.0          # [s] the take-off has settled
reference: {position_m: [0.0, 0.0, 1.0], yaw_deg: 0.0}
rotor_failure:
  rotor: 2                   # [-] 2 g + r: group 1, rotor 0
  at_s: 10.0                 # [s] the plant's rotor stops (spins down with its 35 ms time constant)
  declared_at_s: 10.05       # [s] the allocator is told
  window_s: 3.0              # [s] measured after (and, for the run's own motion, before) the failure
  large_force_n: 1.5         # [N] an estimate error beyond this mistakes the failure for a push
checks:
  - {quantity: "rotor_failure.peak_attitude_rad", lt: 0.13,
     source: "derived bound (file header): 0.064 rad PD impulse response + 0.047 rad the partner's coefficient"}
  - {quantity: "rotor_failure.peak_translation_m", lt: 0.03,
     source: "derived bound (file header): 0.008 m PD impulse response + 0.012 m the partner's coefficient"}
  - {quantity: "rotor_failure.end_translation_m", lt: 0.02,
     source: "back near the hold pose within 3 s: the estimator has learned the partner's coefficient (1/K_I = 1 s)"}
  - {quantity: "rotor_failure.estimate_error_above_s", le: 0.1,
     source: "derived (file header): the observer lags at most 1.23 N behind, below 1.5 N"}
  - {quantity: "settled_attitude_error_rad", lt: 0.13, source: "the whole hold after take-off, the failure included"}
