# The launcher, the `ascento` command and the deployment tooling.

# The `ascento` entry point and the script subcommands, copied into build/bin beside the
# executables they run.
file(GLOB cli_scripts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/ascento*)
set(cli_outputs "")
foreach(s ${cli_scripts})
  get_filename_component(n ${s} NAME)
  add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/bin/${n}
    COMMAND ${CMAKE_COMMAND} -E copy ${s} ${CMAKE_BINARY_DIR}/bin/${n}
    DEPENDS ${s} VERBATIM)
  list(APPEND cli_outputs ${CMAKE_BINARY_DIR}/bin/${n})
endforeach()
add_custom_target(ascento_cli ALL DEPENDS ${cli_outputs})

add_subdirectory(launcher)
add_subdirectory(scenario)

# The container: one executable hosting every node type of the build, for composed deployments
# (`ascento_container --node estimator --node lqr --node supervisor`).
get_property(node_libs GLOBAL PROPERTY ASCENTO_NODE_LIBRARIES)
list(REMOVE_DUPLICATES node_libs)
if(node_libs)
  ascento_node_executable(NAME ascento_container NODES ${node_libs} DEFAULT supervisor)
endif()
# The same with the test-only nodes too (stand-in controller, test publishers, ping/pong), for
# composed tests and benchmarks.
get_property(test_node_libs GLOBAL PROPERTY ASCENTO_TEST_NODE_LIBRARIES)
list(REMOVE_DUPLICATES test_node_libs)
if(test_node_libs)
  ascento_node_executable(NAME ascento_test_container NODES ${node_libs} ${test_node_libs}
                          DEFAULT supervisor TEST_ONLY)
  # Counted allocations: the simulator reports its step thread's (the whole chain's when
  # every node is composed with it).
  target_link_libraries(ascento_test_container PRIVATE ascento_alloc_counter)
endif()
