<launch>
  <!-- A recorded flight, replayed: the bag (record:=true of sim/experiment/vehicle.launch) plays on its own clock
       into a fresh wrench estimator (and, with surface:=true, a surface estimator) in a manager of their own; what
       they publish goes to /replay/<topic>, is written to `out`, and is compared with what the flight's stack
       published (scripts/replay.py prints the table of scripts/replay_diff.py, paired by stamp). Ends when the bag
       is done; the replay node's exit status says whether the replay matched.
         roslaunch omav_inspection replay.launch bag:=/tmp/flight.bag
       The replayed nodelets must be configured as the flight's were: pass the same estimator, arm_pitch_deg and
       configuration files. Nothing else may publish /clock or the played topics meanwhile (no plant, no stack). -->
  <arg name="bag"/>                                    <!-- the recorded bag -->
  <arg name="out" default="$(eval arg('bag')[:-4] + '_replay.bag')"/>  <!-- the replayed messages' bag -->
  <arg name="rate" default="1.0"/>                     <!-- [-] playback rate (the replay does not depend on it) -->
  <arg name="surface" default="false"/>                <!-- true: the surface estimator too (needs record_tof:=true) -->
  <arg name="tolerance" default="1e-9"/>               <!-- largest |recorded - replayed| that counts as equal -->
  <arg name="estimator" default="paper"/>              <!-- K_I configuration, as in the flight (stack.launch) -->
  <arg name="arm_pitch_deg" default=""/>               <!-- [deg] phi_t, as in the flight; empty: vehicle.yaml -->
  <arg name="vehicle_config" default="$(find omav_inspection)/config/vehicle.yaml"/>
  <arg name="controller_config" default="$(find omav_inspection)/config/controller.yaml"/>
  <arg name="perception_config" default="$(find omav_inspection)/config/perception.yaml"/>
  <arg name="manager" default="replay_manager"/>

  <param name="/use_sim_time" value="true"/>
  <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen" required="true"/>
  <group ns="replay_nodelets">
    <node pkg="nodelet" type="nodelet" name="wrench_estimator"
          args="load omav_inspection/WrenchEstimator /$(arg manager) --no-bond">
      <param name="vehicle_config" value="$(arg vehicle_config)"/>
      <param name="controller_config" value="$(arg controller_config)"/>
      <param name="configuration" value="$(arg estimator)"/>
      <param name="replay" value="true"/>  <!-- deep queues; samples judged by order, not by the player's clock -->
      <param if="$(eval arg('arm_pitch_deg') != '')" name="arm_pitch_deg" value="$(arg arm_pitch_deg)" type="double"/>
      <remap from="/replay_nodelets/odometry" to="/odometry"/>
      <remap from="/replay_nodelets/wrench_applied" to="/wrench_applied"/>
      <remap from="/replay_nodelets/wrench_estimate" to="/replay/wrench_estimate"/>
    </node>
    <node if="$(arg surface)" pkg="nodelet" type="nodelet" name="surface_estimator"
          args="load omav_inspection/SurfaceEstimator /$(arg manager) --no-bond">
      <param name="vehicle_config" value="$(arg vehicle_config)"/>
      <param name="perception_config" value="$(arg perception_config)"/>
      <param name="replay" value="true"/>
      <param if="$(eval arg('arm_pitch_deg') != '')" name="arm_pitch_deg" value="$(arg arm_pitch_deg)" type="double"/>
      <remap from="/replay_nodelets/tof/points" to="/tof/points"/>
      <remap from="/replay_nodelets/surface/estimate" to="/replay/surface/estimate"/>
      <remap from="/replay_nodelets/surface/markers" to="/replay/surface/markers"/>
      <remap from="/replay_nodelets/surface/points" to="/replay/surface/points"/>
    </node>
  </group>
  <node pkg="omav_inspection" type="replay.py" name="replay" output="screen" required="true">
    <param name="bag" value="$(arg bag)"/>
    <param name="out" value="$(arg out)"/>
    <param name="rate" value="$(arg rate)"/>
    <param name="tolerance" value="$(arg tolerance)"/>
    <!-- [output, its inputs...]: the inputs are played from the bag, the output compared -->
    <rosparam param="compared" subst_value="true">$(eval '[[/wrench_estimate, /odometry, /wrench_applied]' + (', [/surface/estimate, /tof/points]]' if arg('surface') else ']'))</rosparam>
  </node>
</launch>
