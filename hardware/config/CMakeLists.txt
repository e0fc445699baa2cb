# The robot's hardware parameters (hardware.yaml), the declaration items the drivers' loaders
# share (header-only), and the test that keeps the file loadable.
ascento_core_library(NAME ascento_hardware_params LIBS ascento_params)
# The loader tests' refusal tables (config_refusals.hpp).
add_library(ascento_hardware_params_testing INTERFACE)
target_include_directories(ascento_hardware_params_testing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/test)

ascento_add_test(NAME hardware_config_test SOURCES test/config_test.cpp
                 LIBS ascento_epos4_config ascento_hips_config ascento_serial_config LABELS hardware
                 TIMEOUT 30)
