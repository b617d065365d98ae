# A tare: the wrench the vehicle's own estimate shows in free flight, at rest and out of contact (its model
# error: mass, thrust, CoM offset, which the momentum observer cannot tell from an external wrench). The surface
# planner takes it at the stand-off before a contact (a contact step's tare_s) and publishes it on
# command/wrench_bias; from `apply_from` on, the impedance controller cancels it as a model term and treats only
# wrench_estimate - bias as external (ImpedanceController::setWrenchBias), and the planner's contact detector
# does the same. Refused (counted, the old bias kept) if not finite, not in base_link, or beyond
# impedance_controller.max_bias_force_n / max_bias_torque_nm.
Header header                 # stamp: the planner update that took it; frame_id: base_link
time apply_from               # ROS time of the first odometry sample it applies to (after the stamp)
geometry_msgs/Wrench bias     # [N; N m] in base_link at O_b
