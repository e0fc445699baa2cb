ascento_add_test(NAME framework_unit_test
  SOURCES params_test.cpp manifest_clock_test.cpp tools_test.cpp stamp_ring_test.cpp
    timeline_test.cpp latency_histogram_test.cpp
  LIBS ascento_params ascento_manifest ascento_clock ascento_msgs ascento_testing ascento_cli_args
    ascento_stamp_ring ascento_timeline
  LABELS framework)

ascento_add_test(NAME framework_dds_functional_test
  SOURCES dds_functional_test.cpp worker_test.cpp callback_gate_test.cpp
  LIBS ascento_framework ascento_testing
  LABELS framework DDS PRIVATE_SHM TIMEOUT 180)
add_dependencies(framework_dds_functional_test ascento_ping ascento_pong)

ascento_add_test(NAME framework_cli_test
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh ${CMAKE_BINARY_DIR}/bin
  LABELS framework DDS TIMEOUT 60)

ascento_add_test(NAME framework_controller_node_test
  SOURCES controller_node_test.cpp
  LIBS ascento_framework ascento_testing
  LABELS framework DDS TIMEOUT 60)
