<launch>
  <!-- One experiment, headless, exits when done:
       roslaunch omav_inspection experiment.launch name:=rope_pull_3 results_dir:=$PWD/results
       The file config/experiments/<name>.yaml (or a path) names scene, arm, preset, estimation, reference,
       the pinned pulls, model-error overrides and its checks; results go to <results_dir>/<name>.{yaml,csv}.
       The onboard stack reads no experiment file: this launch file resolves the experiment's arm, preset and
       initial hold pose into the stack's plain parameters (scripts/experiment_param.py, like a
       robot_description made by a command); only the plant and the recorder read the file itself. -->
  <arg name="name"/>
  <arg name="results_dir" default="results"/>
  <arg name="seed" default="1"/>
  <arg name="rviz" default="false"/>
  <arg name="experiments_dir" default="$(find omav_inspection)/config/experiments"/>
  <arg name="required" default="true"/>        <!-- the run ends with the runner (false in rostests) -->
  <arg name="status_file" default=""/>         <!-- the runner writes "ok <results yaml>" or "failed: <reason>"
                                                    here: roslaunch exits 0 even when a required node fails -->
  <arg name="max_wall_s" default="600"/>       <!-- [s] wall time the run may take before the runner fails it -->
  <!-- the stack's gains (the K_I sweep of scripts/estimator_sweep.py hands it a copy with other gains) -->
  <arg name="controller_config" default="$(find omav_inspection)/config/controller.yaml"/>
  <arg name="record" default="false"/>        <!-- true: the run to a bag (launch/record.launch) -->
  <arg name="bag" default=""/>                <!-- its path; empty: omav_<date-time>.bag in ~/.ros -->
  <arg name="record_tof" default="false"/>    <!-- the ToF cloud too (about 28 MB per simulated second) -->
  <arg name="resolve" value="$(find omav_inspection)/scripts/experiment_param.py $(arg name) $(arg experiments_dir)"/>

  <include file="$(find omav_inspection)/launch/sim.launch">
    <arg name="preset" value=""/>             <!-- resolved below, from the experiment -->
    <arg name="estimator" value=""/>          <!-- resolved below, from the experiment -->
    <arg name="seed" value="$(arg seed)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="controller_config" value="$(arg controller_config)"/>
    <arg name="record" value="$(arg record)"/>
    <arg name="bag" value="$(arg bag)"/>
    <arg name="record_tof" value="$(arg record_tof)"/>
    <arg name="min_truth_subscribers" value="1"/>  <!-- the recorder below -->
  </include>

  <!-- The plant reads the experiment itself: scene, estimation, model errors, the pinned pulls. -->
  <param name="plant_sim/experiment" value="$(arg name)"/>
  <param name="plant_sim/experiments_dir" value="$(arg experiments_dir)"/>
  <!-- The experiment's choices as plain parameters of the onboard nodelets (and the plant's arm). -->
  <param name="joint_states/arm_pitch_deg" type="double" command="$(arg resolve) number arm_pitch_deg"/>
  <!-- replaces stack.launch's robot_description (made with vehicle.yaml's arm): the experiment's arm -->
  <param name="robot_description"
         command="$(find omav_inspection)/scripts/robot_description.py $(find omav_inspection)/config/vehicle.yaml --experiment $(arg name) $(arg experiments_dir)"/>
  <param name="wrench_estimator/arm_pitch_deg" type="double" command="$(arg resolve) number arm_pitch_deg"/>
  <param name="impedance_controller/arm_pitch_deg" type="double" command="$(arg resolve) number arm_pitch_deg"/>
  <param name="allocator/arm_pitch_deg" type="double" command="$(arg resolve) number arm_pitch_deg"/>
  <param name="surface_estimator/arm_pitch_deg" type="double" command="$(arg resolve) number arm_pitch_deg"/>
  <param name="plant_sim/arm_pitch_deg" type="double" command="$(arg resolve) number arm_pitch_deg"/>
  <param name="impedance_controller/preset" type="str" command="$(arg resolve) text preset"/>
  <!-- the wrench estimator's K_I: `estimator:` names a configuration of controller.yaml (default: the paper's) -->
  <param name="wrench_estimator/configuration" type="str" command="$(arg resolve) text estimator paper"/>
  <param name="surface_planner/preset" type="str" command="$(arg resolve) text preset"/>
  <!-- start: hover (the predictor starts at the hover command) or ground (landed, idle, shaped take-off) -->
  <param name="allocator/start_in_flight" type="bool" command="$(arg resolve) is start hover hover"/>
  <!-- rotor_failure: the plant stops the rotor at at_s; the allocator is told at declared_at_s (in place of ESC
       telemetry, which the stack does not have); -1: no failure -->
  <param name="allocator/declared_failure_rotor" type="int" command="$(arg resolve) integer rotor_failure.rotor -1"/>
  <param name="allocator/declared_failure_at_s" type="double" command="$(arg resolve) number rotor_failure.declared_at_s 0.0"/>
  <param name="impedance_controller/initial_hold/position_m" type="yaml" command="$(arg resolve) numbers reference.position_m"/>
  <param name="impedance_controller/initial_hold/yaw_deg" type="double" command="$(arg resolve) number reference.yaw_deg"/>
  <!-- A contact experiment's mission (`mission:`) for the surface planner, and the ToF camera it needs. -->
  <param name="surface_planner/arm_pitch_deg" type="double" command="$(arg resolve) number arm_pitch_deg"/>
  <param name="surface_planner/mission_yaml" type="str" command="$(arg resolve) yaml mission"/>
  <param name="surface_planner/mission_start_s" type="double" command="$(arg resolve) number mission_start_s 1.0"/>
  <param name="plant_sim/publish_tof" type="bool" command="$(arg resolve) has mission"/>

  <!-- no bond: a clean-clone CI run lost the recorder 42 s (sim) into rope_pull_5 to "Bond broken, exiting" (its
       loader's heartbeat missed on a busy 2-core machine); the manager unloaded it and the run went on without
       results until the test's time limit. The recorder ends with its manager, so nothing outlives the run. -->
  <node pkg="nodelet" type="nodelet" name="experiment_recorder" args="load omav_inspection/ExperimentRecorder omav_manager --no-bond"
        respawn="true" respawn_delay="2">
    <remap from="/clock" to="/clock_unused_by_loaders"/>  <!-- a loader needs no clock (stack.launch) -->
    <param name="experiment" value="$(arg name)"/>
    <param name="experiments_dir" value="$(arg experiments_dir)"/>
    <param name="results_dir" value="$(arg results_dir)"/>
    <param name="vehicle_config" value="$(find omav_inspection)/config/vehicle.yaml"/>
    <param name="arm_pitch_deg" type="double" command="$(arg resolve) number arm_pitch_deg"/>
    <param name="controller_config" value="$(arg controller_config)"/>
    <param name="presets_config" value="$(find omav_inspection)/config/impedance_presets.yaml"/>
    <param name="scenes_dir" value="$(find omav_inspection)/config/scenes"/>
  </node>
  <node pkg="omav_inspection" type="experiment_runner" name="experiment_runner" output="screen" required="$(arg required)">
    <param name="status_file" type="str" value="$(arg status_file)"/>
    <param name="max_wall_s" type="double" value="$(arg max_wall_s)"/>
  </node>
</launch>
