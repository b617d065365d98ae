<launch>
  <!-- The onboard stack on the vehicle computer: a nodelet manager and stack.launch, no plant. The inputs and
       outputs are remapped to the real drivers:
         odometry           nav_msgs/Odometry world -> base_link, twist in base_link (VI estimator or motion
                            capture; 250 Hz)
         command/actuators  omav_inspection/Actuators to the flight-controller bridge
         tof/points         the ToF driver's cloud (for the surface estimator, once it exists)
       roslaunch omav_inspection vehicle.launch odometry_topic:=/vio/odometry actuators_topic:=/fc/actuators
       Wall time by default (use_sim_time:=true for a bag or a simulator that publishes /clock). -->
  <arg name="manager" default="omav_manager"/>
  <arg name="standalone" default="false"/>          <!-- true: every nodelet in its own process, no manager -->
  <arg name="num_worker_threads" default="4"/>
  <arg name="arm_pitch_deg" default=""/>            <!-- [deg] phi_t of the mounted arm; empty: vehicle.yaml -->
  <arg name="preset" default="rope_pull_5"/>        <!-- Table III row -->
  <arg name="estimator" default="paper"/>        <!-- K_I: paper | a configuration of controller.yaml (fast) -->
  <arg name="diagnostics_agg" default="true"/>   <!-- /diagnostics grouped on /diagnostics_agg (diagnostics.launch) -->
  <arg name="record" default="false"/>           <!-- true: the flight to a bag (record.launch: its topics) -->
  <arg name="bag" default=""/>                   <!-- the bag's path; empty: omav_<date-time>.bag in ~/.ros -->
  <arg name="record_tof" default="false"/>       <!-- the ToF cloud too (about 28 MB per second of flight) -->
  <arg name="hold_position_m" default=""/>          <!-- [m] "[x, y, z]" held until a reference; empty: first odometry -->
  <arg name="hold_yaw_deg" default="0.0"/>          <!-- [deg] -->
  <arg name="start_in_flight" default="false"/>      <!-- true: engaged in hover by a pilot (predictor at hover) -->
  <arg name="failed_rotors" default="[]"/>           <!-- rotors known failed (index 2 g + r), e.g. "[4]"; eleven carry it -->
  <arg name="odometry_topic" default="odometry"/>
  <arg name="actuators_topic" default="command/actuators"/>
  <arg name="tof_topic" default="tof/points"/>
  <arg name="use_sim_time" default="false"/>
  <arg name="vehicle_config" default="$(find omav_inspection)/config/vehicle.yaml"/>
  <arg name="controller_config" default="$(find omav_inspection)/config/controller.yaml"/>

  <param name="/use_sim_time" value="$(arg use_sim_time)"/>
  <remap from="odometry" to="$(arg odometry_topic)"/>
  <remap from="command/actuators" to="$(arg actuators_topic)"/>
  <remap from="tof/points" to="$(arg tof_topic)"/>

  <node unless="$(arg standalone)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager"
        output="screen" required="true">
    <param name="num_worker_threads" value="$(arg num_worker_threads)"/>
  </node>
  <include file="$(find omav_inspection)/launch/stack.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="standalone" value="$(arg standalone)"/>
    <arg name="vehicle_config" value="$(arg vehicle_config)"/>
    <arg name="controller_config" value="$(arg controller_config)"/>
    <arg name="arm_pitch_deg" value="$(arg arm_pitch_deg)"/>
    <arg name="preset" value="$(arg preset)"/>
    <arg name="estimator" value="$(arg estimator)"/>
    <arg name="hold_position_m" value="$(arg hold_position_m)"/>
    <arg name="hold_yaw_deg" value="$(arg hold_yaw_deg)"/>
    <arg name="start_in_flight" value="$(arg start_in_flight)"/>
    <arg name="failed_rotors" value="$(arg failed_rotors)"/>
  </include>
  <include if="$(arg diagnostics_agg)" file="$(find omav_inspection)/launch/diagnostics.launch"/>
  <include if="$(arg record)" file="$(find omav_inspection)/launch/record.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="bag" value="$(arg bag)"/>
    <arg name="record_tof" value="$(arg record_tof)"/>
    <arg name="standalone" value="$(arg standalone)"/>
  </include>
</launch>
