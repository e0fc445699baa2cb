# Hardware driver parameters of the robot (NUC). Units in the key names; ranges in
# hardware/README.md. Interfaces and devices are stable udev names.

wheels:                       # Maxon EPOS4 Compact over CANopen, cyclic synchronous torque
  interface: can_wheels       # the wheel bus (ixxat USB-to-CAN V2)
  node_id: [1, 2]             # [left, right]
  direction: [1, -1]          # mirrored mounting: both positive = forward
  vendor_id: 0x000000FB       # 0x1018:01, Maxon Motor
  # 0x1018:02 compared under the mask. Confirm on the robot's drives before the first run
  # (`cansend can_wheels 601#4018100200000000`, answer on 0x581): a wrong value refuses to enable.
  product_code: 0x65520000
  product_code_mask: 0xFFFF0000
  increments_per_rev: 20000   # AEDL-5810-Z12, 5000 lines, quadrature
  max_torque_nm: 3.5          # EC90 frameless peak (paper II-B)
  # Low battery -> sit-down request (Heartbeat.request; the supervisor sits the robot down and
  # refuses stand-ups while it is held). The motor pack is four 3S LiPos in series (paper II-B,
  # 12S: 50.4 V full, 44.4 V nominal), read from the drives' 0x2200:01 at 10 Hz.
  #  - 39.6 V = 3.3 V per cell under load: the knee of the discharge curve, with the margin a
  #    sit-down (about 2 s) needs before the 3.0 V per cell damage limit.
  #  - 2000 ms: a jump or a hard acceleration draws the peak current of four motors and sags the
  #    pack for a fraction of a second; only a sustained sag is an empty battery.
  #  - cleared at 45.6 V = 3.8 V per cell for 5000 ms: a pack that sagged to 3.3 V under load
  #    recovers to about 3.6-3.7 V per cell at rest once the robot sits, which must not clear the
  #    request (stand up, sag, sit down again); only a charged or exchanged pack does.
  low_voltage_v: 39.6
  low_voltage_time_ms: 2000
  low_voltage_clear_v: 45.6
  low_voltage_clear_time_ms: 5000
  cycle_ms: 1
  command_timeout_ms: 20
  heartbeat_period_ms: 100
  heartbeat_timeout_ms: 350
  pdo_timeout_ms: 10

hips:                         # series-elastic hip actuators on their own bus
  interface: can_hips         # the hip bus (Lawicel CANUSB)
  actuator_id: [1, 2]
  direction: [1, -1]
  min_angle_rad: -0.2
  max_angle_rad: 2.0
  max_torque_nm: 40.0         # ANYdrive peak (paper II-B)
  safe_damping_nm_s_rad: 3.0
  zeroing: endstop
  endstop_angle_rad: -0.1     # leg fully retracted against the stop
  search_velocity_rad_s: -0.3
  search_torque_nm: 4.0
  command_timeout_ms: 20
  feedback_timeout_ms: 10
  # Same 12S motor pack as the wheels (bus voltage from the status frame, 10 Hz): same limits.
  low_voltage_v: 39.6
  low_voltage_time_ms: 2000
  low_voltage_clear_v: 45.6
  low_voltage_clear_time_ms: 5000

imu:                          # ADIS16460 through the microcontroller bridge
  device: /dev/ascento-imu
  baud: 1000000
  calibration_samples: 2000
  calibration_reference_pitch_rad: 0.0

tof:                          # TeraRanger Multiflex, eight sensors
  device: /dev/ascento-tof
  baud: 115200
  # The board channel of each sensor of the mount, in config/planner.yaml's mapping.sensors
  # order: the forward pair the jump reads (left, right), then ahead, +-35 deg, +-75 deg, behind
  # (-1 where a position has no sensor fitted; the pair must be).
  channels: [0, 1, 2, 3, 4, 5, 6, 7]
  min_range_m: 0.05
  max_range_m: 2.0
