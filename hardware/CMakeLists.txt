# Hardware drivers: SocketCAN buses, wheel motors (EPOS4 CANopen), hip motors, IMU and ToF.
ascento_add_children()
