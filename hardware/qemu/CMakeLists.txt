# The real-kernel CAN test: static guest programs booted in QEMU (see README.md, "QEMU test").
add_executable(ascento_can_guest src/can_guest.cpp)
target_link_libraries(ascento_can_guest PRIVATE ascento_socketcan ascento_epos4 ascento_epos4_emulator
                      ascento_hips ascento_hip_emulator)
target_link_options(ascento_can_guest PRIVATE -static)

ascento_add_test(NAME hardware_qemu_can_test
                 COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_qemu_test.sh ${CMAKE_BINARY_DIR}/qemu-can
                         $<TARGET_FILE:ascento_can_guest>
                 LABELS hardware qemu TIMEOUT 200)
# Two emulated CPUs on a 2-core machine: never alongside a lockstep simulation or another guest.
set_tests_properties(hardware_qemu_can_test PROPERTIES RESOURCE_LOCK "qemu;lockstep")
