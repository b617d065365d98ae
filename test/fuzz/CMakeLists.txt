# SPDX-License-Identifier: BSD-3-Clause
# libFuzzer targets (make fuzz, scripts/fuzz.sh): configured with clang and -DOMAV_FUZZ=ON in build-fuzz/, the whole
# project instrumented (-fsanitize=fuzzer-no-link,address,undefined), each target linked with -fsanitize=fuzzer.
# Not part of make test. One target per input of the stack; the seeds are in test/fuzz/corpus/<target>/.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "OMAV_FUZZ needs clang (libFuzzer): configure with CXX=clang++ (make fuzz does)")
endif()
add_custom_target(fuzz_targets)
function(omav_add_fuzzer name)
  add_executable(${name} EXCLUDE_FROM_ALL ${name}.cpp)
  target_link_libraries(${name} ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/nodelets)
  target_include_directories(${name} SYSTEM PRIVATE ${catkin_INCLUDE_DIRS}
                             ${CATKIN_DEVEL_PREFIX}/${CATKIN_GLOBAL_INCLUDE_DESTINATION})
  target_compile_definitions(${name} PRIVATE OMAV_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
  add_dependencies(${name} ${PROJECT_NAME}_generate_messages_cpp)
  add_dependencies(fuzz_targets ${name})
endfunction()
omav_add_fuzzer(fuzz_allocator omav_core)
omav_add_fuzzer(fuzz_controller omav_core)
omav_add_fuzzer(fuzz_estimator omav_core)
omav_add_fuzzer(fuzz_conversions omav_core omav_planning ${catkin_LIBRARIES})
omav_add_fuzzer(fuzz_yaml omav_core omav_perception omav_planning omav_sim omav_experiments)
omav_add_fuzzer(fuzz_surface omav_core omav_perception)
