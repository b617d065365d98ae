<launch>
  <!-- make bench (bench/chain_bench.py): the flight chain odometry -> WrenchEstimator -> ImpedanceController ->
       Allocator -> command/actuators with the ChainProbe (bench/chain_probe_nodelet.cpp) pacing odometry on wall
       time. standalone:=false: the four in one nodelet manager (how the stack flies); true: each in its own
       process (nodelet standalone), every hop over loopback TCP: the reference that says what the manager saves.
       Realtime: no /clock, stamps are wall time. The parameters are the stack's (stack.launch), in flight. -->
  <arg name="standalone" default="false"/>
  <arg name="rate_hz" default="250.0"/>         <!-- [Hz] odometry rate -->
  <arg name="samples" default="10000"/>         <!-- measured samples (after warmup_samples) -->
  <arg name="warmup_samples" default="500"/>
  <arg name="result_path"/>                     <!-- JSON the probe writes at the end -->
  <arg name="label" default="chain"/>
  <arg name="serve_chain" default="true"/>      <!-- true: the probe runs the chain on its own thread (ChainProbe) -->
  <arg name="manager" default="chain_manager"/>
  <arg name="num_worker_threads" default="4"/>  <!-- the manager's, as vehicle.launch and sim.launch set it -->
  <arg name="vehicle_config" default="$(find omav_inspection)/config/vehicle.yaml"/>
  <arg name="controller_config" default="$(find omav_inspection)/config/controller.yaml"/>
  <arg name="presets_config" default="$(find omav_inspection)/config/impedance_presets.yaml"/>

  <param name="/use_sim_time" value="false"/>
  <arg name="load" value="$(eval 'standalone' if arg('standalone') else 'load')"/>
  <arg name="into" value="$(eval '' if arg('standalone') else arg('manager') + ' --no-bond')"/>

  <node unless="$(arg standalone)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" required="true">
    <param name="num_worker_threads" value="$(arg num_worker_threads)"/>
  </node>
  <node pkg="nodelet" type="nodelet" name="wrench_estimator" args="$(arg load) omav_inspection/WrenchEstimator $(arg into)">
    <param name="vehicle_config" value="$(arg vehicle_config)"/>
    <param name="controller_config" value="$(arg controller_config)"/>
    <param name="configuration" value="paper"/>
  </node>
  <node pkg="nodelet" type="nodelet" name="impedance_controller" args="$(arg load) omav_inspection/ImpedanceController $(arg into)">
    <param name="vehicle_config" value="$(arg vehicle_config)"/>
    <param name="controller_config" value="$(arg controller_config)"/>
    <param name="presets_config" value="$(arg presets_config)"/>
    <param name="preset" value="rope_pull_5"/>
    <param name="shape_setpoints" value="true"/>
  </node>
  <node pkg="nodelet" type="nodelet" name="allocator" args="$(arg load) omav_inspection/Allocator $(arg into)">
    <param name="vehicle_config" value="$(arg vehicle_config)"/>
    <param name="controller_config" value="$(arg controller_config)"/>
    <param name="start_in_flight" value="true"/>
    <param name="failed_rotors" type="yaml" value="[]"/>
  </node>
  <node pkg="nodelet" type="nodelet" name="chain_probe" args="$(arg load) omav_inspection/ChainProbe $(arg into)">
    <param name="rate_hz" value="$(arg rate_hz)" type="double"/>
    <param name="samples" value="$(arg samples)" type="int"/>
    <param name="warmup_samples" value="$(arg warmup_samples)" type="int"/>
    <param name="result_path" value="$(arg result_path)"/>
    <param name="label" value="$(arg label)"/>
    <param name="serve_chain" value="$(arg serve_chain)"/>
  </node>
</launch>
