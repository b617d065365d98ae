<launch>
  <!-- A flight to a bag: the FlightRecorder nodelet in the stack's manager (nodelets/flight_recorder_nodelet.cpp),
       included by sim.launch and vehicle.launch with record:=true (experiment.launch passes it on). In-process, so
       complete in a lockstep run at any speed (rosbag record in its own process missed 15-40 % of one); the lockstep
       plant waits for it (sim.launch adds flight_recorder to lockstep_waits_for). The topic set, fixed:
         onboard    odometry, wrench_applied, command/actuators, wrench_estimate, command/wrench, command/wrench_bias,
                    command/pose, command/trajectory, surface/estimate, planner/status, contact_state,
                    ndt/measurement, ndt/points, /tf, /tf_static, /diagnostics, /diagnostics_agg
         simulated  ground_truth/odometry, ground_truth/external_wrench, ground_truth/contact_wrench,
                    ground_truth/model_error_wrench, ground_truth/disturbance, force_sensor/wrench
         ToF cloud  tof/points, only with record_tof:=true (224 x 171 points at 45 Hz: about 28 MB per second of
                    flight); replay.launch surface:=true needs it
       /clock is not recorded: rosbag play makes it from the bag's times (its clock option, replay.launch).
       Stamped: the ROS time of arrival (sim time in simulation). Written as <bag>.active, renamed when the manager
       shuts down. Inspect with `rosbag info <bag>`; replay with `roslaunch omav_inspection replay.launch bag:=<bag>`. -->
  <arg name="manager"/>
  <arg name="standalone" default="false"/>  <!-- true: in its own process (vehicle.launch standalone:=true) -->
  <arg name="bag" default=""/>            <!-- the bag's path (.bag); empty: omav_<date-time>.bag in ROS_HOME (~/.ros) -->
  <arg name="record_tof" default="false"/>
  <arg name="simulated" default="false"/> <!-- true: the plant's ground truth too -->
  <arg name="onboard" value="[odometry, wrench_applied, command/actuators, wrench_estimate, command/wrench,
    command/wrench_bias, command/pose, command/trajectory, surface/estimate, planner/status, contact_state,
    ndt/measurement, ndt/points, /tf, /tf_static, /diagnostics, /diagnostics_agg"/>
  <arg name="truth" value="$(eval ', ground_truth/odometry, ground_truth/external_wrench, ground_truth/contact_wrench,
    ground_truth/model_error_wrench, ground_truth/disturbance, force_sensor/wrench' if arg('simulated') else '')"/>
  <arg name="tof" value="$(eval ', tof/points' if arg('record_tof') else '')"/>
  <arg name="truth_wait" value="$(eval ', ground_truth/odometry' if arg('simulated') else '')"/>

  <node pkg="nodelet" type="nodelet" name="flight_recorder"
        args="$(eval 'standalone omav_inspection/FlightRecorder' if arg('standalone') else 'load omav_inspection/FlightRecorder ' + arg('manager') + ' --no-bond')" respawn="true" respawn_delay="2">
    <remap unless="$(arg standalone)" from="/clock" to="/clock_unused_by_loaders"/>  <!-- stack.launch -->
    <param name="bag" value="$(arg bag)"/>
    <rosparam param="topics" subst_value="true">$(arg onboard)$(arg truth)$(arg tof)]</rosparam>
    <!-- the 250 Hz chain: wired (and the lockstep run starts) once each has its publisher connected -->
    <rosparam param="wait_for" subst_value="true">[odometry, wrench_applied, command/actuators, wrench_estimate,
      command/wrench$(arg truth_wait)]</rosparam>
    <param name="queue_size" value="10000"/>  <!-- messages per topic: 40 s of a 250 Hz topic -->
  </node>
</launch>
