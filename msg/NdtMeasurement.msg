# One reading of the NDT contact sensor at the tool tip (Section VI-E; in sim the plant's, sim/ndt_sensor.h):
# what the instrument says, nothing else. The sensor reads only while its electrode is pressed onto the concrete
# and has settled; whether the vehicle was in contact is for the reader to check (the planner's gate does).
Header header                       # stamp: when taken; frame_id "tool"
float64 potential_mv                # [mV] half-cell potential of the reinforcement against a saturated Cu/CuSO4 electrode (CSE)
float64 resistance_kohm             # [kOhm] electrical resistance between the electrode and the reinforcement
