# Hip actuators (series-elastic, own CAN bus): protocol layer, driver core, emulator, tests.
ascento_core_library(NAME ascento_hips SOURCES src/sea_can_protocol.cpp src/hip_driver.cpp
                     LIBS ascento_can ascento_data)
ascento_core_library(NAME ascento_hips_config SOURCES src/hip_config.cpp LIBS ascento_hips ascento_hardware_params)
ascento_core_library(NAME ascento_hip_emulator SOURCES src/hip_emulator.cpp LIBS ascento_hips)

ascento_add_test(NAME hardware_hips_test SOURCES test/hips_test.cpp
                 LIBS ascento_hips_config ascento_hip_emulator ascento_hardware_params_testing
                 LABELS hardware TIMEOUT 30)
