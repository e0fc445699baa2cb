# Replay regression of the estimator, LQR, jump, recovery and supervisor cores on committed
# closed-loop recordings (no DDS), the recorder as an expected reader of a lockstep run, and
# replay throughput.
if(NOT (TARGET ascento_estimator_core AND TARGET ascento_lqr_core AND TARGET ascento_jump_core
        AND TARGET ascento_recovery_core AND TARGET ascento_supervisor_core
        AND TARGET ascento_replay))
  return()
endif()

add_library(ascento_replay_check STATIC replay_check.cpp)
target_include_directories(ascento_replay_check PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ascento_replay_check PUBLIC ascento_replay ascento_idl_cdr
  ascento_estimator_core ascento_lqr_core ascento_jump_core ascento_recovery_core
  ascento_supervisor_core ascento_msgs ascento_params)

set(replay_reference ${CMAKE_CURRENT_SOURCE_DIR}/data/closed_loop_reference.mcap)
set(maneuvers_reference ${CMAKE_CURRENT_SOURCE_DIR}/data/maneuvers_reference.mcap)

add_executable(replay_check replay_check_main.cpp)
target_link_libraries(replay_check PRIVATE ascento_replay_check)
target_compile_definitions(replay_check PRIVATE ASCENTO_CONFIG_DIR="${ASCENTO_CONFIG_DIR}")
set_target_properties(replay_check PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

ascento_add_test(NAME replay_regression_test SOURCES replay_regression_test.cpp
  LIBS ascento_replay_check LABELS record TIMEOUT 60)
if(TARGET replay_regression_test)
  target_compile_definitions(replay_regression_test PRIVATE
    ASCENTO_REPLAY_REFERENCE="${replay_reference}" ASCENTO_TEST_CONFIG_DIR="${ASCENTO_CONFIG_DIR}")
endif()

ascento_add_test(NAME replay_maneuvers_test SOURCES replay_maneuvers_test.cpp
  LIBS ascento_replay_check LABELS record TIMEOUT 120)
if(TARGET replay_maneuvers_test)
  target_compile_definitions(replay_maneuvers_test PRIVATE
    ASCENTO_MANEUVERS_REFERENCE="${maneuvers_reference}"
    ASCENTO_TEST_CONFIG_DIR="${ASCENTO_CONFIG_DIR}")
endif()

if(TARGET ascento_sim AND TARGET ascento_recorder AND TARGET ascento_operator_script)
  ascento_add_test(NAME recorded_lockstep_test SOURCES recorded_lockstep_test.cpp
    LIBS ascento_replay_check ascento_testing LABELS record LOCKSTEP TIMEOUT 600)
  if(TARGET recorded_lockstep_test)
    add_dependencies(recorded_lockstep_test ascento-launch ascento_estimator ascento_lqr
      ascento_supervisor ascento_sim ascento_recorder ascento_operator_script)
  endif()
endif()

ascento_add_benchmark(NAME bench_replay SOURCES bench_replay.cpp LIBS ascento_replay_check)
if(TARGET bench_replay)
  target_compile_definitions(bench_replay PRIVATE ASCENTO_REPLAY_REFERENCE="${replay_reference}"
    ASCENTO_MANEUVERS_REFERENCE="${maneuvers_reference}"
    ASCENTO_BENCH_CONFIG_DIR="${ASCENTO_CONFIG_DIR}")
endif()
