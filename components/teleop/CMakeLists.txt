# `ascento teleop`: a native operator client. Pure core (input state -> operator_command, the
# keyboard's keys, the virtual game controller's timeline, the parameters) plus the node with its
# devices: SDL2's GameController API, libspnav (spacenavd), the terminal.
ascento_core_library(NAME ascento_teleop_core
  SOURCES src/teleop.cpp src/teleop_config.cpp src/keyboard.cpp src/pad_timeline.cpp
  LIBS ascento_params ascento_data ascento_model)

ascento_add_test(NAME teleop_core_test SOURCES test/teleop_core_test.cpp
  LIBS ascento_teleop_core LABELS teleop TIMEOUT 30)

pkg_check_modules(SDL2 QUIET IMPORTED_TARGET sdl2>=2.24)
pkg_check_modules(SPNAV QUIET IMPORTED_TARGET spnav)
if(NOT SDL2_FOUND OR NOT SPNAV_FOUND)
  message(WARNING "teleop: SDL2 >= 2.24 (libsdl2-dev) or libspnav (libspnav-dev) not found: "
                  "ascento teleop is not built")
  return()
endif()

add_library(teleop_node OBJECT node/teleop_node.cpp node/gamepad.cpp node/spacemouse.cpp
            node/keyboard_device.cpp)
target_link_libraries(teleop_node PUBLIC ascento_teleop_core ascento_framework PkgConfig::SDL2
                      PkgConfig::SPNAV)
# Not an ascento_node_executable: the operator's client stays out of the robot's container (it
# would bring SDL and libspnav into it). It is a node process all the same (run_main: heartbeats,
# --describe, the framework's options).
add_executable(ascento-teleop node/teleop_main.cpp)
target_link_libraries(ascento-teleop PRIVATE teleop_node ascento_cli_args)
set_target_properties(ascento-teleop PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

if(NOT ASCENTO_BUILD_TESTS)
  return()
endif()

# A stand-in for spacenavd that speaks libspnav's protocol on a socket of the test's, sends the
# motion and button events a test asks for over a control socket, and can be killed.
add_executable(teleop_fake_spacenavd test/fake_spacenavd.cpp)
set_target_properties(teleop_fake_spacenavd PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/test_bin)

# The real ascento-teleop process over DDS: one executable, one ctest per case (each its own DDS
# domain, so they run side by side).
add_executable(teleop_dds_test test/teleop_dds_test.cpp)
target_link_libraries(teleop_dds_test PRIVATE ascento_framework ascento_testing GTest::gtest
                      GTest::gtest_main Threads::Threads)
target_include_directories(teleop_dds_test PRIVATE test)
set_target_properties(teleop_dds_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/test_bin)
add_dependencies(teleop_dds_test ascento-teleop teleop_fake_spacenavd ascento_cli)
foreach(case VirtualGamepad SpaceMouse BadInput)
  ascento_add_test(NAME teleop_dds_${case}_test
    COMMAND $<TARGET_FILE:teleop_dds_test> --gtest_filter=${case}.*
    LABELS teleop DDS TIMEOUT 120)
endforeach()

# The simulator, the balancing stack and ascento teleop in lockstep at most at wall speed.
if(ASCENTO_BUILD_SIM AND NOT ASCENTO_ONLY)
  add_executable(teleop_closed_loop_test test/teleop_closed_loop_test.cpp)
  target_link_libraries(teleop_closed_loop_test PRIVATE ascento_framework ascento_launch_overlay
                        ascento_testing GTest::gtest GTest::gtest_main Threads::Threads)
  target_include_directories(teleop_closed_loop_test PRIVATE test
                             ${PROJECT_SOURCE_DIR}/test/closed_loop)
  set_target_properties(teleop_closed_loop_test PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/test_bin)
  add_dependencies(teleop_closed_loop_test ascento-teleop teleop_fake_spacenavd ascento-launch
                   ascento_estimator ascento_lqr ascento_supervisor ascento_sim)
  ascento_add_test(NAME teleop_closed_loop_test COMMAND $<TARGET_FILE:teleop_closed_loop_test>
    LABELS teleop LOCKSTEP TIMEOUT 300)
endif()
