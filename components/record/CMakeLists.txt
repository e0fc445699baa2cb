# MCAP file format core (writer and reader, written from the MCAP specification), its tests and
# benchmark. The recorder and player nodes build on `ascento_mcap`.
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)

ascento_core_library(NAME ascento_mcap
  SOURCES src/encoding.cpp src/writer.cpp src/reader.cpp
  LIBS PkgConfig::ZSTD PkgConfig::LZ4)

ascento_add_test(NAME mcap_test
  SOURCES test/mcap_roundtrip_test.cpp test/mcap_corner_test.cpp
  LIBS ascento_mcap
  LABELS record TIMEOUT 60)

ascento_add_benchmark(NAME bench_mcap SOURCES bench/bench_mcap.cpp LIBS ascento_mcap)

# ---- DDS side (issue 9): IDL-driven CDR codec, recorder, player, topic tools ----

# Pure core: the CDR decoder/encoder driven by the IDL parser (idl/parser), topic selection and
# sequence-gap counting. No DDS.
ascento_core_library(NAME ascento_idl_cdr
  SOURCES src/cdr.cpp src/selection.cpp
  LIBS ascento_idl_parser yaml-cpp)

# Replay API (for_each<T> over a recording, generated types, Fast CDR only).
add_library(ascento_replay INTERFACE)
target_include_directories(ascento_replay INTERFACE include)
target_link_libraries(ascento_replay INTERFACE ascento_mcap ascento_msgs fastcdr)

# Raw (untyped) DDS samples and the embedded IDL catalogue.
add_library(ascento_record_dds STATIC src/raw_dds.cpp)
target_include_directories(ascento_record_dds PUBLIC include)
target_link_libraries(ascento_record_dds PUBLIC ascento_idl_cdr ascento_mcap ascento_framework)

add_library(recorder_node OBJECT node/recorder_node.cpp)
target_link_libraries(recorder_node PUBLIC ascento_record_dds)
add_library(player_node OBJECT node/player_node.cpp)
target_link_libraries(player_node PUBLIC ascento_record_dds)
ascento_node_executable(NAME ascento_recorder NODES recorder_node)
ascento_node_executable(NAME ascento_player NODES player_node)

# `ascento record`, `ascento play`: the nodes behind a ROS 2-like command line.
add_executable(ascento-record cli/record_main.cpp)
target_link_libraries(ascento-record PRIVATE recorder_node ascento_record_dds ascento_cli_args)
add_executable(ascento-play cli/play_main.cpp)
target_link_libraries(ascento-play PRIVATE player_node ascento_record_dds ascento_cli_args)
add_executable(ascento-topic cli/topic_main.cpp)
target_link_libraries(ascento-topic PRIVATE ascento_record_dds ascento_cli_args)
add_executable(ascento-info cli/info_main.cpp)
target_link_libraries(ascento-info PRIVATE ascento_mcap ascento_cli_args)
set_target_properties(ascento-record ascento-play ascento-topic ascento-info PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# A publisher of many topics at a fixed rate for the recorder's tests and benchmark.
add_library(record_test_publisher_node OBJECT test/test_publisher_node.cpp)
target_link_libraries(record_test_publisher_node PUBLIC ascento_framework ascento_idl_cdr)
ascento_node_executable(NAME ascento_record_test_publisher NODES record_test_publisher_node TEST_ONLY)

ascento_add_test(NAME idl_cdr_test
  SOURCES test/idl_cdr_test.cpp
  LIBS ascento_record_dds ascento_replay
  LABELS record TIMEOUT 60)

ascento_add_test(NAME record_dds_test
  SOURCES test/record_dds_test.cpp
  LIBS ascento_record_dds ascento_replay ascento_testing
  LABELS record DDS TIMEOUT 120)

ascento_add_test(NAME record_cli_test
  SOURCES test/record_cli_test.cpp
  LIBS ascento_record_dds ascento_replay ascento_testing
  LABELS record DDS TIMEOUT 120)

ascento_add_benchmark(NAME bench_recorder SOURCES bench/bench_recorder.cpp
  LIBS ascento_record_dds ascento_replay ascento_testing ascento_cli_args)
