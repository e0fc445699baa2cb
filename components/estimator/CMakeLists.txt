# The state estimator: Kalman filters on the IMU, wheel and hip encoders (pure core), the
# input synchronizer (exact stamp match for lockstep, latest-within-age for hardware) and the node.
ascento_core_library(NAME ascento_estimator_core
  SOURCES src/estimator_params.cpp src/estimator.cpp src/stages.cpp src/attitude.cpp
    src/synchronizer.cpp src/resting.cpp
  LIBS ascento_model ascento_params ascento_data ascento_stamp_ring)

add_library(estimator_node OBJECT node/estimator_node.cpp)
target_link_libraries(estimator_node PUBLIC ascento_framework ascento_estimator_core)
ascento_node_executable(NAME ascento_estimator NODES estimator_node)

# Test helpers: synthetic truth and sensors from the pendulum model.
set(estimator_test_defs ASCENTO_TEST_CONFIG_DIR="${ASCENTO_CONFIG_DIR}")

ascento_add_test(NAME estimator_core_test
  SOURCES test/estimator_test.cpp test/saturation_test.cpp test/synthetic.cpp
  LIBS ascento_estimator_core LABELS estimator TIMEOUT 60)
ascento_add_test(NAME estimator_sync_test
  SOURCES test/synchronizer_test.cpp test/params_test.cpp test/synthetic.cpp
  LIBS ascento_estimator_core LABELS estimator TIMEOUT 30)
ascento_add_test(NAME estimator_stages_test
  SOURCES test/stages_test.cpp test/resting_test.cpp test/synthetic.cpp
  LIBS ascento_estimator_core LABELS estimator TIMEOUT 30)
# Recorded to and read from MCAP as the recorder does (the record component's writer, reader and
# embedded IDL schemas; no DDS at run time).
ascento_add_test(NAME estimator_replay_test
  SOURCES test/replay_test.cpp test/synthetic.cpp
  LIBS ascento_estimator_core ascento_replay ascento_record_dds LABELS estimator TIMEOUT 60)

# The node over DDS, fed by a stand-in sensor process.
if(ASCENTO_BUILD_TESTS)
  add_executable(estimator_sensor_stand_in test/sensor_stand_in.cpp)
  target_link_libraries(estimator_sensor_stand_in PRIVATE ascento_framework ascento_cli_args)
  set_target_properties(estimator_sensor_stand_in PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/test_bin)
endif()
ascento_add_test(NAME estimator_node_dds_test
  SOURCES test/node_dds_test.cpp
  LIBS ascento_framework ascento_testing LABELS estimator DDS TIMEOUT 90)
if(TARGET estimator_node_dds_test)
  add_dependencies(estimator_node_dds_test ascento_estimator estimator_sensor_stand_in)
  target_compile_definitions(estimator_node_dds_test PRIVATE
    ASCENTO_STAND_IN="$<TARGET_FILE:estimator_sensor_stand_in>")
endif()

ascento_target_setup(TARGETS estimator_core_test estimator_sync_test estimator_stages_test
                     estimator_replay_test estimator_node_dds_test
                     DEFINES ${estimator_test_defs} INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/test)

ascento_add_benchmark(NAME bench_estimator SOURCES bench/bench_estimator.cpp test/synthetic.cpp
  LIBS ascento_estimator_core ascento_alloc_counter)
if(TARGET bench_estimator)
  target_compile_definitions(bench_estimator PRIVATE ${estimator_test_defs})
  target_include_directories(bench_estimator PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/test)
endif()
