<launch>
  <!-- The onboard stack: frames, wrench estimator, impedance controller, allocator. Loaded into an existing
       nodelet manager; sim.launch adds the plant, vehicle.launch (later) the real drivers. -->
  <arg name="manager" default="omav_manager"/>
  <arg name="vehicle_config" default="$(find omav_inspection)/config/vehicle.yaml"/>
  <arg name="controller_config" default="$(find omav_inspection)/config/controller.yaml"/>
  <arg name="presets_config" default="$(find omav_inspection)/config/impedance_presets.yaml"/>
  <arg name="arm_pitch_deg" default=""/>   <!-- [deg] phi_t; empty: from the experiment, else vehicle.yaml -->
  <arg name="preset" default="rope_pull_5"/>
  <arg name="experiment" default=""/>
  <arg name="experiments_dir" default="$(find omav_inspection)/config/experiments"/>

  <node pkg="nodelet" type="nodelet" name="frame_publisher" args="load omav_inspection/FramePublisher $(arg manager)">
    <param name="vehicle_config" value="$(arg vehicle_config)"/>
    <param name="arm_pitch_deg" value="$(arg arm_pitch_deg)" type="str"/>
    <param name="experiment" value="$(arg experiment)"/>
    <param name="experiments_dir" value="$(arg experiments_dir)"/>
  </node>
  <node pkg="nodelet" type="nodelet" name="wrench_estimator" args="load omav_inspection/WrenchEstimator $(arg manager)">
    <param name="vehicle_config" value="$(arg vehicle_config)"/>
    <param name="controller_config" value="$(arg controller_config)"/>
    <param name="arm_pitch_deg" value="$(arg arm_pitch_deg)" type="str"/>
    <param name="experiment" value="$(arg experiment)"/>
    <param name="experiments_dir" value="$(arg experiments_dir)"/>
  </node>
  <node pkg="nodelet" type="nodelet" name="impedance_controller" args="load omav_inspection/ImpedanceController $(arg manager)">
    <param name="vehicle_config" value="$(arg vehicle_config)"/>
    <param name="controller_config" value="$(arg controller_config)"/>
    <param name="presets_config" value="$(arg presets_config)"/>
    <param name="preset" value="$(arg preset)"/>
    <param name="arm_pitch_deg" value="$(arg arm_pitch_deg)" type="str"/>
    <param name="experiment" value="$(arg experiment)"/>
    <param name="experiments_dir" value="$(arg experiments_dir)"/>
  </node>
  <node pkg="nodelet" type="nodelet" name="allocator" args="load omav_inspection/Allocator $(arg manager)">
    <param name="vehicle_config" value="$(arg vehicle_config)"/>
    <param name="arm_pitch_deg" value="$(arg arm_pitch_deg)" type="str"/>
    <param name="experiment" value="$(arg experiment)"/>
    <param name="experiments_dir" value="$(arg experiments_dir)"/>
  </node>
</launch>
