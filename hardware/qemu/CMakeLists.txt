# The real-kernel CAN test: static guest programs booted in QEMU (see README.md, "QEMU test").
# A sanitizer build leaves it out: the sanitizers' runtimes are shared libraries, and a -static
# guest cannot link them (nor the sanitized libraries it is built from).
if(ASCENTO_SANITIZE OR ASCENTO_FUZZ)
  message(STATUS "ASCENTO_SANITIZE/ASCENTO_FUZZ: the QEMU CAN guest and hardware_qemu_can_test are left out")
  return()
endif()
add_executable(ascento_can_guest src/can_guest.cpp)
target_link_libraries(ascento_can_guest PRIVATE ascento_socketcan ascento_epos4 ascento_epos4_emulator
                      ascento_hips ascento_hip_emulator)
target_link_options(ascento_can_guest PRIVATE -static)

# The DDS peer of the wheel_driver node in the guest (dynamic: Fast DDS is a shared library; the
# initramfs carries it and every other `ldd` dependency).
add_executable(ascento_can_dds_peer src/dds_peer.cpp)
target_link_libraries(ascento_can_dds_peer PRIVATE ascento_framework)

if(TARGET ascento_wheel_driver AND TARGET ascento_hip_driver)
  ascento_add_test(NAME hardware_qemu_can_test
                   COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_qemu_test.sh ${CMAKE_BINARY_DIR}/qemu-can
                           $<TARGET_FILE:ascento_can_guest>
                           ${PROJECT_SOURCE_DIR}/hardware/config/hardware.yaml
                           $<TARGET_FILE:ascento_wheel_driver> $<TARGET_FILE:ascento_hip_driver>
                           $<TARGET_FILE:ascento_can_dds_peer>
                   LABELS hardware qemu TIMEOUT 300)
  # Two emulated CPUs on a 2-core machine: never alongside a lockstep simulation or another guest.
  set_tests_properties(hardware_qemu_can_test PROPERTIES RESOURCE_LOCK "qemu;lockstep")
endif()
