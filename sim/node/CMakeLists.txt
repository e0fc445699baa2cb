# The simulator node (DDS): the sim core behind the drivers' topics, lockstep or real time.
add_library(sim_node OBJECT sim_node.cpp)
target_link_libraries(sim_node PUBLIC ascento_sim_core ascento_framework)
ascento_node_executable(NAME ascento_sim NODES sim_node DEFAULT simulator)

# A stand-in controller for the simulator's tests and benchmarks (not deployed).
add_library(sim_standin_node OBJECT standin_controller.cpp)
target_link_libraries(sim_standin_node PUBLIC ascento_lqr_core ascento_framework)
ascento_node_executable(NAME ascento_sim_standin NODES sim_standin_node DEFAULT standin_controller TEST_ONLY)

ascento_add_test(NAME sim_lockstep_test
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lockstep_test.sh ${CMAKE_BINARY_DIR}/bin
  LABELS sim LOCKSTEP TIMEOUT 300)

ascento_add_test(NAME sim_disturbance_topic_test SOURCES disturbance_topic_test.cpp
  LIBS ascento_framework ascento_testing LABELS sim LOCKSTEP TIMEOUT 180)
if(TARGET sim_disturbance_topic_test)
  add_dependencies(sim_disturbance_topic_test ascento_test_container)
endif()

# The per-step timeline (ASCENTO_TRACE, `ascento timeline`) of short lockstep runs.
ascento_add_test(NAME sim_timeline_test SOURCES timeline_test.cpp
  LIBS ascento_testing LABELS sim LOCKSTEP TIMEOUT 300)
if(TARGET sim_timeline_test)
  add_dependencies(sim_timeline_test ascento_test_container ascento_sim ascento_sim_standin
                   ascento-timeline)
endif()
