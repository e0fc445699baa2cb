# Wheel motors: Maxon EPOS4 over CANopen (CiA 301 / 402). Core, emulator and tests.
ascento_core_library(NAME ascento_epos4 SOURCES src/canopen.cpp src/epos4_driver.cpp
                     LIBS ascento_can ascento_data)
# The YAML loader lives apart so that static test programs need no yaml-cpp.
ascento_core_library(NAME ascento_epos4_config SOURCES src/epos4_config.cpp
                     LIBS ascento_epos4 ascento_hardware_params)
ascento_core_library(NAME ascento_epos4_emulator SOURCES src/epos4_emulator.cpp LIBS ascento_epos4)

ascento_add_test(NAME hardware_epos4_test SOURCES test/epos4_test.cpp
                 LIBS ascento_epos4_config ascento_epos4_emulator ascento_hardware_params_testing
                 LABELS hardware TIMEOUT 30)
