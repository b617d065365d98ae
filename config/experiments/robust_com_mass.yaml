# Robustness: hover with a 2 cm centre-of-mass offset along y_b and +5 % mass the stack does not know about
# (Section VI-C attributes its free-flight offsets to such a COM error). Stiff preset, external estimation.
name: robust_com_mass
description: 30 s hover, COM offset 2 cm along y_b, +5 % mass
paper: "attitude error within 0.07 rad despite an unaccounted COM offset"
scene: free_flight
arm_pitch_deg: 90.0
preset: rope_pull_5
estimation: external
duration_s: 33.0
start: ground                # landed, rotors at idle, shaped take-off
measure_from_s: 8.0          # [s] settled window and estimate RMSE from here (take-off done by ~3 s)
reference: {position_m: [0.0, 0.0, 1.0], yaw_deg: 0.0}
plant:
  model_errors: {com_offset_m: [0.0, 0.02, 0.0], mass_error: 0.05, inertia_error: 0.0, thrust_coefficient_error: 0.0}
checks:                      # asserted by the closed-loop test (schema: README.md); zero missed steps is implied
  - {quantity: settled_attitude_error_rad, lt: 0.07, source: "issue 4: hover within 0.07 rad once settled (from 8 s, after the take-off)"}
  - {quantity: settled_position_error_m, lt: 0.05, source: "issue 4: hover within 0.05 m once settled (from 8 s)"}
