# The planner (ARCHITECTURE "Planner"): a setpoint source like the operator. Its pure core:
# occupancy grid (log odds) fed by range rays, costmap (inflation, keep-out, connectivity),
# A* global planner, map files (nav2 map_server format) and exploration frontiers.
ascento_core_library(NAME ascento_planner_core
  SOURCES
    src/grid.cpp
    src/costmap.cpp
    src/astar.cpp
    src/map_io.cpp
    src/mapper.cpp
    src/frontier.cpp
  LIBS ascento_model ascento_data ascento_params Eigen3::Eigen yaml-cpp)

ascento_add_test(NAME planner_grid_test
  SOURCES test/grid_test.cpp test/mapper_test.cpp test/map_io_test.cpp
  LIBS ascento_planner_core ascento_testing ascento_alloc_counter LABELS planner TIMEOUT 60)
ascento_add_test(NAME planner_costmap_test
  SOURCES test/costmap_test.cpp test/frontier_test.cpp
  LIBS ascento_planner_core ascento_alloc_counter LABELS planner TIMEOUT 60)
ascento_add_test(NAME planner_astar_test
  SOURCES test/astar_test.cpp
  LIBS ascento_planner_core ascento_alloc_counter LABELS planner TIMEOUT 60)

ascento_add_benchmark(NAME bench_planner SOURCES bench/bench_planner.cpp
  LIBS ascento_planner_nav ascento_alloc_counter)
ascento_target_setup(TARGETS bench_planner INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/test
                     DEFINES ASCENTO_BENCH_CONFIG_DIR="${ASCENTO_CONFIG_DIR}")

# The node (navigator, follower, DDS binding): below.
# The navigator: goals, control, the follower and the safety stop over the core above (still no
# DDS), then the node.
ascento_core_library(NAME ascento_planner_nav
  SOURCES src/planner_config.cpp src/follower.cpp src/navigator.cpp
  LIBS ascento_planner_core)

add_library(planner_node OBJECT node/planner_node.cpp)
target_link_libraries(planner_node PUBLIC ascento_planner_nav ascento_framework)
ascento_node_executable(NAME ascento_planner NODES planner_node DEFAULT planner)
ascento_add_test(NAME planner_navigator_test
  SOURCES test/follower_test.cpp test/navigator_test.cpp test/mount_test.cpp
          test/braking_bound_test.cpp
  LIBS ascento_planner_nav ascento_alloc_counter yaml-cpp LABELS planner TIMEOUT 60)
ascento_target_setup(TARGETS planner_navigator_test
                     DEFINES ASCENTO_TEST_CONFIG_DIR="${ASCENTO_CONFIG_DIR}"
                             ASCENTO_TEST_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/test/scenarios")
