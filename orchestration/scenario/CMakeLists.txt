# `ascento scenario`: sim scenarios (test/scenarios) run in lockstep, judged on their recording.
if(NOT (TARGET ascento_sim_core AND TARGET ascento_replay))
  return()
endif()

# Scenario files, criteria over recordings, reports and plots: no DDS.
find_package(nlohmann_json 3 REQUIRED)
add_library(ascento_scenario STATIC src/scenario.cpp src/evaluate.cpp src/report.cpp src/plots.cpp
  src/robustness.cpp src/faults.cpp)
target_include_directories(ascento_scenario PUBLIC include)
target_link_libraries(ascento_scenario PUBLIC ascento_params ascento_data ascento_operator_script_core
  ascento_replay ascento_sim_core yaml-cpp PRIVATE nlohmann_json::nlohmann_json)

add_executable(ascento-scenario src/main.cpp src/runner.cpp)
target_link_libraries(ascento-scenario PRIVATE ascento_scenario ascento_launch_overlay ascento_framework ascento_process
  ascento_cli_args Threads::Threads)
target_compile_definitions(ascento-scenario PRIVATE ASCENTO_SOURCE_ROOT="${PROJECT_SOURCE_DIR}")

ascento_add_test(NAME scenario_runner_test SOURCES test/scenario_test.cpp
  LIBS ascento_scenario ascento_testing LABELS scenario TIMEOUT 60)
add_dependencies(scenario_runner_test ascento-scenario)
ascento_add_test(NAME scenario_faults_test SOURCES test/faults_test.cpp
  LIBS ascento_scenario ascento_testing LABELS scenario TIMEOUT 60)
ascento_add_test(NAME scenario_robustness_test SOURCES test/robustness_test.cpp
  LIBS ascento_scenario ascento_testing LABELS scenario TIMEOUT 60)

# The runner end to end on the real stack: a failing run keeps its files and prints how to
# repeat it; a passing one writes a report, JUnit XML and PNG plots.
if(TARGET ascento_estimator AND TARGET ascento_supervisor AND TARGET ascento_sim)
  ascento_add_test(NAME scenario_runner_run_test
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test/run_test.sh ${CMAKE_BINARY_DIR}
    LABELS scenario LOCKSTEP TIMEOUT 300)
endif()
