# Push-and-slide (Section VI-C): a whiteboard aligned with the world x-plane.
# Face plane x = 1.0 m, facing -x; 2 m wide (y in [-1, 1]), 2 m high (z in [0, 2]).
name: whiteboard
ground:
  enabled: true
  friction: 1.0                 # [-]
vehicle_start:
  position_m: [0.0, 0.0, 1.2]   # [m]
  yaw_deg: 0.0                  # [deg] tool (x_b at phi_t = 90) facing the board
surfaces:
  - name: whiteboard
    type: box
    position_m: [1.01, 0.0, 1.0]  # [m] centre: face at 1.01 - 0.01 = 1.0
    rpy_deg: [0.0, 0.0, 0.0]      # [deg]
    size_m: [0.01, 1.0, 1.0]      # [m] half-extents: 2 cm thick, 2 m wide, 2 m high
    friction: 0.3                 # [-] marker on a whiteboard (assumption)
