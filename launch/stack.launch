<launch>
  <!-- The onboard stack: frames, wrench estimator, impedance controller, allocator, surface estimator, surface
       planner, NDT mapper, loaded into an existing nodelet manager. sim.launch adds the plant; vehicle.launch the real drivers. It reads no
       experiment file: what a run chooses arrives as plain arguments.
       Configuration files: vehicle.yaml (what the stack believes about the vehicle), controller.yaml (gains,
       failsafe, allocator), impedance_presets.yaml (Table III), perception.yaml (ToF camera, surface estimator). -->
  <arg name="manager" default="omav_manager"/>
  <arg name="standalone" default="false"/>   <!-- true: every nodelet in its own process (debugging), no manager -->
  <arg name="vehicle_config" default="$(find omav_inspection)/config/vehicle.yaml"/>
  <arg name="controller_config" default="$(find omav_inspection)/config/controller.yaml"/>
  <arg name="presets_config" default="$(find omav_inspection)/config/impedance_presets.yaml"/>
  <arg name="perception_config" default="$(find omav_inspection)/config/perception.yaml"/>
  <arg name="arm_pitch_deg" default=""/>     <!-- [deg] phi_t, the arm (hardware); empty: tool.pitch_deg of vehicle.yaml -->
  <arg name="preset" default="rope_pull_5"/>  <!-- Table III row; empty: set by the including launch file -->
  <arg name="estimator" default="paper"/>    <!-- the wrench estimator's K_I: paper (K_I = 1) or a configuration of
                                                  controller.yaml (fast); empty: set by the including launch file -->
  <arg name="hold_position_m" default=""/>   <!-- [m] "[x, y, z]" in world, held from the first sample until a
                                                  reference arrives; empty: the first odometry pose -->
  <arg name="hold_yaw_deg" default="0.0"/>   <!-- [deg] yaw of that hold pose (level) -->
  <arg name="shape_setpoints" default="true"/>  <!-- true: set points are flown to on smooth segments within
                                                  controller.yaml's setpoint_shaping limits; false: steps -->
  <arg name="mission_yaml" default=""/>      <!-- the planner's mission: a YAML list of steps (planning/mission.h);
                                                  empty: no mission, the controller holds its set point -->
  <arg name="mission_start_s" default="0.0"/>  <!-- [s] ROS time of the mission's first update -->
  <arg name="ndt_map_path" default=""/>     <!-- the NDT potential map as a PNG, rewritten after every point (the
                                                  ndt_mapper); empty: on ndt/map only -->
  <arg name="failed_rotors" default="[]"/>   <!-- rotors known failed at start-up, "[i, ...]" (index 2 g + r); at run
                                                time: rosservice call /allocator/set_rotor_failed -->
  <arg name="start_in_flight" default="false"/>  <!-- false: the vehicle starts landed, rotors at idle; true: the
                                                  stack is engaged in hover (a pilot placed it): the actuator
                                                  predictor starts from the hover command -->

  <arg name="joint_states_from" default="command/actuators"/>  <!-- the tilts rviz shows: the allocator's command (no
                                                  servo feedback topic on the vehicle); sim.launch: the plant's servos -->
  <arg name="joint_states_rate_hz" default="50.0"/>  <!-- [Hz] of ROS time (and 1.25 x of wall time: lockstep),
                                                  joint_states and the groups' tf; 0: every actuator message -->

  <arg name="load" value="$(eval 'standalone' if arg('standalone') else 'load')"/>
  <!-- Loaded without a bond: a flight nodelet lives as long as its manager (required), never less. With a bond the
       manager unloads a nodelet whose loader goes silent past the bond's timeouts (4 s heartbeat, 10 s connect:
       test/rostest_loader_stall stops the loaders for 15 s, which unloaded a bonded stack): on a loaded 2-core
       CI machine that took
       the wrench estimator and the surface estimator out of a push-and-slide run in contact (the controller's
       failsafe caught it); on the vehicle it would take them out in flight. The cost: `rosnode kill` of a loader
       no longer unloads its nodelet (restart the manager instead). -->
  <arg name="into" value="$(eval '' if arg('standalone') else arg('manager') + ' --no-bond')"/>
  <!-- Without a bond a loader exits only when its load fails, so respawning it retries the load (a CI run's plant
       loader once got no answer from the manager's load service, and the run waited out its time limit). A
       standalone nodelet is not respawned: it is there to be debugged. -->
  <arg name="respawn" value="$(eval not arg('standalone'))"/>
  <!-- A loader (`nodelet load`) only asks the manager to load its nodelet and then idles, but with /use_sim_time
       roscpp subscribes it to /clock: in lockstep the plant then wrote every clock tick (several thousand per wall
       second) to ten idle processes over TCP, on its own thread, and the ten woke for each (bench/chain_bench.py:
       lockstep 12x real time; without them ...). So /clock is remapped away from each loader. The nodelet
       itself keeps its clock: that is the manager's, and the remapping is of a topic no nodelet subscribes.
       Standalone (its own process) a nodelet needs the clock, and gets it. -->

  <!-- tf: world -> base_link from odometry (frame_publisher); the robot (base_link -> group_<g>, tool, tof) from
       robot_description, a URDF made here from vehicle.yaml and the arm (tools/robot_description.cpp), through
       robot_state_publisher, the tilt joints from joint_states (the JointStates nodelet, from $(arg joint_states_from)).
       One owner per transform. -->
  <param name="robot_description" command="$(find omav_inspection)/scripts/robot_description.py $(arg vehicle_config) '$(arg arm_pitch_deg)'"/>
  <node pkg="nodelet" type="nodelet" name="frame_publisher" args="$(arg load) omav_inspection/FramePublisher $(arg into)"
        respawn="$(arg respawn)" respawn_delay="2">
    <remap unless="$(arg standalone)" from="/clock" to="/clock_unused_by_loaders"/>
  </node>
  <node pkg="nodelet" type="nodelet" name="joint_states" args="$(arg load) omav_inspection/JointStates $(arg into)"
        respawn="$(arg respawn)" respawn_delay="2">
    <remap unless="$(arg standalone)" from="/clock" to="/clock_unused_by_loaders"/>
    <remap from="actuators" to="$(arg joint_states_from)"/>
    <param name="vehicle_config" value="$(arg vehicle_config)"/>
    <param if="$(eval arg('arm_pitch_deg') != '')" name="arm_pitch_deg" value="$(arg arm_pitch_deg)" type="double"/>
    <param name="max_rate_hz" value="$(arg joint_states_rate_hz)"/>
  </node>
  <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher" respawn="true"
        respawn_delay="2"/>
  <node pkg="nodelet" type="nodelet" name="wrench_estimator" args="$(arg load) omav_inspection/WrenchEstimator $(arg into)"
        respawn="$(arg respawn)" respawn_delay="2">
    <remap unless="$(arg standalone)" from="/clock" to="/clock_unused_by_loaders"/>
    <param name="vehicle_config" value="$(arg vehicle_config)"/>
    <param name="controller_config" value="$(arg controller_config)"/>
    <param if="$(eval arg('estimator') != '')" name="configuration" value="$(arg estimator)"/>
    <param if="$(eval arg('arm_pitch_deg') != '')" name="arm_pitch_deg" value="$(arg arm_pitch_deg)" type="double"/>
  </node>
  <node pkg="nodelet" type="nodelet" name="impedance_controller" args="$(arg load) omav_inspection/ImpedanceController $(arg into)"
        respawn="$(arg respawn)" respawn_delay="2">
    <remap unless="$(arg standalone)" from="/clock" to="/clock_unused_by_loaders"/>
    <param name="vehicle_config" value="$(arg vehicle_config)"/>
    <param name="controller_config" value="$(arg controller_config)"/>
    <param name="presets_config" value="$(arg presets_config)"/>
    <param if="$(eval arg('preset') != '')" name="preset" value="$(arg preset)"/>
    <param name="shape_setpoints" value="$(arg shape_setpoints)"/>
    <param if="$(eval arg('arm_pitch_deg') != '')" name="arm_pitch_deg" value="$(arg arm_pitch_deg)" type="double"/>
    <rosparam if="$(eval arg('hold_position_m') != '')" subst_value="true">
      initial_hold: {position_m: $(arg hold_position_m), yaw_deg: $(arg hold_yaw_deg)}
    </rosparam>
  </node>
  <node pkg="nodelet" type="nodelet" name="allocator" args="$(arg load) omav_inspection/Allocator $(arg into)"
        respawn="$(arg respawn)" respawn_delay="2">
    <remap unless="$(arg standalone)" from="/clock" to="/clock_unused_by_loaders"/>
    <param name="vehicle_config" value="$(arg vehicle_config)"/>
    <param name="start_in_flight" value="$(arg start_in_flight)"/>
    <param name="failed_rotors" type="yaml" value="$(arg failed_rotors)"/>
    <param name="controller_config" value="$(arg controller_config)"/>
    <param if="$(eval arg('arm_pitch_deg') != '')" name="arm_pitch_deg" value="$(arg arm_pitch_deg)" type="double"/>
  </node>
  <node pkg="nodelet" type="nodelet" name="surface_estimator" args="$(arg load) omav_inspection/SurfaceEstimator $(arg into)"
        respawn="$(arg respawn)" respawn_delay="2">
    <remap unless="$(arg standalone)" from="/clock" to="/clock_unused_by_loaders"/>
    <param name="vehicle_config" value="$(arg vehicle_config)"/>
    <param name="perception_config" value="$(arg perception_config)"/>
    <param if="$(eval arg('arm_pitch_deg') != '')" name="arm_pitch_deg" value="$(arg arm_pitch_deg)" type="double"/>
  </node>
  <node pkg="nodelet" type="nodelet" name="surface_planner" args="$(arg load) omav_inspection/SurfacePlanner $(arg into)"
        respawn="$(arg respawn)" respawn_delay="2">
    <remap unless="$(arg standalone)" from="/clock" to="/clock_unused_by_loaders"/>
    <param name="vehicle_config" value="$(arg vehicle_config)"/>
    <param name="controller_config" value="$(arg controller_config)"/>
    <param if="$(eval arg('arm_pitch_deg') != '')" name="arm_pitch_deg" value="$(arg arm_pitch_deg)" type="double"/>
    <param name="mission_yaml" value="$(arg mission_yaml)"/>
    <param name="mission_start_s" value="$(arg mission_start_s)" type="double"/>
    <!-- the impedance law along z_t (a contact step's force_n, the expected push): the controller's preset -->
    <param name="presets_config" value="$(arg presets_config)"/>
    <param if="$(eval arg('preset') != '')" name="preset" value="$(arg preset)"/>
  </node>
  <node pkg="nodelet" type="nodelet" name="ndt_mapper" args="$(arg load) omav_inspection/NdtMapper $(arg into)"
        respawn="$(arg respawn)" respawn_delay="2">
    <remap unless="$(arg standalone)" from="/clock" to="/clock_unused_by_loaders"/>
    <param name="map_path" value="$(arg ndt_map_path)"/>
  </node>
</launch>
