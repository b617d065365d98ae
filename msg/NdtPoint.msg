# One inspection point measured (ndt/points, from the surface planner's measure step): an NDT reading accepted
# because the tool was in contact when it was taken (the contact detector for 2 s and the ToF surface at the tip:
# planning/ndt_gate.h), with where and how hard the vehicle pressed, as the onboard estimates say. A reading taken out of contact is never published here (the planner counts and drops it).
Header header                       # stamp: the reading's; frame_id "world"
uint32 number                       # [-] the mission's measure point (1 = its first measure step)
uint32 attempt                      # [-] 1 = the first contact at this point, 2 = after a repeat, ...
geometry_msgs/Point position        # [m] where the tip touched: the tip sphere's centre + its radius along z_t (onboard odometry)
geometry_msgs/Vector3 normal        # [-] the surface normal (out of the surface) from the ToF estimate, world
float64 contact_force_n             # [N] the push along z_t from the wrench estimate (after the tare) at the reading
float64 expected_force_n            # [N] the impedance law's push for the contact step: m*_z K~_z d
float64 contact_s                   # [s] how long the tool had been in contact when the reading was taken
float64 surface_gap_m               # [m] the ToF surface beyond the tip sphere along z_t at the reading (< 0: pressed in)
float64 potential_mv                # [mV vs CSE] as read
float64 resistance_kohm             # [kOhm] as read
string corrosion_class              # ASTM C876 by the potential: low | uncertain | high
