# A scripted operator (operator_command from a timeline on sim time): main job, scenarios, tests.
add_library(operator_script_node OBJECT node/operator_script_node.cpp)
target_link_libraries(operator_script_node PUBLIC ascento_framework)
ascento_node_executable(NAME ascento_operator_script NODES operator_script_node)
