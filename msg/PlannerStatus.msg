# The surface planner's state at one of its updates (planner/status, every update: 5 Hz at 250 Hz odometry),
# stamped with the odometry sample t_k it ran on. A step changes only at an update, so the stamps of two
# consecutive messages bound when it did; experiment metrics take a step's window from these.
Header header                       # frame_id "world"
string step                         # waiting | approach | contact | slide | path | dwell | measure | retreat | land | done |
                                    # aborted
uint32 step_index                   # [-] 0 = the mission's first step; the step count once done or aborted
bool aborted                        # the mission was given up (estimate lost in contact: held, then retreated)
string last_event                   # the newest transition or refusal, e.g. "in contact: path"
float64 expected_force_n            # [N] the current contact step's push by the impedance law (m*_z K~_z d, or its
                                    # force_n); 0 outside contact steps or without the preset
