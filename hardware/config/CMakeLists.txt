# The robot's hardware parameters (hardware.yaml) and the test that keeps them loadable.
ascento_add_test(NAME hardware_config_test SOURCES test/config_test.cpp
                 LIBS ascento_epos4_config ascento_hips_config ascento_serial_config LABELS hardware
                 TIMEOUT 30)
