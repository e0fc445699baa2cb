# A scripted operator (operator_command from a timeline on sim time): main job, scenarios, tests.
# The script's format is a core library, so the scenario checker reads it with the same code.
ascento_core_library(NAME ascento_operator_script_core SOURCES src/script.cpp src/player.cpp
  LIBS ascento_params ascento_data)

ascento_add_test(NAME operator_script_player_test SOURCES test/player_test.cpp
  LIBS ascento_operator_script_core LABELS operator_script TIMEOUT 30)

add_library(operator_script_node OBJECT node/operator_script_node.cpp)
target_link_libraries(operator_script_node PUBLIC ascento_operator_script_core ascento_framework)
ascento_node_executable(NAME ascento_operator_script NODES operator_script_node)
