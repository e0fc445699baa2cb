# The jump controller (paper IV-B): pure core (phase machine, take-off model) and the DDS node.
ascento_core_library(NAME ascento_jump_core
  SOURCES src/jump_config.cpp src/takeoff_model.cpp src/jump_controller.cpp src/tof_input.cpp
          src/calibration.cpp
  LIBS ascento_model ascento_data)

ascento_add_test(NAME jump_core_test SOURCES test/jump_core_test.cpp
  LIBS ascento_jump_core ascento_testing LABELS jump TIMEOUT 60)
ascento_add_test(NAME jump_takeoff_test SOURCES test/takeoff_test.cpp test/tof_input_test.cpp
  test/calibration_test.cpp
  LIBS ascento_jump_core ascento_testing LABELS jump TIMEOUT 60)
ascento_target_setup(TARGETS jump_core_test jump_takeoff_test
                     DEFINES ASCENTO_TEST_CONFIG_DIR="${ASCENTO_CONFIG_DIR}"
                     INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/test)

# The node: state_estimate, robot_mode, jump_params, tof in; ctrl/jump, maneuver_status out.
add_library(jump_node OBJECT node/jump_node.cpp)
target_link_libraries(jump_node PUBLIC ascento_jump_core ascento_framework)
ascento_node_executable(NAME ascento_jump NODES jump_node DEFAULT jump)

ascento_add_test(NAME jump_node_test SOURCES test/jump_node_test.cpp
  LIBS ascento_framework ascento_testing LABELS jump DDS TIMEOUT 120 DEPENDS ascento_jump)

# The take-off model's calibration (README "Calibration"): calibrate.sh runs jumps at fixed
# torque scales in the simulator, this fits them.
add_executable(ascento_jump_calibrate calibration/jump_calibrate.cpp)
target_link_libraries(ascento_jump_calibrate PRIVATE ascento_jump_core ascento_cli_args)
ascento_add_test(NAME jump_calibration
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/calibration/calibrate.sh ${CMAKE_BINARY_DIR}
          ${CMAKE_BINARY_DIR}/jump-calibration
  LABELS calibration jump LOCKSTEP TIMEOUT 900
  DEPENDS ascento_jump_calibrate ascento-scenario ascento_container)
