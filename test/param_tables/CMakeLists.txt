# The parameter tables in the components' READMEs are rendered from the parameter declarations
# (params::describe): param_tables_test fails when a README's table differs from its
# declaration, `cmake --build build --target update_param_tables` rewrites the tables.
if(NOT TARGET ascento_estimator_core OR NOT TARGET ascento_supervisor_core
   OR NOT TARGET ascento_jump_core OR NOT TARGET ascento_recovery_core
   OR NOT TARGET ascento_lqr_core OR NOT TARGET ascento_sim_core
   OR NOT TARGET ascento_teleop_core)
  return()
endif()
add_executable(param_tables param_tables.cpp)
target_link_libraries(param_tables PRIVATE ascento_estimator_core ascento_supervisor_core
  ascento_jump_core ascento_recovery_core ascento_lqr_core ascento_model ascento_sim_core
  ascento_teleop_core ascento_planner_nav)
# The hardware drivers' tables (hardware/README.md) when the drivers are built.
if(TARGET ascento_epos4_config AND TARGET ascento_hips_config AND TARGET ascento_serial_config)
  target_link_libraries(param_tables PRIVATE ascento_epos4_config ascento_hips_config
    ascento_serial_config)
  target_compile_definitions(param_tables PRIVATE ASCENTO_PARAM_TABLES_HARDWARE=1)
endif()
set_target_properties(param_tables PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
ascento_add_test(NAME param_tables_test
  COMMAND $<TARGET_FILE:param_tables> --check ${CMAKE_SOURCE_DIR} LABELS params TIMEOUT 30)
add_custom_target(update_param_tables
  COMMAND $<TARGET_FILE:param_tables> --write ${CMAKE_SOURCE_DIR}
  DEPENDS param_tables COMMENT "Rewriting the parameter tables in the READMEs")
