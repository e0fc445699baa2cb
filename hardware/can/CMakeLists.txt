# CAN frames, the bus interface, the in-process fake bus and the SocketCAN bus.
ascento_core_library(NAME ascento_can SOURCES src/frame.cpp src/fake_bus.cpp)
# The SocketCAN I/O layer (Linux sockets; no DDS, no threads).
add_library(ascento_socketcan STATIC src/socketcan_bus.cpp)
target_link_libraries(ascento_socketcan PUBLIC ascento_can)

ascento_add_test(NAME hardware_can_test SOURCES test/can_test.cpp LIBS ascento_socketcan LABELS hardware
                 TIMEOUT 30)
