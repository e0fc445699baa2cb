# The robot model: parameters, leg kinematics, the wheeled inverted pendulum, its linearisation and
# discretisation. A pure core shared by the LQR, the estimator and the simulator.
ascento_core_library(NAME ascento_model
  SOURCES src/robot_params.cpp src/leg_kinematics.cpp src/pendulum.cpp src/linearize.cpp
          src/budget.cpp src/lean.cpp
  LIBS ascento_params Eigen3::Eigen)

add_executable(ascento_linkage_design tools/linkage_design.cpp)
target_link_libraries(ascento_linkage_design PRIVATE ascento_model)
add_executable(ascento_model_budget tools/model_budget.cpp)
target_link_libraries(ascento_model_budget PRIVATE ascento_model)

ascento_add_test(NAME model_kinematics_test SOURCES test/kinematics_test.cpp
  LIBS ascento_model LABELS model TIMEOUT 30)
ascento_add_test(NAME model_pendulum_test SOURCES test/pendulum_test.cpp
  LIBS ascento_model LABELS model TIMEOUT 30)
ascento_add_test(NAME model_budget_test SOURCES test/budget_test.cpp
  LIBS ascento_model LABELS model TIMEOUT 30)
ascento_add_test(NAME model_lean_test SOURCES test/lean_test.cpp
  LIBS ascento_model LABELS model TIMEOUT 30)
foreach(t model_kinematics_test model_pendulum_test model_budget_test model_lean_test)
  if(TARGET ${t})
    target_compile_definitions(${t} PRIVATE ASCENTO_TEST_CONFIG_DIR="${ASCENTO_CONFIG_DIR}")
  endif()
endforeach()
