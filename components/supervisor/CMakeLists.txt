# The supervisor: mode manager, per-step fusion of the controllers' proposals, ownership of the
# actuators, setpoint gating and the safe state. Pure core plus the DDS node.
ascento_core_library(NAME ascento_supervisor_core
  SOURCES src/supervisor.cpp src/supervisor_params.cpp
  LIBS ascento_data ascento_model ascento_params ascento_stamp_ring)

add_library(supervisor_node OBJECT node/supervisor_node.cpp)
target_link_libraries(supervisor_node PUBLIC ascento_framework ascento_supervisor_core)
ascento_node_executable(NAME ascento_supervisor NODES supervisor_node)

ascento_add_test(NAME supervisor_core_test
  SOURCES test/supervisor_core_test.cpp test/supervisor_params_test.cpp
  LIBS ascento_supervisor_core ascento_process
  LABELS supervisor TIMEOUT 30)
if(TARGET supervisor_core_test)
  target_compile_definitions(supervisor_core_test PRIVATE
    ASCENTO_TEST_CONFIG_DIR="${ASCENTO_CONFIG_DIR}")
endif()
# Every member of every input message, malformed in turn: refused and counted, or clamped.
ascento_add_test(NAME supervisor_refusal_property_test
  SOURCES test/supervisor_refusal_property_test.cpp
  LIBS ascento_supervisor_core
  LABELS supervisor TIMEOUT 30)

# Functional: the real node process against stand-in peers over DDS; a private /dev/shm takes
# what the SIGKILLed peer leaves behind.
ascento_add_test(NAME supervisor_node_test
  SOURCES test/supervisor_node_test.cpp
  LIBS ascento_framework ascento_testing
  LABELS supervisor DDS PRIVATE_SHM TIMEOUT 120)
if(TARGET supervisor_node_test)
  # The stand-in estimator + LQR as a process of its own (killed by the test). Not made with
  # ascento_node_executable, so the container does not pick it up.
  add_executable(supervisor_test_peer ${PROJECT_SOURCE_DIR}/components/framework/src/node_main.cpp
                 test/test_peer_node.cpp)
  target_compile_definitions(supervisor_test_peer PRIVATE ASCENTO_DEFAULT_NODE="supervisor_test_peer")
  target_link_libraries(supervisor_test_peer PRIVATE ascento_framework)
  add_dependencies(supervisor_node_test ascento_supervisor supervisor_test_peer ascento-topic)
endif()

ascento_add_benchmark(NAME bench_supervisor SOURCES bench/bench_supervisor.cpp
  LIBS ascento_supervisor_core ascento_alloc_counter)
ascento_target_setup(TARGETS bench_supervisor
                     DEFINES ASCENTO_BENCH_CONFIG_DIR="${ASCENTO_CONFIG_DIR}")
