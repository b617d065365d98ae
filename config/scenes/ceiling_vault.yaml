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
    friction: 0.5                 # [-] the tool tip on the painted vault (assumption, bounded by the paper):
                                  # the paper traced 0.53 m at 0.17 m/s in one contact with its law and
                                  # gains; ours does so at 0.3 and 0.5 (0.57 m, one contact), not at 0.8
                                  # (stick-slip: 0.42 m in two contacts, kept 87 %)
