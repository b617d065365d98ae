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
  visualization_msgs diagnostic_msgs diagnostic_updater tf2 tf2_ros tf2_eigen rosgraph_msgs
  dynamic_reconfigure)
find_package(catkin REQUIRED COMPONENTS ${CATKIN_DEPS} message_generation)
find_package(Eigen3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(mujoco REQUIRED)

add_message_files(DIRECTORY msg)
add_service_files(DIRECTORY srv)
generate_messages(DEPENDENCIES std_msgs geometry_msgs)
generate_dynamic_reconfigure_options(cfg/ImpedanceController.cfg)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME}_core ${PROJECT_NAME}_nodelets
  CATKIN_DEPENDS ${CATKIN_DEPS} message_runtime)

# ---- ROS-free core: one class per file in src/, headers in include/omav_inspection/ ----
file(GLOB CORE_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(${PROJECT_NAME}_core ${CORE_SOURCES})
target_include_directories(${PROJECT_NAME}_core PUBLIC include)
target_include_directories(${PROJECT_NAME}_core SYSTEM PUBLIC ${EIGEN3_INCLUDE_DIR})
target_link_libraries(${PROJECT_NAME}_core PUBLIC yaml-cpp mujoco::mujoco)

# ---- nodelets: thin ROS wrappers, one per file in nodelets/ ----
file(GLOB NODELET_SOURCES CONFIGURE_DEPENDS nodelets/*.cpp)
add_library(${PROJECT_NAME}_nodelets ${NODELET_SOURCES})
target_include_directories(${PROJECT_NAME}_nodelets PUBLIC include)
target_include_directories(${PROJECT_NAME}_nodelets SYSTEM PUBLIC ${catkin_INCLUDE_DIRS})
target_link_libraries(${PROJECT_NAME}_nodelets ${PROJECT_NAME}_core ${catkin_LIBRARIES})
add_dependencies(${PROJECT_NAME}_nodelets ${PROJECT_NAME}_generate_messages_cpp ${PROJECT_NAME}_gencfg
  ${catkin_EXPORTED_TARGETS})

# ---- stand-alone executables (tools/), e.g. the experiment runner ----
file(GLOB TOOL_SOURCES CONFIGURE_DEPENDS tools/*.cpp)
foreach(src ${TOOL_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} ${PROJECT_NAME}_nodelets ${PROJECT_NAME}_core ${catkin_LIBRARIES})
  add_dependencies(${name} ${PROJECT_NAME}_generate_messages_cpp)
endforeach()

install(TARGETS ${PROJECT_NAME}_core ${PROJECT_NAME}_nodelets
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY config launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# ---- tests: test/test_<name>.cpp is a gtest of a core class; test/rostest_<name>.{test,cpp} a rostest ----
if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  file(GLOB GTEST_SOURCES CONFIGURE_DEPENDS test/test_*.cpp)
  foreach(src ${GTEST_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    catkin_add_gtest(${name} ${src} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    target_link_libraries(${name} ${PROJECT_NAME}_core gtest_main)
    target_compile_definitions(${name} PRIVATE OMAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endforeach()
  file(GLOB ROSTEST_LAUNCHES CONFIGURE_DEPENDS test/rostest_*.test)
  foreach(launch ${ROSTEST_LAUNCHES})
    get_filename_component(name ${launch} NAME_WE)
    add_rostest_gtest(${name} ${launch} test/${name}.cpp)
    target_link_libraries(${name} ${PROJECT_NAME}_core ${catkin_LIBRARIES})
    add_dependencies(${name} ${PROJECT_NAME}_generate_messages_cpp ${PROJECT_NAME}_nodelets)
  endforeach()
  # closed-loop scenarios: test/closed_loop_<experiment>.test runs that experiment file through the whole
  # stack and the plant; one checker (test/closed_loop_check.cpp) asserts the paper's and the law's numbers.
  catkin_add_executable_with_gtest(closed_loop_check test/closed_loop_check.cpp)
  target_link_libraries(closed_loop_check ${PROJECT_NAME}_core ${catkin_LIBRARIES})
  add_dependencies(closed_loop_check ${PROJECT_NAME}_nodelets experiment_runner)
  add_dependencies(tests closed_loop_check)
  file(GLOB CLOSED_LOOP_LAUNCHES CONFIGURE_DEPENDS test/closed_loop_*.test)
  foreach(launch ${CLOSED_LOOP_LAUNCHES})
    file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR} ${launch})
    add_rostest(${rel} DEPENDENCIES closed_loop_check)
  endforeach()
endif()

# ---- benchmarks: bench/bench_<name>.cpp (Google Benchmark), run by `make bench`, never by ctest ----
find_package(benchmark QUIET)
if(benchmark_FOUND)
  file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS bench/bench_*.cpp)
  add_custom_target(benchmarks)
  foreach(src ${BENCH_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} EXCLUDE_FROM_ALL ${src})
    target_link_libraries(${name} ${PROJECT_NAME}_core benchmark::benchmark)
    target_compile_definitions(${name} PRIVATE OMAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    add_dependencies(benchmarks ${name})
  endforeach()
endif()
