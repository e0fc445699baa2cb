# Serial sensors: the IMU bridge protocol and calibration, the TeraRanger Multiflex stream, and
# the termios serial port.
ascento_core_library(NAME ascento_serial_protocols SOURCES src/crc.cpp src/imu_bridge.cpp
                     src/imu_calibration.cpp src/multiflex.cpp LIBS ascento_data)
add_library(ascento_serial_port STATIC src/serial_port.cpp)
target_include_directories(ascento_serial_port PUBLIC include)
ascento_core_library(NAME ascento_serial_config SOURCES src/serial_config.cpp
                     LIBS ascento_serial_protocols ascento_serial_port ascento_hardware_params)

ascento_add_test(NAME hardware_serial_test SOURCES test/serial_test.cpp
                 LIBS ascento_serial_config util ascento_hardware_params_testing LABELS hardware TIMEOUT 30)
