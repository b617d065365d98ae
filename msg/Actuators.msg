# Actuator command / state of the tilt-rotor hexarotor. Field names follow mav_msgs/Actuators.
#
# Index layout (see config/vehicle.yaml and include/omav_inspection/vehicle_model.h):
#   angles[g]                    tilt of group g [rad], g = 0..5, group g at azimuth 30 + 60 g deg about z_b;
#                                0 = thrust along +z_b, positive turns the thrust toward z_b x e_r,g.
#   angular_velocities[2 g + r]  speed of rotor r of group g [rad/s] (always >= 0); r = 0 is the rotor on
#                                the thrust side of the tilt axis, r = 1 the one opposite; they counter-rotate.
Header header
float64[] angles               # [rad], 6 entries
float64[] angular_velocities   # [rad/s], 12 entries
float64[] normalized           # unused, empty (kept for mav_msgs compatibility)
