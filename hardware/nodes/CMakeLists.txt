# The DDS driver nodes: wheel_driver, hip_driver (SocketCAN), imu_driver, tof_driver (serial).
# The CAN nodes' cyclic loop lives in a header without DDS (include/.../bus_loop.hpp), so test
# programs and the QEMU guest run the node's own code path.
add_library(ascento_driver_loop INTERFACE)
target_include_directories(ascento_driver_loop INTERFACE include)
target_link_libraries(ascento_driver_loop INTERFACE ascento_can)

add_library(wheel_driver_node OBJECT src/wheel_driver_node.cpp)
target_link_libraries(wheel_driver_node PUBLIC ascento_driver_loop ascento_epos4_config ascento_socketcan
                      ascento_framework)
ascento_node_executable(NAME ascento_wheel_driver NODES wheel_driver_node DEFAULT wheel_driver)

add_library(hip_driver_node OBJECT src/hip_driver_node.cpp)
target_link_libraries(hip_driver_node PUBLIC ascento_driver_loop ascento_hips_config ascento_socketcan
                      ascento_framework)
ascento_node_executable(NAME ascento_hip_driver NODES hip_driver_node DEFAULT hip_driver)

add_library(imu_driver_node OBJECT src/imu_driver_node.cpp)
target_link_libraries(imu_driver_node PUBLIC ascento_driver_loop ascento_serial_config ascento_framework)
ascento_node_executable(NAME ascento_imu_driver NODES imu_driver_node DEFAULT imu_driver)

add_library(tof_driver_node OBJECT src/tof_driver_node.cpp)
target_link_libraries(tof_driver_node PUBLIC ascento_driver_loop ascento_serial_config ascento_framework)
ascento_node_executable(NAME ascento_tof_driver NODES tof_driver_node DEFAULT tof_driver)

# The CAN nodes' loop in-process against the EPOS4 and hip emulators on a fake bus (no DDS).
ascento_add_test(NAME hardware_bus_loop_test SOURCES test/bus_loop_test.cpp
                 LIBS ascento_driver_loop ascento_epos4_emulator ascento_hip_emulator LABELS hardware
                 TIMEOUT 30)

# The four node processes over real DDS: serial nodes against pseudo-terminals with emulated
# devices, bad configurations, CAN nodes refusing an interface that cannot be opened.
ascento_add_test(NAME hardware_nodes_test SOURCES test/nodes_test.cpp
                 LIBS ascento_framework ascento_testing ascento_serial_protocols util
                 LABELS hardware DDS TIMEOUT 120)
if(TARGET hardware_nodes_test)
  add_dependencies(hardware_nodes_test ascento_wheel_driver ascento_hip_driver ascento_imu_driver
                   ascento_tof_driver)
endif()
