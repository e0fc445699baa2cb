# Closed-loop tests of the stack against the Bullet simulator in lockstep, started by the launcher.
if(NOT (TARGET ascento_estimator AND TARGET ascento_supervisor AND TARGET ascento_sim))
  return()
endif()
add_executable(closed_loop_rogue rogue.cpp ${PROJECT_SOURCE_DIR}/components/framework/src/node_main.cpp)
target_compile_definitions(closed_loop_rogue PRIVATE ASCENTO_DEFAULT_NODE="rogue")
target_link_libraries(closed_loop_rogue PRIVATE ascento_framework)
set_target_properties(closed_loop_rogue PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/test_bin)

# Each test writes its deployment from a committed base (config/deployments) and an overlay
# (stack_run.hpp, launch/overlay.hpp).
set(closed_loop_libs ascento_framework ascento_launch_overlay ascento_testing)
set(closed_loop_deps ascento-launch ascento_estimator ascento_lqr ascento_supervisor ascento_sim
    ascento_operator_script ascento_container closed_loop_rogue)
ascento_add_test(NAME supervisor_closed_loop_test SOURCES supervisor_closed_loop_test.cpp
  LIBS ${closed_loop_libs} LABELS supervisor LOCKSTEP TIMEOUT 900)
add_dependencies(supervisor_closed_loop_test ${closed_loop_deps})
ascento_add_test(NAME estimator_closed_loop_test SOURCES estimator_closed_loop_test.cpp
  LIBS ${closed_loop_libs} LABELS estimator LOCKSTEP TIMEOUT 900)
add_dependencies(estimator_closed_loop_test ${closed_loop_deps})

# The jump and recovery controllers in the closed loop (issue 8): every component its own process.
if(TARGET ascento_jump AND TARGET ascento_recovery)
  ascento_add_test(NAME jump_closed_loop_test SOURCES jump_closed_loop_test.cpp
    LIBS ${closed_loop_libs} LABELS jump LOCKSTEP TIMEOUT 600)
  add_dependencies(jump_closed_loop_test ${closed_loop_deps} ascento_jump ascento_recovery)
  ascento_add_test(NAME recovery_closed_loop_test SOURCES recovery_closed_loop_test.cpp
    LIBS ${closed_loop_libs} LABELS recovery LOCKSTEP TIMEOUT 600)
  add_dependencies(recovery_closed_loop_test ${closed_loop_deps} ascento_jump ascento_recovery)
endif()

# No allocation on the 1 kHz path: the stack composed and split, counted per thread.
ascento_add_test(NAME stack_allocation_test SOURCES allocation_test.cpp
  LIBS ascento_testing LABELS framework LOCKSTEP TIMEOUT 600)
add_dependencies(stack_allocation_test ascento_test_container)
