# The Bullet simulator's own parameters (sim/README.md). The robot itself is config/robot.yaml.
# Sources: [D] a datasheet figure of the part named; [A] an assumption of the simulator, with its
# reasoning. SI units; body frame B: x forward, y left, z up, origin at the hip axis centre.
sim:
  control_rate_hz: 1000          # one SimCore::step = one control period (ARCHITECTURE: 1 kHz)
  # [A] Physics substeps: 4 kHz keeps the leg-loop closure below 0.1 mm and the hip PD stable.
  physics_rate_hz: 4000
  solver_iterations: 20
  linkage_erp: 0.2               # closure error removed per physics step
  # [A] Rolling resistance (robot.yaml) builds up over this rolling speed, like tyre hysteresis.
  rolling_resistance_smooth_m_s: 0.02

  geometry:
    # [A] Collision geometry that robot.yaml does not give.
    body_box_size_m: [0.25, 0.32, 0.18]   # the box robot.yaml's body inertia was computed from
    body_box_center_m: [-0.019, 0.0, 0.02]
    leg_plane_y_m: 0.17                    # legs just outside the 0.32 m body
    wheel_width_m: 0.03                    # tyre width; wheel centres at +-track_width/2
    tyre_edge_radius_m: 0.012              # rounded tyre profile
    link_thickness_m: 0.025                # leg bars
    body_friction: 0.6                     # PA12 parts on a floor
    # [A] Bumpers (massless boxes on the body, in B): the contour that makes the robot rest at
    # tilts its wheels can stand it up from (sim/README.md, "Resting positions"). Front bar to
    # x 0.30 m at the box's bottom; rear bar to x -0.30 m 3 cm lower, with a plate at its end.
    bumpers:
      - {center_m: [0.20, 0.0, -0.055], size_m: [0.20, 0.20, 0.03]}
      - {center_m: [-0.22, 0.0, -0.085], size_m: [0.16, 0.20, 0.03]}
      - {center_m: [-0.285, 0.0, 0.005], size_m: [0.03, 0.20, 0.21]}

  hip_drive:
    # [A] ANYdrive position mode with its own gains (HIP_MODE_POSITION).
    position_kp_nm_rad: 400.0
    position_kd_nm_s_rad: 8.0
    # [A] Torque bandwidth of the series-elastic torque loop, ~80 Hz: the delivered torque lags
    # the demand by this time constant.
    torque_time_constant_s: 0.002

  wheel_drive:
    # [A] EPOS4 current loop, well above 1 kHz.
    torque_time_constant_s: 0.0003

  imu:
    # ADIS16460-class figures [D, rounded]: gyro +-100 deg/s, 0.075 deg/s rms output noise,
    # in-run bias stability 8 deg/h; accelerometer +-5 g, ~1 mg rms noise, 0.2 mg stability.
    position_body_m: [0.0, 0.0, 0.05]      # [A] on the body, above the hip axis centre
    gyro_noise_std_rad_s: 0.0013
    gyro_bias_std_rad_s: 0.0009            # [A] residual after start-up calibration (0.05 deg/s)
    gyro_bias_walk_rad_s_sqrt_s: 0.00001
    accel_noise_std_m_s2: 0.01
    accel_bias_std_m_s2: 0.02              # [A] ~2 mg residual
    accel_bias_walk_m_s2_sqrt_s: 0.0001
    gyro_range_rad_s: 1.745                # 100 deg/s
    accel_range_m_s2: 49.0                 # 5 g
    temperature_c: 30.0

  wheel_encoder:
    counts_per_rev: 20000                  # [D] AEDL-5810: 5000 CPR, x4 quadrature
    velocity_window_steps: 4               # [A] EPOS4 velocity from the position over 4 ms
    torque_noise_std_nm: 0.02              # [A] current measurement
    bus_voltage_v: 44.4                    # 12S LiPo nominal (robot.yaml wheel motor)

  hip_sensor:
    counts_per_rev: 131072                 # [A] 17-bit joint encoder
    velocity_noise_std_rad_s: 0.01         # [A]
    torque_noise_std_nm: 0.1               # [A] from the series-elastic spring's deflection
    temperature_c: 40.0

  tof:
    rate_hz: 100                           # topic manifest rate
    min_range_m: 0.02                      # [A] TeraRanger Multiflex class
    max_range_m: 2.0
    noise_std_m: 0.01
    sensors:
      # [A] Next to the wheels at the body's front bottom, looking forward, 20 deg down: crouched
      # for a jump (sensors 0.24 m up) they see a 0.10 m step's face 0.38 to 0.66 m ahead; at
      # 10 deg only 0.79 to 1.36 m ahead, and the paper's 0.9 m run-up starts closer than that.
      - {position_body_m: [0.12, 0.15, -0.07], direction_body: [0.940, 0.0, -0.342]}
      - {position_body_m: [0.12, -0.15, -0.07], direction_body: [0.940, 0.0, -0.342]}
      # [A] Six more channels of the Multiflex (it takes eight) on the body, level in B, for the
      # planner's map (components/planner): ahead, 35 and 75 deg to each side, and behind. At
      # z 0.05 m they pass over a 0.10 m step and see walls and boxes; a tilt of the body brings
      # their rays to the floor beyond 2 m only past 12 deg at h 0.45 m, and the mapper rejects
      # such floor returns (tilt and leg height from the estimate).
      - {position_body_m: [0.11, 0.0, 0.05], direction_body: [1.0, 0.0, 0.0]}
      - {position_body_m: [0.10, 0.10, 0.05], direction_body: [0.819, 0.574, 0.0]}
      - {position_body_m: [0.10, -0.10, 0.05], direction_body: [0.819, -0.574, 0.0]}
      - {position_body_m: [0.05, 0.16, 0.05], direction_body: [0.259, 0.966, 0.0]}
      - {position_body_m: [0.05, -0.16, 0.05], direction_body: [0.259, -0.966, 0.0]}
      - {position_body_m: [-0.31, 0.0, 0.05], direction_body: [-1.0, 0.0, 0.0]}

  # The simulated robot made different from robot.yaml, the model every controller keeps: for
  # robustness draws and "what if" runs (-p sim.model_error.KEY=VALUE, a scenario's sim_params).
  # Neutral here: the same trajectory as without it, bit for bit.
  model_error:
    body_mass_scale: 1.0          # the body's mass over robot.yaml's (the total follows)
    body_inertia_scale: 1.0       # its principal inertias
    body_com_offset_m: [0.0, 0.0, 0.0]   # added to its centre of mass, body frame
    friction_scale: 1.0           # tyre (robot.yaml) and body (above) friction
    sensor_noise_scale: 1.0       # every noise figure above
    actuator_delay_steps: 0       # commands executed this many 1 ms steps late
    gyro_bias_rad_s: [0.0, 0.0, 0.0]     # added to the bias drawn from imu.gyro_bias_std_rad_s
    accel_bias_m_s2: [0.0, 0.0, 0.0]
