# The fall-recovery controller (paper IV-C): stand-up and sit-down. Pure core and the DDS node.
ascento_core_library(NAME ascento_recovery_core
  SOURCES src/recovery_config.cpp src/recovery_controller.cpp
  LIBS ascento_model ascento_data)

ascento_add_test(NAME recovery_core_test
  SOURCES test/recovery_core_test.cpp
  LIBS ascento_recovery_core ascento_testing LABELS recovery TIMEOUT 60)
ascento_target_setup(TARGETS recovery_core_test DEFINES ASCENTO_TEST_CONFIG_DIR="${ASCENTO_CONFIG_DIR}")

# The node: state_estimate, robot_mode in; ctrl/recovery, maneuver_status out.
add_library(recovery_node OBJECT node/recovery_node.cpp)
target_link_libraries(recovery_node PUBLIC ascento_recovery_core ascento_framework)
ascento_node_executable(NAME ascento_recovery NODES recovery_node DEFAULT recovery)

ascento_add_test(NAME recovery_node_test SOURCES test/recovery_node_test.cpp
  LIBS ascento_framework ascento_testing LABELS recovery DDS TIMEOUT 120 DEPENDS ascento_recovery)
