<?xml version="1.0"?>
<package format="2">
  <name>omav_inspection</name>
  <version>0.1.0</version>
  <description>
    Onboard flight stack of an omnidirectional tilt-rotor aerial manipulator for contact-based
    inspection (Bodie et al., RSS 2019): momentum-based wrench estimation, selective impedance
    control, tilt-rotor allocation, ToF surface estimation, surface pure-pursuit planning and a MuJoCo
    plant simulation, as nodelets in one manager.
  </description>
  <maintainer email="omav-team@example.com">omav_inspection team</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <build_depend>eigen</build_depend>
  <exec_depend>message_runtime</exec_depend>

  <!-- libraries the code includes and links (CMakeLists.txt CATKIN_DEPS, Eigen, yaml-cpp, MuJoCo) -->
  <depend>roscpp</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>trajectory_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>rosgraph_msgs</depend>
  <depend>tf2_ros</depend>
  <depend>dynamic_reconfigure</depend>
  <depend>visualization_msgs</depend>
  <depend>cv_bridge</depend>
  <depend>pcl_conversions</depend>
  <depend>actionlib</depend>
  <depend>actionlib_msgs</depend>
  <depend>rosbag_storage</depend>
  <depend>topic_tools</depend>
  <depend>libpcl-all-dev</depend>
  <depend>yaml-cpp</depend>
  <depend>mujoco</depend>

  <!-- run time: rviz for sim.launch rviz:=true; PyYAML for scripts/experiment_param.py and demo_table.py -->
  <exec_depend>rviz</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- launch/diagnostics.launch: /diagnostics grouped on /diagnostics_agg -->
  <exec_depend>diagnostic_aggregator</exec_depend>

  <!-- the force evaluation (scripts/force_eval.py, run by its closed-loop tests): the paper's Butterworth filter -->
  <test_depend>python3-numpy</test_depend>
  <test_depend>python3-scipy</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>gtest</test_depend>
  <test_depend>tf2_msgs</test_depend>

  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
