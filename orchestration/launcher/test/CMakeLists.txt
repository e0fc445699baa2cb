add_executable(launch_test_process test_process.cpp)
set_target_properties(launch_test_process PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/test_bin)

ascento_add_test(NAME launcher_test
  SOURCES launcher_test.cpp
  LIBS ascento_launch ascento_testing
  LABELS orchestration DDS PRIVATE_SHM TIMEOUT 300)
add_dependencies(launcher_test launch_test_process ascento-launch ascento_ping ascento_pong)

ascento_add_test(NAME systemd_test
  SOURCES systemd_test.cpp
  LIBS ascento_launch ascento_testing
  LABELS orchestration DDS TIMEOUT 120)
add_dependencies(systemd_test ascento-launch ascento_ping ascento_pong)

ascento_add_test(NAME two_hosts_test
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/two_hosts_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR}
  LABELS orchestration DDS TIMEOUT 120)

if(TARGET ascento_estimator AND TARGET ascento_supervisor AND TARGET ascento_sim AND TARGET ascento_wheel_driver)
  ascento_add_test(NAME deployments_test
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deployments_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR}
    LABELS orchestration TIMEOUT 120)
endif()

if(TARGET ascento_sim)
  ascento_add_test(NAME graph_test
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/graph_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR}
    LABELS orchestration TIMEOUT 120)
endif()

ascento_add_test(NAME overlay_test
  SOURCES overlay_test.cpp
  LIBS ascento_launch_overlay ascento_launch ascento_testing
  LABELS orchestration TIMEOUT 60)

# DDS Security with real processes and real credentials (openssl): who may command the robot.
# LOCKSTEP: its authentication handshakes load both cores for seconds, and the lockstep
# closed-loop tests still give way to load (their wall-time bounds; see the stop notes), so it
# never runs beside them. The whole sim deployment under security is label `security_deployment`, not in the suite: in 1
# of 3 runs on this VM the simulator's secured endpoints did not all match within 40 s (README,
# "Security").
if(TARGET ascento_supervisor)
  ascento_add_test(NAME security_test
    SOURCES security_test.cpp
    LIBS ascento_testing
    LABELS orchestration security LOCKSTEP TIMEOUT 300)
  add_dependencies(security_test ascento-security ascento-topic ascento_supervisor ascento_estimator
                   ascento_lqr ascento_jump ascento_recovery ascento_sim)
  ascento_add_test(NAME security_deployment_test
    COMMAND $<TARGET_FILE:security_test> --gtest_filter=SecureDeployment.*
    ENV ASCENTO_SECURITY_DEPLOYMENT=1
    LABELS security_deployment LOCKSTEP TIMEOUT 300)
endif()
