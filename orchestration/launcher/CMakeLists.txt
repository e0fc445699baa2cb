# `ascento launch`: deployments, the process supervisor, discovery profiles and systemd units.
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
add_library(ascento_launch STATIC src/deployment.cpp src/launcher.cpp src/discovery.cpp src/systemd.cpp)
target_include_directories(ascento_launch PUBLIC include)
target_link_libraries(ascento_launch PUBLIC ascento_framework ascento_params ascento_process PkgConfig::SYSTEMD)

add_executable(ascento-launch src/main.cpp)
target_link_libraries(ascento-launch PRIVATE ascento_launch ascento_cli_args)
target_compile_definitions(ascento-launch PRIVATE ASCENTO_SOURCE_ROOT="${PROJECT_SOURCE_DIR}")

# The deployment of a lockstep run from a base deployment and an overlay (the scenario runner and
# the closed-loop tests): YAML only, no DDS.
add_library(ascento_launch_overlay STATIC src/overlay.cpp)
target_include_directories(ascento_launch_overlay PUBLIC include)
target_link_libraries(ascento_launch_overlay PUBLIC ascento_params yaml-cpp)

# `ascento graph`: a deployment's processes, nodes and topics, from the nodes' own declarations.
add_library(ascento_graph STATIC src/graph.cpp)
target_link_libraries(ascento_graph PUBLIC ascento_launch ascento_manifest ascento_process)
add_executable(ascento-graph src/graph_main.cpp)
target_link_libraries(ascento-graph PRIVATE ascento_graph ascento_cli_args)
target_compile_definitions(ascento-graph PRIVATE ASCENTO_SOURCE_ROOT="${PROJECT_SOURCE_DIR}")

add_subdirectory(test)

# `ascento security`: DDS Security identities, permissions and governance for deployments.
add_executable(ascento-security src/security_main.cpp)
target_link_libraries(ascento-security PRIVATE ascento_graph ascento_cli_args)
target_compile_definitions(ascento-security PRIVATE ASCENTO_SOURCE_ROOT="${PROJECT_SOURCE_DIR}")
