# SPDX-License-Identifier: BSD-3-Clause
cmake_minimum_required(VERSION 3.16)
project(omav_inspection)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra -Wpedantic)

set(CATKIN_DEPS
  roscpp nodelet pluginlib std_msgs std_srvs geometry_msgs nav_msgs sensor_msgs trajectory_msgs
  diagnostic_msgs diagnostic_updater tf2_ros rosgraph_msgs dynamic_reconfigure visualization_msgs cv_bridge
  pcl_conversions actionlib actionlib_msgs rosbag_storage topic_tools)
find_package(catkin REQUIRED COMPONENTS ${CATKIN_DEPS} message_generation)
find_package(Eigen3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(mujoco REQUIRED)
find_package(PCL REQUIRED COMPONENTS common sample_consensus segmentation)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

add_message_files(DIRECTORY msg)
add_service_files(DIRECTORY srv)
add_action_files(DIRECTORY action)
generate_messages(DEPENDENCIES std_msgs geometry_msgs actionlib_msgs)
generate_dynamic_reconfigure_options(cfg/ImpedanceController.cfg)

set(mujoco_LIBRARIES mujoco::mujoco)  # for DEPENDS: the config defines only the target
catkin_package(
  INCLUDE_DIRS include
  LIBRARIES omav_core omav_perception omav_planning omav_sim omav_ndt omav_experiments omav_flight_nodelets omav_sim_nodelets omav_record_nodelets
  CATKIN_DEPENDS ${CATKIN_DEPS} message_runtime
  DEPENDS EIGEN3 YAML_CPP mujoco)

# ---- libraries by heavy dependency (README.md "Layout"); one class per file, no ROS below nodelets/ ----
# omav_core: Eigen + yaml-cpp only. What flies: types and parameters, allocation, estimation, control.
add_library(omav_core
  src/common/types.cpp
  src/common/yaml_reader.cpp
  src/common/refusals.cpp
  src/common/failsafe.cpp
  src/common/input_watchdog.cpp
  src/common/envelope.cpp
  src/common/vehicle_model.cpp
  src/common/robot_description.cpp
  src/common/rigid_body_dynamics.cpp
  src/allocation/forward_model.cpp
  src/allocation/allocator.cpp
  src/allocation/actuator_predictor.cpp
  src/allocation/force_envelope.cpp
  src/estimation/wrench_estimator.cpp
  src/control/impedance_presets.cpp
  src/control/impedance_controller.cpp
  src/control/setpoint_shaper.cpp)
target_include_directories(omav_core PUBLIC include)
target_include_directories(omav_core SYSTEM PUBLIC ${EIGEN3_INCLUDE_DIR})
target_link_libraries(omav_core PUBLIC yaml-cpp)

# omav_perception: + PCL. The ToF surface estimate (Section IV-D): PCL types, mean/covariance and eigen33.
add_library(omav_perception
  src/perception/surface_estimator.cpp
  src/perception/surface_estimator_config.cpp)
target_link_libraries(omav_perception PUBLIC omav_core ${PCL_COMMON_LIBRARIES})
target_include_directories(omav_perception SYSTEM PUBLIC ${PCL_INCLUDE_DIRS})

# omav_planning: Eigen + yaml-cpp (omav_core). Time-parameterised references (what command/trajectory carries, sampled by the
# controller), the surface planner (Section IV-E), its missions and the contact detector.
add_library(omav_planning
  src/planning/trajectory.cpp
  src/planning/surface_planner.cpp
  src/planning/contact_state.cpp
  src/planning/mission.cpp
  src/planning/ndt_gate.cpp)
target_link_libraries(omav_planning PUBLIC omav_core)

# omav_sim: + MuJoCo. The simulated machine: plant, scenes, MJCF, odometry noise, the ToF ray-caster.
add_library(omav_sim
  src/sim/odometry_noise.cpp
  src/sim/tof_raycaster.cpp
  src/sim/tof_camera_thread.cpp
  src/sim/plant_params.cpp
  src/sim/ndt_field.cpp
  src/sim/ndt_sensor.cpp
  src/sim/force_sensor.cpp
  src/sim/scene.cpp
  src/sim/mjcf_builder.cpp
  src/sim/plant_sim.cpp)
target_link_libraries(omav_sim PUBLIC omav_core mujoco::mujoco)

# omav_ndt: + OpenCV. The inspection's result (Section VI-E): half-cell potential classes (ASTM C876) and the
# potential map image drawn onboard from the measured points.
add_library(omav_ndt
  src/inspection/half_cell.cpp
  src/inspection/potential_map.cpp)
target_link_libraries(omav_ndt PUBLIC omav_core ${OpenCV_LIBRARIES})
target_include_directories(omav_ndt SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

# omav_experiments: experiment files, metrics, checks (no MuJoCo: the plant reads its part itself).
add_library(omav_experiments
  src/experiments/time_series.cpp
  src/experiments/checks.cpp
  src/experiments/contact_metrics.cpp
  src/experiments/experiment.cpp
  src/experiments/experiment_metrics.cpp
  src/experiments/impedance_law.cpp
  src/experiments/ndt_metrics.cpp)
target_link_libraries(omav_experiments PUBLIC omav_core omav_planning omav_ndt)

# ---- nodelets: thin ROS wrappers, one per file. Flight nodelets link no MuJoCo and read no experiment. ----
# The chain's callback queue (nodelets/chain_queue.h): its own library, so the flight and sim nodelets of one process
# share one instance.
add_library(omav_chain_queue nodelets/chain_queue.cpp)
target_link_libraries(omav_chain_queue ${catkin_LIBRARIES})
add_library(omav_flight_nodelets
  nodelets/wrench_estimator_nodelet.cpp
  nodelets/impedance_controller_nodelet.cpp
  nodelets/allocator_nodelet.cpp
  nodelets/frame_publisher_nodelet.cpp
  nodelets/joint_state_nodelet.cpp
  nodelets/surface_estimator_nodelet.cpp
  nodelets/surface_planner_nodelet.cpp
  nodelets/ndt_mapper_nodelet.cpp)
add_library(omav_sim_nodelets
  nodelets/plant_sim_nodelet.cpp
  nodelets/experiment_recorder_nodelet.cpp)
# The flight recorder (launch/record.launch): a bag from inside the manager (omav_core for its ParamLoader).
add_library(omav_record_nodelets nodelets/flight_recorder_nodelet.cpp)
target_link_libraries(omav_record_nodelets omav_core ${catkin_LIBRARIES})
# The chain's latency probe (make bench, bench/chain_latency.launch): never loaded by a flight or sim launch file.
add_library(omav_bench_nodelets bench/chain_probe_nodelet.cpp)
target_link_libraries(omav_bench_nodelets omav_chain_queue omav_core ${catkin_LIBRARIES})
target_link_libraries(omav_flight_nodelets omav_chain_queue omav_core omav_perception omav_planning omav_ndt ${catkin_LIBRARIES})
target_link_libraries(omav_sim_nodelets omav_chain_queue omav_sim omav_experiments omav_ndt ${catkin_LIBRARIES} ${OpenCV_LIBRARIES})
foreach(lib omav_chain_queue omav_flight_nodelets omav_sim_nodelets omav_record_nodelets omav_bench_nodelets)
  target_include_directories(${lib} SYSTEM PUBLIC ${catkin_INCLUDE_DIRS})
  add_dependencies(${lib} ${PROJECT_NAME}_generate_messages_cpp ${PROJECT_NAME}_gencfg ${catkin_EXPORTED_TARGETS})
endforeach()

# ---- stand-alone executables ----
add_executable(experiment_runner tools/experiment_runner.cpp)
target_include_directories(experiment_runner SYSTEM PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(experiment_runner ${catkin_LIBRARIES})
# The URDF for robot_description, made at launch from vehicle.yaml (no ROS: omav_core only).
add_executable(robot_description tools/robot_description.cpp)
target_link_libraries(robot_description omav_core)

install(TARGETS omav_core omav_perception omav_planning omav_sim omav_ndt omav_experiments omav_flight_nodelets omav_sim_nodelets
  omav_chain_queue omav_record_nodelets omav_bench_nodelets
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(TARGETS experiment_runner robot_description RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY config launch rviz DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# ---- tests: gtest per core class, rostest per nodelet, closed-loop scenarios (test/CMakeLists.txt) ----
if(CATKIN_ENABLE_TESTING)
  add_subdirectory(test)
endif()

# ---- libFuzzer targets (make fuzz: a clang build in build-fuzz/ with -DOMAV_FUZZ=ON), never by ctest ----
option(OMAV_FUZZ "build the libFuzzer targets of test/fuzz (clang)" OFF)
if(OMAV_FUZZ)
  add_subdirectory(test/fuzz)
endif()

# ---- benchmarks: bench/bench_<name>.cpp (Google Benchmark), run by `make bench`, never by ctest ----
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_custom_target(benchmarks)
  function(omav_add_benchmark name)
    add_executable(${name} EXCLUDE_FROM_ALL bench/${name}.cpp)
    target_link_libraries(${name} ${ARGN} benchmark::benchmark)
    target_compile_definitions(${name} PRIVATE OMAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    add_dependencies(benchmarks ${name})
  endfunction()
  omav_add_benchmark(bench_allocation omav_core)
  omav_add_benchmark(bench_control omav_core)
  omav_add_benchmark(bench_plant omav_sim)
  omav_add_benchmark(bench_plant_lockstep omav_sim)
  omav_add_benchmark(bench_surface omav_perception omav_sim ${PCL_SAMPLE_CONSENSUS_LIBRARIES}
                     ${PCL_SEGMENTATION_LIBRARIES})
endif()
