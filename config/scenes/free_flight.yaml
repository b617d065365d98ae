# Free flight (Section VI-B rope pulls): ground only. Loaded by omav_inspection::loadScene.
name: free_flight
ground:
  enabled: true
  friction: 1.0                 # [-] concrete floor
vehicle_start:
  position_m: [0.0, 0.0, 1.0]   # [m] O_b, world; the rope-pull reference is 1 m above the ground
  yaw_deg: 0.0                  # [deg]
surfaces: []
