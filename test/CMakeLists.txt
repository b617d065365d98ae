# SPDX-License-Identifier: BSD-3-Clause
# Three tiers (STYLE.md): gtest per core class, rostest per nodelet, closed-loop scenarios.
find_package(rostest REQUIRED)
find_package(tf2_msgs REQUIRED)  # rostest_frame_publisher reads /tf_static

# gtest of a core class: test/<name>.cpp linked against the core libraries it needs.
function(omav_add_gtest name)
  catkin_add_gtest(${name} ${name}.cpp WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} ${ARGN} gtest_main)
  target_compile_definitions(${name} PRIVATE OMAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()
omav_add_gtest(test_yaml_reader omav_core)
omav_add_gtest(test_vehicle_model omav_core)
# the generated URDF, parsed with urdfdom (as robot_state_publisher and rviz parse it)
find_package(urdfdom REQUIRED)
omav_add_gtest(test_robot_description omav_core ${urdfdom_LIBRARIES})
target_include_directories(test_robot_description SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})
omav_add_gtest(test_rigid_body_dynamics omav_core)
omav_add_gtest(test_failsafe omav_core)
omav_add_gtest(test_input_watchdog omav_core)
omav_add_gtest(test_chain_queue omav_chain_queue)  # nodelets/chain_queue.h: no master, the queue alone
omav_add_gtest(test_allocation omav_core)
omav_add_gtest(test_rotor_out_allocation omav_core)
omav_add_gtest(test_wrench_estimator omav_core)
omav_add_gtest(test_impedance_presets omav_core)
omav_add_gtest(test_impedance_controller omav_core)
omav_add_gtest(test_setpoint_shaper omav_core)
omav_add_gtest(test_trajectory omav_planning)
omav_add_gtest(test_surface_planner omav_planning)
omav_add_gtest(test_planner_measure omav_planning)
omav_add_gtest(test_ndt_gate omav_planning)
omav_add_gtest(test_force_envelope omav_core)
omav_add_gtest(test_mission omav_planning)
omav_add_gtest(test_odometry_noise omav_sim)
omav_add_gtest(test_tof_raycaster omav_sim)
omav_add_gtest(test_scene omav_sim)
omav_add_gtest(test_ndt_field omav_sim)
omav_add_gtest(test_ndt_sensor omav_sim)
omav_add_gtest(test_force_sensor omav_sim)
omav_add_gtest(test_plant_params omav_sim)
omav_add_gtest(test_mjcf_builder omav_sim)
omav_add_gtest(test_plant_sim omav_sim)
omav_add_gtest(test_surface_estimator omav_perception omav_sim)
omav_add_gtest(test_half_cell omav_ndt)
omav_add_gtest(test_potential_map omav_ndt)
omav_add_gtest(test_experiment omav_experiments)
omav_add_gtest(test_checks omav_experiments)
omav_add_gtest(test_experiment_metrics omav_experiments)
omav_add_gtest(test_contact_metrics omav_experiments)
omav_add_gtest(test_ndt_metrics omav_experiments)
omav_add_gtest(test_impedance_law omav_experiments)
# experiment.launch record:=true, then replay.launch twice: every sample in the bag, the replayed estimate equal to
# the recorded one, two replays identical (its own ROS master on port 11497)
add_test(NAME test_record_replay_py COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/test/test_record_replay.py 11497)
# Both slots: its replays and its ToF flight are paced on wall time. Once the lockstep runs beside it took their
# whole core (issue 18: no more waiting on wake-ups), a rate-5 replay missed its first 146 samples under ctest -j2
# (the replay's start-up, issue 17) and a lockstep recording left no bag once; alone it passes.
set_tests_properties(test_record_replay_py PROPERTIES PROCESSORS 2)
# the force evaluation's analysis (scripts/force_eval.py) on made-up results with known answers
add_test(NAME test_force_eval_py COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/test/test_force_eval.py)
# the figures and index.html of scripts/report.py on made-up results with known phases, and its bad inputs
add_test(NAME test_report_py COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/test/test_report.py)

# rostest of one nodelet in a real manager: test/<name>.test starts it, test/<name>.cpp asserts.
function(omav_add_rostest name)
  add_rostest_gtest(${name} ${name}.test ${name}.cpp)
  target_include_directories(${name} SYSTEM PRIVATE ${catkin_INCLUDE_DIRS} ${tf2_msgs_INCLUDE_DIRS})
  target_link_libraries(${name} omav_core ${catkin_LIBRARIES})
  add_dependencies(${name} ${PROJECT_NAME}_generate_messages_cpp ${ARGN})
endfunction()
omav_add_rostest(rostest_allocator omav_flight_nodelets)
omav_add_rostest(rostest_wrench_estimator omav_flight_nodelets)
omav_add_rostest(rostest_impedance_controller omav_flight_nodelets)
omav_add_rostest(rostest_frame_publisher omav_flight_nodelets robot_description)
omav_add_rostest(rostest_plant omav_flight_nodelets omav_sim_nodelets)
omav_add_rostest(rostest_surface_estimator omav_flight_nodelets)
omav_add_rostest(rostest_surface_planner omav_flight_nodelets)
omav_add_rostest(rostest_ndt omav_flight_nodelets)
omav_add_rostest(rostest_surface_whiteboard omav_flight_nodelets omav_sim_nodelets)
# the stack's nodelets outlive a stalled loader process (loaded without a bond: launch/stack.launch)
omav_add_rostest(rostest_loader_stall omav_flight_nodelets)
# nodelets loaded while their diagnostics timers fire on a running sim clock: all load, report, and survive
omav_add_rostest(rostest_load_race omav_flight_nodelets)

# The CTest name add_rostest gives a launch file: its path without the source (or binary) directory, / as _.
function(omav_rostest_name launch out)
  set(relative ${launch})
  foreach(prefix "${PROJECT_SOURCE_DIR}/" "${PROJECT_BINARY_DIR}/")
    string(FIND "${relative}" "${prefix}" at)
    if(at EQUAL 0)
      string(LENGTH "${prefix}" length)
      string(SUBSTRING "${relative}" ${length} -1 relative)
    endif()
  endforeach()
  string(REPLACE "/" "_" relative ${relative})
  set(${out} _ctest_${PROJECT_NAME}_rostest_${relative} PARENT_SCOPE)
endfunction()
# rostest_ndt's node plays samples, estimates and readings on separate topics, paced on wall time (no delivery
# order between topics): beside two closed-loop runs under ctest -j2 (load ~12) a reading moved from off_surface to
# settling. It takes both slots, as the fault cases do (20 s).
omav_rostest_name(${CMAKE_CURRENT_SOURCE_DIR}/rostest_ndt.test ndt_test)
set_tests_properties(${ndt_test} PROPERTIES PROCESSORS 2)

# closed-loop scenarios: one rostest per experiment file, instantiated from test/closed_loop.test.in. It runs
# the experiment through the whole stack and the plant; closed_loop_check asserts the file's `checks:`. A
# check against another experiment's results (`{experiment: <name>, ...}`) makes that experiment's test a
# fixture of this one, so it runs first and writes into the same results directory.
catkin_add_executable_with_gtest(closed_loop_check closed_loop_check.cpp)
target_include_directories(closed_loop_check SYSTEM PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(closed_loop_check omav_experiments ${catkin_LIBRARIES})
add_dependencies(closed_loop_check omav_flight_nodelets omav_sim_nodelets experiment_runner)
add_dependencies(tests closed_loop_check)
set(RESULTS_DIR ${PROJECT_BINARY_DIR}/closed_loop_results)
# Every closed-loop run starts from an empty results directory, so no check reads another run's results.
add_test(NAME closed_loop_results_cleared COMMAND ${CMAKE_COMMAND} -E rm -rf ${RESULTS_DIR})
set_tests_properties(closed_loop_results_cleared PROPERTIES FIXTURES_SETUP closed_loop_results)
file(GLOB EXPERIMENT_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/config/experiments/*.yaml)
foreach(file ${EXPERIMENT_FILES})
  get_filename_component(EXPERIMENT ${file} NAME_WE)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${file})  # its checks may name other experiments
  set(launch ${PROJECT_BINARY_DIR}/closed_loop_${EXPERIMENT}.test)
  configure_file(closed_loop.test.in ${launch} @ONLY)
  add_rostest(${launch} DEPENDENCIES closed_loop_check)
  omav_rostest_name(${launch} test_name)
  # The experiments its checks compare with ({experiment: <name>, ...}, the key or name possibly quoted;
  # comment lines skipped) run first, as fixtures.
  file(STRINGS ${file} references REGEX "^[^#]*[\"']?experiment[\"']? *: *[\"']?[A-Za-z0-9_]+")
  set(fixtures closed_loop_results)
  foreach(line ${references})
    string(REGEX MATCH "[\"']?experiment[\"']? *: *[\"']?([A-Za-z0-9_]+)" _ ${line})
    list(APPEND fixtures closed_loop_${CMAKE_MATCH_1})
  endforeach()
  set_tests_properties(${test_name} PROPERTIES FIXTURES_SETUP closed_loop_${EXPERIMENT} FIXTURES_REQUIRED "${fixtures}")
  # The force evaluations (an `analysis:`) compare their RMSEs across runs (fast against K_I = 1). They ran alone
  # (PROCESSORS 2) while the surface estimator and the planner ran beside the lockstep chain (a force_eval_2 beside
  # another run held its contact 3 s: fx RMSE 1.18 instead of 1.38); the plant now waits for both, and a
  # force_eval_2 beside contact_ndt is bit-identical to one alone.
endforeach()

# rviz with rviz/omav.rviz on a running force_eval_1 under Xvfb: a screenshot in contact, not blank, every display's
# colour in it (issue 15); the image stays in test_results/omav_inspection/rviz_screenshot.png
set(IMAGE ${PROJECT_BINARY_DIR}/test_results/${PROJECT_NAME}/rviz_screenshot.png)
set(RESULTS ${PROJECT_BINARY_DIR}/rviz_screenshot_results)
configure_file(rviz_screenshot.test.in ${PROJECT_BINARY_DIR}/rviz_screenshot.test @ONLY)
add_rostest(${PROJECT_BINARY_DIR}/rviz_screenshot.test DEPENDENCIES experiment_runner robot_description)
omav_rostest_name(${PROJECT_BINARY_DIR}/rviz_screenshot.test rviz_test_name)
set_tests_properties(${rviz_test_name} PROPERTIES PROCESSORS 2)  # rviz renders in software beside the run

# static checks of the tree: formatted as .clang-format says; the core includes no ROS header
add_test(NAME code_format COMMAND ${PROJECT_SOURCE_DIR}/scripts/check_code.sh format)
add_test(NAME core_is_ros_free COMMAND ${PROJECT_SOURCE_DIR}/scripts/check_code.sh ros-free)

# --- fault-injection suite (begin) ---
# One rostest per fault, instantiated from test/fault_injection.test.in: the onboard stack (stack.launch) in one
# manager on sim time, and fault_injection (one gtest node, the fault chosen by its ~fault) playing the plant in
# lockstep, injecting the fault and asserting the stack's reaction (every actuator command finite and within the
# limits of config/vehicle.yaml, the diagnostics counters, recovery). ctest -R fault_ runs the suite.
catkin_add_executable_with_gtest(fault_injection fault_injection.cpp fault_injection_tof.cpp)
target_include_directories(fault_injection SYSTEM PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(fault_injection omav_core ${catkin_LIBRARIES})
add_dependencies(fault_injection ${PROJECT_NAME}_generate_messages_cpp omav_flight_nodelets)
add_dependencies(tests fault_injection)
set(FAULT_NAMES
  huge_wrench nan_wrench huge_twist poison_twist absurd_trajectory huge_fz far_reference jump_1km roll_20nm
  odometry_dropout nan_burst_then_dropout estimator_dead stale_reference wrong_frame time_backwards
  odometry_future frozen_stamps early_clock stamp_lag odometry_flood rotor_out invalid_params_at_load invalid_reconfigure
  tof_empty tof_all_nan tof_degenerate)
# The refused vehicle file: config/vehicle.yaml with rotor_spin_direction [1e30, -1] and nothing else changed,
# so the stack refuses it for that value alone.
set(FAULT_DIR ${PROJECT_BINARY_DIR}/fault_injection)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/config/vehicle.yaml)
file(READ ${PROJECT_SOURCE_DIR}/config/vehicle.yaml vehicle_yaml)
string(REGEX REPLACE "(rotor_spin_direction:[ ]*)\\[[^]\n]*\\]" "\\1[1e30, -1]" invalid_spin_yaml "${vehicle_yaml}")
if(invalid_spin_yaml STREQUAL vehicle_yaml)
  message(FATAL_ERROR "fault_invalid_params_at_load: no rotor_spin_direction list in config/vehicle.yaml to break")
endif()
file(WRITE ${FAULT_DIR}/vehicle_invalid_spin.yaml "${invalid_spin_yaml}")
foreach(FAULT ${FAULT_NAMES})
  set(FAULT_VEHICLE_CONFIG "$(find omav_inspection)/config/vehicle.yaml")
  set(FAULT_CONTROLLER_CONFIG "$(find omav_inspection)/config/controller.yaml")
  if(FAULT STREQUAL "invalid_params_at_load")
    set(FAULT_VEHICLE_CONFIG ${FAULT_DIR}/vehicle_invalid_spin.yaml)
  endif()
  configure_file(fault_injection.test.in ${FAULT_DIR}/fault_${FAULT}.test @ONLY)
  add_rostest(${FAULT_DIR}/fault_${FAULT}.test DEPENDENCIES fault_injection)
  # The harness plays the plant on wall-time waits (kAnswerWait_s, kIdleWait_s): a test beside it that loads both
  # cores can starve the stack past them (seen under ctest -j2: fault_tof_all_nan and fault_nan_burst_then_dropout
  # next to a long closed-loop run). Each fault case takes both of ctest's slots: it runs alone.
  omav_rostest_name(${FAULT_DIR}/fault_${FAULT}.test fault_test)
  set_tests_properties(${fault_test} PROPERTIES PROCESSORS 2)
endforeach()
# launch/vehicle.launch with remapped driver topics, driven by the same node (its odometry_dropout case).
add_rostest(rostest_vehicle_launch.test DEPENDENCIES fault_injection)
omav_rostest_name(${CMAKE_CURRENT_SOURCE_DIR}/rostest_vehicle_launch.test vehicle_launch_test)
set_tests_properties(${vehicle_launch_test} PROPERTIES PROCESSORS 2)  # the same harness: alone
# --- fault-injection suite (end) ---

# A run that cannot run fails and says why (experiment_runner's ~status_file): a refused preset, the wall-time
# bound, a normal run; its own master on a free port.
add_test(NAME experiment_refusal COMMAND ${PROJECT_SOURCE_DIR}/test/experiment_refusal.sh ${PROJECT_BINARY_DIR})
set_tests_properties(experiment_refusal PROPERTIES TIMEOUT 900)
