# The stabilising LQR: DARE, gain schedule over the leg height, the saturated update with
# references, and the height controller's hip targets. Pure core; the DDS node comes separately.
ascento_core_library(NAME ascento_lqr_core
  SOURCES src/dare.cpp src/lqr_config.cpp src/gain_schedule.cpp src/lqr_controller.cpp
          src/height_controller.cpp src/reference_filter.cpp src/lqr_stage.cpp
  LIBS ascento_model ascento_data)

# Design tool: A, B, Q, R, K and closed-loop eigenvalues per height as YAML.
add_executable(ascento_lqr_design tools/lqr_design.cpp)
target_link_libraries(ascento_lqr_design PRIVATE ascento_lqr_core)

set(lqr_test_defs ASCENTO_TEST_CONFIG_DIR="${ASCENTO_CONFIG_DIR}")
ascento_add_test(NAME lqr_dare_test SOURCES test/dare_test.cpp LIBS ascento_lqr_core LABELS lqr TIMEOUT 30)
ascento_add_test(NAME lqr_schedule_test SOURCES test/schedule_test.cpp LIBS ascento_lqr_core
  LABELS lqr TIMEOUT 30)
ascento_add_test(NAME lqr_closed_loop_test SOURCES test/closed_loop_test.cpp LIBS ascento_lqr_core
  LABELS lqr TIMEOUT 60)
ascento_add_test(NAME lqr_stage_test SOURCES test/stage_test.cpp LIBS ascento_lqr_core
  LABELS lqr TIMEOUT 30)
ascento_add_test(NAME lqr_integral_test SOURCES test/integral_test.cpp LIBS ascento_lqr_core
  LABELS lqr TIMEOUT 60)
ascento_add_test(NAME lqr_lean_test SOURCES test/lean_test.cpp LIBS ascento_lqr_core
  LABELS lqr TIMEOUT 30)
ascento_add_test(NAME lqr_design_tool_test
  COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:ascento_lqr_design> -DCONFIG=${ASCENTO_CONFIG_DIR}
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/lqr_design_test.yaml
          -P ${CMAKE_CURRENT_SOURCE_DIR}/test/design_tool_test.cmake
  LABELS lqr TIMEOUT 30)
ascento_target_setup(TARGETS lqr_dare_test lqr_schedule_test lqr_closed_loop_test lqr_stage_test
                     lqr_integral_test lqr_lean_test
                     DEFINES ${lqr_test_defs} INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/test)

ascento_add_benchmark(NAME bench_lqr SOURCES bench/bench_lqr.cpp
  LIBS ascento_lqr_core ascento_alloc_counter)
ascento_target_setup(TARGETS bench_lqr DEFINES ASCENTO_BENCH_CONFIG_DIR="${ASCENTO_CONFIG_DIR}")

# The node: state_estimate + setpoint in, ctrl/lqr out.
add_library(lqr_node OBJECT node/lqr_node.cpp)
target_link_libraries(lqr_node PUBLIC ascento_lqr_core ascento_framework)
ascento_node_executable(NAME ascento_lqr NODES lqr_node)

ascento_add_test(NAME lqr_node_test SOURCES test/lqr_node_test.cpp
  LIBS ascento_lqr_core ascento_framework ascento_testing LABELS lqr DDS TIMEOUT 120)
if(TARGET lqr_node_test)
  add_dependencies(lqr_node_test ascento_lqr)
endif()
