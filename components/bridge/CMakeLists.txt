# `ascento bridge`: the Foxglove WebSocket protocol over the stack's DDS topics, samples forwarded
# as the raw CDR they are (components/record's RawType and IDL catalogue). Boost.Beast (header
# only) serves HTTP and WebSocket, nlohmann-json reads and writes the protocol's JSON.
find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# One client's protocol messages, checked without sockets or DDS (also the fuzz target's).
add_library(ascento_bridge_client STATIC src/client_messages.cpp)
target_include_directories(ascento_bridge_client PUBLIC src)
target_link_libraries(ascento_bridge_client PUBLIC ascento_record_dds ascento_idl_cdr
                      nlohmann_json::nlohmann_json)

add_executable(ascento-bridge src/bridge_main.cpp src/foxglove_scene.cpp src/foxglove_map.cpp)
target_link_libraries(ascento-bridge PRIVATE ascento_bridge_client ascento_record_dds ascento_cli_args ascento_process Boost::headers
                      nlohmann_json::nlohmann_json Threads::Threads)
add_dependencies(ascento-bridge ascento-record)  # POST /api/record/start runs it
set_target_properties(ascento-bridge PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# The real bridge process and `ascento-topic pub` over Fast DDS, a Beast WebSocket client here.
ascento_add_test(NAME bridge_test
  SOURCES test/bridge_test.cpp
  LIBS ascento_record_dds ascento_testing ascento_process Boost::headers nlohmann_json::nlohmann_json
  LABELS bridge DDS TIMEOUT 180
  DEPENDS ascento-bridge ascento-topic ascento-record ascento-info)
ascento_target_setup(TARGETS bridge_test
  INCLUDES ${PROJECT_SOURCE_DIR}/components/record/test)

# The map, the planner's pose and path in Foxglove's schemas, from decoded samples (no DDS).
ascento_add_test(NAME bridge_map_test
  SOURCES test/foxglove_map_test.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/foxglove_map.cpp
  LIBS yaml-cpp nlohmann_json::nlohmann_json
  LABELS bridge)
ascento_target_setup(TARGETS bridge_map_test INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/src)
