<launch>
  <!-- The parameters of one of each flight nodelet whose diagnostics read what onInit() builds, named
       <type>_$(arg copy), with a report every 1 ms of ROS time. rostest_load_race loads them itself, once its
       clock runs (test/rostest_load_race.test includes this four times). -->
  <arg name="copy"/>
  <arg name="vehicle_config" value="$(find omav_inspection)/config/vehicle.yaml"/>
  <arg name="controller_config" value="$(find omav_inspection)/config/controller.yaml"/>
  <group ns="surface_planner_$(arg copy)">
    <param name="vehicle_config" value="$(arg vehicle_config)"/>
    <param name="controller_config" value="$(arg controller_config)"/>
    <param name="mission_yaml" value="[{step: contact, depth_m: 0.1}]"/>
    <param name="diagnostic_period" value="0.001"/>
  </group>
  <group ns="wrench_estimator_$(arg copy)">
    <param name="vehicle_config" value="$(arg vehicle_config)"/>
    <param name="controller_config" value="$(arg controller_config)"/>
    <param name="diagnostic_period" value="0.001"/>
  </group>
  <group ns="impedance_controller_$(arg copy)">
    <param name="vehicle_config" value="$(arg vehicle_config)"/>
    <param name="controller_config" value="$(arg controller_config)"/>
    <param name="presets_config" value="$(find omav_inspection)/config/impedance_presets.yaml"/>
    <param name="preset" value="rope_pull_5"/>
    <param name="diagnostic_period" value="0.001"/>
  </group>
  <group ns="allocator_$(arg copy)">
    <param name="vehicle_config" value="$(arg vehicle_config)"/>
    <param name="controller_config" value="$(arg controller_config)"/>
    <param name="diagnostic_period" value="0.001"/>
  </group>
  <group ns="surface_estimator_$(arg copy)">
    <param name="vehicle_config" value="$(arg vehicle_config)"/>
    <param name="perception_config" value="$(find omav_inspection)/config/perception.yaml"/>
    <param name="diagnostic_period" value="0.001"/>
  </group>
  <group ns="joint_states_$(arg copy)">
    <param name="vehicle_config" value="$(arg vehicle_config)"/>
    <param name="diagnostic_period" value="0.001"/>
  </group>
  <group ns="ndt_mapper_$(arg copy)">
    <param name="diagnostic_period" value="0.001"/>
  </group>
</launch>
