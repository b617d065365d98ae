# NDT contact on a concrete block (Section VI-E): a 0.4 (deep) x 0.6 (wide) x 0.6 (high) m block whose
# face is the plane x = 1.0 m (facing -x), top at 1.5 m, standing on a pedestal.
name: concrete_block
ground:
  enabled: true
  friction: 1.0                 # [-]
vehicle_start:
  position_m: [0.0, 0.0, 1.2]   # [m] tool at the height of the block's face centre
  yaw_deg: 0.0                  # [deg]
surfaces:
  - name: block
    type: box
    position_m: [1.2, 0.0, 1.2]   # [m] centre: face at 1.2 - 0.2 = 1.0, top at 1.2 + 0.3 = 1.5
    rpy_deg: [0.0, 0.0, 0.0]      # [deg]
    size_m: [0.2, 0.3, 0.3]       # [m] half-extents
    friction: 0.8                 # [-] concrete (assumption)
  - name: pedestal
    type: box
    position_m: [1.2, 0.0, 0.45]  # [m] supports the block, set back 5 cm from its face
    rpy_deg: [0.0, 0.0, 0.0]      # [deg]
    size_m: [0.15, 0.25, 0.45]    # [m] half-extents: 0 .. 0.9 m high
    friction: 0.8                 # [-]
# What the NDT electrode reads on the block's face (sim/ndt_field.h; Section VI-E: the paper finds corrosion at
# points 2-3). The mission measures 9 points on the face x = 1.0 m at z = 1.2 m, y = -0.20 ... +0.20 m in 5 cm steps
# (points 1..9). The spot lies between points 2 and 3 (y = -0.15, -0.10): both are 2.5 cm from its centre, inside
# the radius (4.5 cm) even with 1 cm of position error (3.5 cm). Points 1 and 4 (y = -0.20, -0.05) are 7.5 cm away:
# with 1 cm of error still >= 6.5 cm = radius + falloff, where the weight is 0 (background); the others are farther.
ndt_field:
  background_potential_mv: -100.0   # [mV vs CSE] passive reinforcement (ASTM C876: > -200 mV, low risk)
  background_resistance_kohm: 30.0  # [kOhm] sound, dry concrete cover (assumption)
  spots:
    - name: corrosion_spot
      centre_m: [1.0, -0.125, 1.2]  # [m] world, on the face, between points 2 and 3
      radius_m: 0.045               # [m] full anomaly within this distance
      falloff_m: 0.02               # [m] raised-cosine blend to the background beyond the radius
      potential_mv: -450.0          # [mV vs CSE] active corrosion (ASTM C876: < -350 mV, high risk)
      resistance_kohm: 8.0          # [kOhm] wet, chloride-laden concrete over the corroding bar (assumption)
