# The Bullet simulator's physics core (no DDS): robot, drives, sensors, ground truth, disturbances.
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)

ascento_core_library(NAME ascento_sim_core
  SOURCES src/config.cpp src/actuators.cpp src/closure_constraint.cpp src/disturbance_queue.cpp
          src/disturbance_injector.cpp src/disturbances.cpp src/robot_builder.cpp
          src/sensor_models.cpp src/sim_core.cpp src/setup.cpp
  LIBS ascento_data ascento_model ascento_params ascento_operator_script_core PkgConfig::BULLET
       Eigen3::Eigen)
target_compile_definitions(ascento_sim_core PUBLIC
  ASCENTO_SIM_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

ascento_add_test(NAME sim_core_test
  SOURCES test/sim_core_test.cpp test/test_support.cpp
  LIBS ascento_sim_core LABELS sim TIMEOUT 120)
ascento_add_test(NAME sim_disturbance_queue_test
  SOURCES test/disturbance_queue_test.cpp
  LIBS ascento_sim_core LABELS sim TIMEOUT 30)
ascento_add_test(NAME sim_stages_test
  SOURCES test/robot_builder_test.cpp test/sensor_models_test.cpp test/disturbance_injector_test.cpp
          test/test_support.cpp
  LIBS ascento_sim_core LABELS sim TIMEOUT 60)
ascento_add_test(NAME sim_config_test
  SOURCES test/config_test.cpp test/disturbances_test.cpp
  LIBS ascento_sim_core LABELS sim TIMEOUT 30)

ascento_add_benchmark(NAME bench_sim SOURCES bench/bench_sim.cpp test/test_support.cpp
  LIBS ascento_sim_core)
ascento_add_test(NAME sim_physics_test
  SOURCES test/sim_physics_test.cpp test/test_support.cpp
  LIBS ascento_sim_core LABELS sim TIMEOUT 120)
ascento_add_test(NAME sim_alloc_test
  SOURCES test/alloc_test.cpp test/test_support.cpp
  LIBS ascento_sim_core ascento_alloc_counter LABELS sim TIMEOUT 60)

# The DDS node.
add_subdirectory(node)
