# Depth servoing under a ceiling vault (Section VI-D): a large horizontal cylinder, axis along world y,
# radius 3 m, lowest point at z = 4.0 m (axis at z = 7.0 m).
name: ceiling_vault
ground:
  enabled: true
  friction: 1.0                 # [-]
vehicle_start:
  position_m: [0.0, 0.0, 2.5]   # [m]
  yaw_deg: 0.0                  # [deg]
surfaces:
  - name: vault
    type: cylinder
    position_m: [0.0, 0.0, 7.0]   # [m] axis centre
    rpy_deg: [90.0, 0.0, 0.0]     # [deg] roll 90: the cylinder's local z (its axis) becomes world -y
    size_m: [3.0, 6.0]            # [m] radius, half length (12 m long)
    friction: 0.8                 # [-] masonry (assumption)
