# The component framework: parameters (no DDS), and the node runtime every component uses.

# Parameters: YAML into validated structs. No DDS, so cores and tools may use it.
ascento_core_library(NAME ascento_params SOURCES src/params.cpp LIBS yaml-cpp)

# Starting and waiting for child processes (launcher, scenario runner, tests): no DDS.
add_library(ascento_process STATIC src/process.cpp)
target_include_directories(ascento_process PUBLIC include)
target_link_libraries(ascento_process PUBLIC Threads::Threads)

# The command lines of the `ascento` tools: no DDS.
add_library(ascento_cli_args STATIC src/cli.cpp)
target_include_directories(ascento_cli_args PUBLIC include)

# Matching samples of several topics by stamp (estimator, supervisor): header only, no DDS.
ascento_core_library(NAME ascento_stamp_ring)

# Time sources and loop statistics: no DDS either.
ascento_core_library(NAME ascento_clock SOURCES src/clock.cpp src/loop_stats.cpp)

# The per-step timeline of a process (ASCENTO_TRACE) and its reader: no DDS.
add_library(ascento_trace STATIC src/trace.cpp)
target_include_directories(ascento_trace PUBLIC include)
target_link_libraries(ascento_trace PUBLIC ascento_clock Threads::Threads)
add_library(ascento_timeline STATIC src/timeline.cpp)
target_link_libraries(ascento_timeline PUBLIC ascento_trace)
add_executable(ascento-timeline tools/timeline_main.cpp)
target_link_libraries(ascento-timeline PRIVATE ascento_timeline ascento_cli_args)

# The topic manifest (config/topics.yaml), embedded at build time so a deployed node needs no path
# to find it; `--manifest FILE` still overrides it.
set(embedded ${CMAKE_CURRENT_BINARY_DIR}/embedded_config.cpp)
add_custom_command(
  OUTPUT ${embedded}
  COMMAND ${CMAKE_COMMAND} -DOUT=${embedded}
          -DMANIFEST=${ASCENTO_CONFIG_DIR}/topics.yaml -DQOS=${ASCENTO_CONFIG_DIR}/dds_profiles.xml
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_config.cmake
  DEPENDS ${ASCENTO_CONFIG_DIR}/topics.yaml ${ASCENTO_CONFIG_DIR}/dds_profiles.xml
          ${CMAKE_CURRENT_SOURCE_DIR}/embed_config.cmake
  COMMENT "Embedding the topic manifest and QoS profiles"
  VERBATIM)
add_library(ascento_manifest STATIC src/manifest.cpp ${embedded})
target_include_directories(ascento_manifest PUBLIC include)
target_link_libraries(ascento_manifest PUBLIC ascento_params ascento_data)

# The DDS node runtime.
add_library(ascento_framework STATIC
  src/callback_gate.cpp
  src/context.cpp
  src/node.cpp
  src/registry.cpp
  src/runtime.cpp
  src/security.cpp
  src/signals.cpp
  src/shm_cleanup.cpp
  src/worker.cpp)
target_include_directories(ascento_framework PUBLIC include)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
target_link_libraries(ascento_framework PUBLIC ascento_msgs ascento_manifest ascento_params
                      ascento_clock ascento_trace fastrtps fastcdr Threads::Threads PkgConfig::SYSTEMD)

# The example nodes (ping / pong): the framework's own demo and its latency benchmark's peers.
add_library(ascento_example_nodes OBJECT examples/ping_pong_nodes.cpp)
target_link_libraries(ascento_example_nodes PUBLIC ascento_framework)
ascento_node_executable(NAME ascento_ping NODES ascento_example_nodes TEST_ONLY)
ascento_node_executable(NAME ascento_pong NODES ascento_example_nodes TEST_ONLY)

add_subdirectory(testing)
add_subdirectory(test)
