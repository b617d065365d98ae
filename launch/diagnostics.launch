<launch>
  <!-- The stack's /diagnostics grouped on /diagnostics_agg (config/diagnostics_aggregator.yaml: Estimation, Control,
       Actuation, Perception, Planning, Sim). Included by sim.launch and vehicle.launch (diagnostics_agg:=false
       leaves it out); `rosdiagnostic` prints the groups. -->
  <arg name="config" default="$(find omav_inspection)/config/diagnostics_aggregator.yaml"/>
  <node pkg="diagnostic_aggregator" type="aggregator_node" name="diagnostic_aggregator" output="log">
    <rosparam command="load" file="$(arg config)"/>
  </node>
</launch>
