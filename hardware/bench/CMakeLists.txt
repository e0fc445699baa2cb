# Per-cycle cost of the driver cores and the wheel bus load (one JSON object).
ascento_add_benchmark(NAME bench_hardware_cycle SOURCES hardware_cycle.cpp
                      LIBS ascento_epos4_emulator ascento_hip_emulator ascento_serial_protocols)
