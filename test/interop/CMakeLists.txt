# Interoperability of the project's MCAP files with the MCAP ecosystem's TypeScript reader:
# a C++ program writes recordings of real CDR payloads (zstd, lz4, uncompressed) and the values
# as JSON; check_mcap.js decodes them with @mcap/core and @foxglove/omgidl-serialization and
# compares every field; and files written by @mcap/core's McapWriter are read back by the
# project's reader. The npm packages (exact versions, package-lock.json) are installed by the
# setup test into the build tree; scripts/setup.sh runs the same command beforehand.
if(NOT ASCENTO_BUILD_TESTS)
  return()
endif()
find_program(ASCENTO_NODE node)
find_program(ASCENTO_NPM npm)

add_executable(mcap_interop_writer mcap_interop_writer.cpp)
target_link_libraries(mcap_interop_writer PRIVATE ascento_mcap ascento_msgs ascento_cli_args)
add_executable(mcap_interop_reader mcap_interop_reader.cpp)
target_link_libraries(mcap_interop_reader PRIVATE ascento_mcap)
# The C++ side of a recording made by the recorder from live DDS: every message as the generated
# types read it, for check_mcap.js.
add_executable(mcap_interop_dump mcap_interop_dump.cpp)
target_link_libraries(mcap_interop_dump PRIVATE ascento_replay)
set_target_properties(mcap_interop_writer mcap_interop_reader mcap_interop_dump PROPERTIES
                      RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/test_bin)

if(NOT ASCENTO_NODE OR NOT ASCENTO_NPM)
  message(WARNING "node/npm not found: the MCAP interoperability test is not registered")
  return()
endif()

set(ASCENTO_INTEROP_NODE_DIR ${CMAKE_BINARY_DIR}/interop_node)
set(ASCENTO_INTEROP_DATA_DIR ${CMAKE_BINARY_DIR}/interop_data)

ascento_add_test(NAME mcap_interop_npm_setup LABELS record TIMEOUT 300
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/npm_setup.sh ${ASCENTO_INTEROP_NODE_DIR})
set_tests_properties(mcap_interop_npm_setup PROPERTIES FIXTURES_SETUP mcap_interop_npm)

ascento_add_test(NAME mcap_interop_write LABELS record TIMEOUT 60
  COMMAND $<TARGET_FILE:mcap_interop_writer> ${ASCENTO_INTEROP_DATA_DIR})
set_tests_properties(mcap_interop_write PROPERTIES FIXTURES_SETUP mcap_interop_data)

ascento_add_test(NAME mcap_interop LABELS record TIMEOUT 120
  COMMAND ${ASCENTO_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/check_mcap.js
          ${ASCENTO_INTEROP_NODE_DIR} ${ASCENTO_INTEROP_DATA_DIR})
set_tests_properties(mcap_interop PROPERTIES FIXTURES_REQUIRED "mcap_interop_npm;mcap_interop_data")

# The other direction: files written by @mcap/core's McapWriter, read by the project's reader.
ascento_add_test(NAME mcap_interop_ts_write LABELS record TIMEOUT 60
  COMMAND ${ASCENTO_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/write_mcap.js
          ${ASCENTO_INTEROP_NODE_DIR} ${ASCENTO_INTEROP_DATA_DIR})
set_tests_properties(mcap_interop_ts_write PROPERTIES
                     FIXTURES_REQUIRED "mcap_interop_npm;mcap_interop_data"
                     FIXTURES_SETUP mcap_interop_ts)

ascento_add_test(NAME mcap_interop_ts_read LABELS record TIMEOUT 60
  COMMAND $<TARGET_FILE:mcap_interop_reader> ${ASCENTO_INTEROP_DATA_DIR})
set_tests_properties(mcap_interop_ts_read PROPERTIES FIXTURES_REQUIRED "mcap_interop_data;mcap_interop_ts")

# A file the recorder wrote from live DDS in a lockstep closed-loop run (the replay regression's
# reference recording, zstd chunks): every message decoded by the TypeScript reader must match
# what the generated C++ types read from it.
set(ASCENTO_INTEROP_RECORDED_DIR ${CMAKE_BINARY_DIR}/interop_recorded)
ascento_add_test(NAME mcap_interop_recorded_dump LABELS record TIMEOUT 60
  COMMAND $<TARGET_FILE:mcap_interop_dump>
          ${PROJECT_SOURCE_DIR}/test/replay/data/closed_loop_reference.mcap
          ${ASCENTO_INTEROP_RECORDED_DIR})
set_tests_properties(mcap_interop_recorded_dump PROPERTIES FIXTURES_SETUP mcap_interop_recorded)
ascento_add_test(NAME mcap_interop_recorded LABELS record TIMEOUT 180
  COMMAND ${ASCENTO_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/check_mcap.js
          ${ASCENTO_INTEROP_NODE_DIR} ${ASCENTO_INTEROP_RECORDED_DIR})
set_tests_properties(mcap_interop_recorded PROPERTIES
                     FIXTURES_REQUIRED "mcap_interop_npm;mcap_interop_recorded")
