<launch>
  <!-- One experiment, headless, exits when done:
       roslaunch omav_inspection experiment.launch name:=rope_pull_3 results_dir:=results
       The file config/experiments/<name>.yaml (or a path) names scene, arm, preset, estimation, reference,
       the pinned pulls and model-error overrides; results go to <results_dir>/<name>.{yaml,csv}. -->
  <arg name="name"/>
  <arg name="results_dir" default="results"/>
  <arg name="seed" default="1"/>
  <arg name="rviz" default="false"/>
  <arg name="publish_tof" default="false"/>   <!-- the rope pulls do not use the ToF camera -->
  <arg name="experiments_dir" default="$(find omav_inspection)/config/experiments"/>
  <arg name="required" default="true"/>        <!-- the run ends with the runner (false in rostests) -->

  <include file="$(find omav_inspection)/launch/sim.launch">
    <arg name="experiment" value="$(arg name)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="publish_tof" value="$(arg publish_tof)"/>
    <arg name="min_truth_subscribers" value="1"/>  <!-- the recorder below -->
  </include>

  <node pkg="nodelet" type="nodelet" name="experiment_recorder" args="load omav_inspection/ExperimentRecorder omav_manager">
    <param name="experiment" value="$(arg name)"/>
    <param name="experiments_dir" value="$(arg experiments_dir)"/>
    <param name="results_dir" value="$(arg results_dir)"/>
    <param name="vehicle_config" value="$(find omav_inspection)/config/vehicle.yaml"/>
    <param name="controller_config" value="$(find omav_inspection)/config/controller.yaml"/>
    <param name="presets_config" value="$(find omav_inspection)/config/impedance_presets.yaml"/>
  </node>
  <node pkg="omav_inspection" type="experiment_runner" name="experiment_runner" output="screen" required="$(arg required)"/>
</launch>
