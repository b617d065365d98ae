<class_libraries>
  <!-- The onboard flight stack: no MuJoCo, no experiment files. -->
  <library path="lib/libomav_flight_nodelets">
    <class name="omav_inspection/WrenchEstimator" type="omav_inspection::WrenchEstimatorNodelet" base_class_type="nodelet::Nodelet">
      <description>Momentum-based external wrench estimator (Eq. 2-3): odometry + wrench_applied to wrench_estimate.</description>
    </class>
    <class name="omav_inspection/ImpedanceController" type="omav_inspection::ImpedanceControllerNodelet" base_class_type="nodelet::Nodelet">
      <description>Selective impedance controller (Eq. 4-6): odometry + wrench_estimate + reference to command/wrench.</description>
    </class>
    <class name="omav_inspection/Allocator" type="omav_inspection::AllocatorNodelet" base_class_type="nodelet::Nodelet">
      <description>Tilt-rotor allocation: command/wrench to 12 rotor speeds and 6 tilt angles, within limits; publishes wrench_applied.</description>
    </class>
    <class name="omav_inspection/JointStates" type="omav_inspection::JointStatesNodelet" base_class_type="nodelet::Nodelet">
      <description>The groups' tilt as sensor_msgs/JointState (joints group_g_tilt of the robot_description) from actuators (command/actuators on the vehicle, ground_truth/actuators in sim), for robot_state_publisher and rviz.</description>
    </class>
    <class name="omav_inspection/SurfaceEstimator" type="omav_inspection::SurfaceEstimatorNodelet" base_class_type="nodelet::Nodelet">
      <description>ToF surface estimation (Section IV-D): tof/points to surface/estimate (contact point, normal, distance in the tool frame), surface/markers, surface/points.</description>
    </class>
    <class name="omav_inspection/SurfacePlanner" type="omav_inspection::SurfacePlannerNodelet" base_class_type="nodelet::Nodelet">
      <description>5 Hz surface pure-pursuit planner (Section IV-E): a mission of approach, contact, slide, path, dwell, measure, retreat, land on the surface estimate, to command/trajectory; contact_state from the wrench estimate; NDT readings gated by contact to ndt/points.</description>
    </class>
    <class name="omav_inspection/NdtMapper" type="omav_inspection::NdtMapperNodelet" base_class_type="nodelet::Nodelet">
      <description>NDT inspection result (Section VI-E): ndt/points to the half-cell potential map (ndt/map image, PNG) and ndt/markers, classes by ASTM C876.</description>
    </class>
    <class name="omav_inspection/FramePublisher" type="omav_inspection::FramePublisherNodelet" base_class_type="nodelet::Nodelet">
      <description>tf: static base_link to tool and tof from the vehicle model, world to base_link from odometry.</description>
    </class>
  </library>
  <!-- Recording, on the vehicle and in simulation (launch/record.launch). -->
  <library path="lib/libomav_record_nodelets">
    <class name="omav_inspection/FlightRecorder" type="omav_inspection::FlightRecorderNodelet" base_class_type="nodelet::Nodelet">
      <description>Flight recorder: a fixed topic set to a bag from inside the manager (in-process, deep queues, the lockstep plant waits for it): complete at any real-time factor.</description>
    </class>
  </library>
  <!-- Benchmark only (make bench): the flight chain's latency from odometry to command/actuators. -->
  <library path="lib/libomav_bench_nodelets">
    <class name="omav_inspection/ChainProbe" type="omav_inspection::ChainProbeNodelet" base_class_type="nodelet::Nodelet">
      <description>Bench: paces odometry on wall time and measures each sample's command/actuators arrival (p50/p99/max, dropped) to a JSON file (bench/chain_latency.launch).</description>
    </class>
  </library>
  <!-- Simulation only: the MuJoCo plant and the experiment recorder. -->
  <library path="lib/libomav_sim_nodelets">
    <class name="omav_inspection/PlantSim" type="omav_inspection::PlantSimNodelet" base_class_type="nodelet::Nodelet">
      <description>MuJoCo plant standing in for the hexarotor: /clock, odometry, ToF points, ground truth; lockstep or realtime.</description>
    </class>
    <class name="omav_inspection/ExperimentRecorder" type="omav_inspection::ExperimentRecorderNodelet" base_class_type="nodelet::Nodelet">
      <description>Experiments (sim): sends the reference, records ground truth and estimates, writes results/&lt;name&gt;.yaml and .csv.</description>
    </class>
  </library>
</class_libraries>
