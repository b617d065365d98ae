<launch>
  <!-- The stack flying the MuJoCo plant, all nodelets in one manager, on the plant's /clock:
       stack.launch (the onboard nodelets, unchanged) plus the plant.
       roslaunch omav_inspection sim.launch scene:=whiteboard arm_pitch_deg:=90 mode:=lockstep rviz:=false -->
  <arg name="scene" default="free_flight"/>          <!-- name in config/scenes or a path -->
  <arg name="arm_pitch_deg" default=""/>             <!-- [deg] phi_t; empty: tool.pitch_deg of vehicle.yaml -->
  <arg name="preset" default="rope_pull_5"/>         <!-- Table III row (config/impedance_presets.yaml) -->
  <arg name="estimator" default="paper"/>        <!-- K_I: paper | a configuration of controller.yaml (fast) -->
  <arg name="diagnostics_agg" default="true"/>   <!-- /diagnostics grouped on /diagnostics_agg (diagnostics.launch) -->
  <arg name="record" default="false"/>           <!-- true: the flight to a bag (record.launch: its topics) -->
  <arg name="bag" default=""/>                   <!-- the bag's path; empty: omav_<date-time>.bag in ~/.ros -->
  <arg name="record_tof" default="false"/>       <!-- the ToF cloud too (about 28 MB per simulated second) -->
  <arg name="hold_position_m" default=""/>           <!-- [m] "[x, y, z]": pose held until a reference; empty: first odometry -->
  <arg name="hold_yaw_deg" default="0.0"/>           <!-- [deg] -->
  <arg name="start" default="hover"/>                <!-- hover: at the scene's start, rotors at hover speed |
                                                          ground: landed below it, rotors at idle, then take-off -->
  <arg name="mode" default="lockstep"/>              <!-- lockstep (deterministic, as fast as the stack) | realtime -->
  <arg name="estimation" default=""/>                <!-- external | onboard; empty: plant.yaml / experiment -->
  <arg name="seed" default="1"/>                     <!-- odometry and ToF noise seed -->
  <arg name="publish_tof" default="true"/>
  <arg name="rviz" default="false"/>
  <arg name="vehicle_config" default="$(find omav_inspection)/config/vehicle.yaml"/>
  <arg name="plant_config" default="$(find omav_inspection)/config/plant.yaml"/>
  <arg name="controller_config" default="$(find omav_inspection)/config/controller.yaml"/>
  <arg name="manager" default="omav_manager"/>
  <arg name="mission_yaml" default=""/>              <!-- the surface planner's mission (stack.launch) -->
  <arg name="mission_start_s" default="0.0"/>        <!-- [s] sim time of its first update -->
  <arg name="min_truth_subscribers" default="0"/>  <!-- lockstep waits for this many ground-truth recorders -->
  <arg name="lockstep_waits_for"
       default="[wrench_estimator, impedance_controller, allocator, surface_estimator, surface_planner]"/>
  <!-- lockstep publishes its first sample once these nodelets of the stack have set ~wired (all their topics
       connected): the whole stack, so a nodelet that loads late on a busy machine cannot miss the start of a
       mission (or its first clouds) and change the run -->
  <arg name="max_real_time_factor" default="0.0"/>  <!-- [-] lockstep at most this fast (e.g. 1 to watch rviz); 0: as fast as the stack -->
  <arg name="lockstep_timeout_s" default="5.0"/>   <!-- [s] wall time the plant waits for the actuators of a sample (and for a surface estimate or the planner's progress) -->

  <param name="/use_sim_time" value="true"/>
  <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen" required="true">
    <param name="num_worker_threads" value="4"/>
    <!-- The plant sets this process's clock itself as it publishes /clock (plant_sim_nodelet.cpp publishClock):
         roscpp's own update from /clock, a thread wake-up later, is remapped to a topic nobody publishes. -->
    <remap from="/clock" to="/clock_set_by_plant_sim"/>
  </node>

  <include file="$(find omav_inspection)/launch/stack.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="vehicle_config" value="$(arg vehicle_config)"/>
    <arg name="controller_config" value="$(arg controller_config)"/>
    <arg name="arm_pitch_deg" value="$(arg arm_pitch_deg)"/>
    <arg name="preset" value="$(arg preset)"/>
    <arg name="estimator" value="$(arg estimator)"/>
    <arg name="hold_position_m" value="$(arg hold_position_m)"/>
    <arg name="hold_yaw_deg" value="$(arg hold_yaw_deg)"/>
    <arg name="start_in_flight" value="$(eval arg('start') == 'hover')"/>
    <arg name="mission_yaml" value="$(arg mission_yaml)"/>
    <arg name="mission_start_s" value="$(arg mission_start_s)"/>
    <arg name="joint_states_from" value="ground_truth/actuators"/>  <!-- the plant's servos, not the command -->
  </include>

  <!-- no bond, and a failed load is retried, like the stack's nodelets (stack.launch) -->
  <node pkg="nodelet" type="nodelet" name="plant_sim" args="load omav_inspection/PlantSim $(arg manager) --no-bond"
        output="screen" respawn="true" respawn_delay="2">
    <remap from="/clock" to="/clock_unused_by_loaders"/>  <!-- a loader needs no clock (stack.launch) -->
    <param name="vehicle_config" value="$(arg vehicle_config)"/>
    <param if="$(eval arg('arm_pitch_deg') != '')" name="arm_pitch_deg" value="$(arg arm_pitch_deg)" type="double"/>
    <param name="plant_config" value="$(arg plant_config)"/>
    <param name="scene" value="$(arg scene)"/>
    <param name="start" value="$(arg start)"/>
    <param name="scenes_dir" value="$(find omav_inspection)/config/scenes"/>
    <param name="mode" value="$(arg mode)"/>
    <param name="estimation" value="$(arg estimation)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="publish_tof" value="$(arg publish_tof)"/>
    <param name="min_truth_subscribers" value="$(arg min_truth_subscribers)"/>
    <!-- with record:=true the flight recorder too: the bag holds the run from its first sample -->
    <rosparam param="lockstep_waits_for" subst_value="true">$(eval arg('lockstep_waits_for').strip()[:-1] + (', flight_recorder]' if arg('record') else ']'))</rosparam>
    <param name="lockstep_timeout_s" value="$(arg lockstep_timeout_s)"/>
    <param name="lockstep_max_real_time_factor" value="$(arg max_real_time_factor)" type="double"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find omav_inspection)/rviz/omav.rviz"/>
  <include if="$(arg diagnostics_agg)" file="$(find omav_inspection)/launch/diagnostics.launch"/>
  <include if="$(arg record)" file="$(find omav_inspection)/launch/record.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="bag" value="$(arg bag)"/>
    <arg name="record_tof" value="$(arg record_tof)"/>
    <arg name="simulated" value="true"/>
  </include>
</launch>
