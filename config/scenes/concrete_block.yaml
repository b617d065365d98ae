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
