# The force evaluation (Section VI-F): a rigid wall whose face is the plane x = 1.0 m (facing -x), mounted on a
# force sensor that measures what the tool pushes into it (plant: force_sensor/wrench, 800 Hz).
name: force_wall
ground:
  enabled: true
  friction: 1.0                 # [-]
vehicle_start:
  position_m: [0.0, 0.0, 1.2]   # [m] the tool at the height of the sensor plate's centre
  yaw_deg: 0.0                  # [deg] the tool (x_b at phi_t = 90) facing the wall
surfaces:
  - name: sensor_wall
    type: box
    position_m: [1.05, 0.0, 1.2]  # [m] centre: face at 1.05 - 0.05 = 1.0
    rpy_deg: [0.0, 0.0, 0.0]      # [deg]
    size_m: [0.05, 0.5, 0.5]      # [m] half-extents: a 1 m x 1 m plate, 10 cm thick
    friction: 0.5                 # [-] (assumption) an aluminium plate against the tip
force_sensor:                   # the wall's sensor (sim/force_sensor.h)
  surface: sensor_wall
  rate_hz: 800.0                # [Hz] the paper's sensor rate
  resolution_n: 0.1             # [N] the paper's resolution
  noise_n: 0.05                 # [N] 1 sigma per axis before the rounding (assumption: half the resolution)
