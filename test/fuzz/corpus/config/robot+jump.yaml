# The Ascento robot's physical parameters, SI units. Read by ascento::model::load_robot_params
# (components/model). Frames: body frame B, x forward, y left, z up, origin at the hip axis centre.
# Sources: [P] the paper (Klemm et al., ICRA 2019); [A] an assumption, with its reasoning.
# A change here changes every controller and the simulator: justify it physically in the commit.
robot:
  gravity_m_s2: 9.81
  total_mass_kg: 10.4                  # [P] Table II; the parts below must add up (1 %)

  body:
    # [A] Housing, NUC (~0.5 kg), 4 x 3S 5000 mAh + 1 x 4S 2200 mAh LiPo (~1.85 kg), two ANYdrive
    # hip actuators (~1.1 kg each, on the hip axis), IMU, CAN adapters, frame: the remainder of
    # 10.4 kg after the legs and wheels.
    mass_kg: 7.88
    # [A] CoM slightly behind and above the hip axis. x is chosen so that the whole robot's CoM
    # (legs included, which sit forward of the hip) lies on the wheel's vertical line x = 0, as
    # the paper's leg design requires (II-A).
    com_m: [-0.019, 0.0, 0.02]
    # [A] Uniform box 0.25 (x) by 0.32 (y) by 0.18 (z) m of 7.88 kg, rounded up slightly for the
    # hip actuators at the sides: Ixx = m (y^2 + z^2) / 12 etc.
    inertia_kg_m2: [0.090, 0.063, 0.110]

  leg:
    # [A] Topology-optimised PA12 bars (paper II-A); modelled as slender rods between the joints.
    thigh_mass_kg: 0.12                # 0.28 m bar with two bearings
    shank_mass_kg: 0.28                # 0.48 m bar incl. knee torsion spring and wheel mount
    coupler_mass_kg: 0.06              # 0.23 m bar
    # Six design parameters of the linkage (paper II-A: optimised for least squared error to a
    # vertical line through the CoM). Found by `ascento_linkage_design --branch -1` (defaults:
    # h 0.31-0.66 m, wheel radius 0.1 m, line x = 0, coupler pivot within the body, dh/dq between
    # 0.12 and 0.35 m/rad): rms deviation 1.4 mm, max 4.6 mm over the height range.
    linkage:
      thigh_length_m: 0.2842           # hip axis A to knee B
      shank_length_m: 0.3939           # knee B to wheel axle W
      shank_extension_m: 0.0837        # knee B to coupler joint C (beyond the knee)
      coupler_length_m: 0.2275         # body pivot D to C
      coupler_pivot_x_m: 0.1172        # D in the body frame
      coupler_pivot_z_m: 0.0603
      branch: -1                       # assembly mode of the closed chain
    # [A] Mechanical hip range (leg-model angle, increasing extends the leg): slightly beyond
    # the working height range so the stops are not hit in normal use.
    hip_angle_min_rad: -0.30
    hip_angle_max_rad: 0.87
    height_min_m: 0.31                 # [P] height 31 to 66 cm (taken as hip axis above ground)
    height_max_m: 0.66                 # [P]
    knee_spring:
      # [A] Sized to carry most of the weight while standing (paper II-A: springs counteract the
      # weight and add jump energy): at h = 0.48 m the spring supplies ~12 of the ~14 Nm per hip;
      # it stores ~13 J per leg from 0.31 m to full extension.
      stiffness_nm_rad: 7.0
      preload_nm: 4.0                  # knee torque at full extension

  wheel:
    # [A] EC90 frameless hub motor (stator and rotor ~0.45 kg) with rim and rubber tyre (~0.35 kg).
    mass_kg: 0.80
    radius_m: 0.10                     # [A] 0.2 m diameter wheels
    # [A] Tyre and rim 0.35 kg at ~0.085 m (0.0025) plus rotor 0.2 kg at ~0.04 m (0.0003).
    spin_inertia_kg_m2: 0.0028
    tilt_inertia_kg_m2: 0.0016         # [A] whole assembly about a diameter
    friction_coefficient: 0.8          # [A] rubber on a dry indoor floor (0.6-1.0)
    rolling_resistance_m: 0.002        # [A] soft rubber tyre on a hard floor
  track_width_m: 0.40                  # [A] wheel contact points; body 0.32 m wide + wheels

  wheel_motor:
    # Maxon EC90 frameless, direct drive, EPOS4 torque mode.
    peak_torque_nm: 3.5                # [P] II-B
    # [A] Winding for torque at 12S LiPo (44 V): full torque up to 35 rad/s, no-load 70 rad/s
    # (7 m/s at the rim; the paper's 8 km/h = 22 rad/s is well inside).
    corner_speed_rad_s: 35.0
    max_speed_rad_s: 70.0
    viscous_damping_nm_s_rad: 0.005    # [A] bearing and iron losses of a frameless EC motor
  hip_motor:
    # ANYdrive series-elastic actuator, position and torque control.
    peak_torque_nm: 40.0               # [P] II-B
    # [A] Joint speed about 12 rad/s (ANYdrive data, architecture notes): full torque up to 8 rad/s,
    # falling linearly to zero at 12 rad/s (back-EMF at the supply voltage).
    corner_speed_rad_s: 8.0
    max_speed_rad_s: 12.0
    viscous_damping_nm_s_rad: 0.1      # [A] gearbox and series-elastic joint friction
# The jump controller (components/jump/README.md). SI units; heights are the leg height h (hip
# axis above the floor, robot.yaml); apex heights are of the wheels' lowest point above the
# take-off floor.
jump:
  period_s: 0.001
  max_height_m: 0.5              # largest apex accepted from jump_params
  presets:                       # JumpParams.preset; a request's non-zero fields override these
    on_spot: {height_m: 0.10, forward_velocity_m_s: 0.0}
    while_driving: {height_m: 0.10, forward_velocity_m_s: 1.0}
    # The step's face 0.18 m ahead of the wheels at the trigger; the apex 0.10 m above the paper's
    # 0.10 m step (the wheels pass over its edge on the way up).
    onto_step: {height_m: 0.20, forward_velocity_m_s: 0.65, trigger_distance_m: 0.18}
  start_tilt_max_rad: 0.15       # a jump needs |theta| below this when it starts
  abort_tilt_rad: 0.6            # |theta| beyond this on the ground aborts
  retract:
    height_m: 0.31               # crouch before take-off
    duration_s: 1.0              # quintic trajectory from the balancing height
    tolerance_rad: 0.05
    timeout_s: 1.5
    kp_nm_rad: 150
    kd_nm_s_rad: 4
  trigger:
    velocity_tolerance_m_s: 0.15
    timeout_s: 6.0
    tof_max_age_s: 0.1
    # The trigger reads sensors 0 and 1 of each `tof` sample (the pair next to the wheels that looks
    # down at the floor ahead); the level ones after them serve the planner's map (config/sim.yaml).
    tof_sensors: 2
    # Where the ToF sensors sit in the body frame and where they look: the simulator's mount
    # (config/sim.yaml sim.tof.sensors, both sensors share x and z); set to the robot's on hardware.
    tof_position_body_m: [0.12, 0.0, -0.07]
    tof_direction_body: [0.940, 0.0, -0.342]   # 20 deg down
    # A reading this much shorter than the flat floor's range (from theta and the leg height) is
    # an obstacle: 6 x the sensors' 0.01 m noise (1 deg of tilt error moves the floor's range
    # 0.034 m crouched). A face is then seen from 0.06 x sin(20 deg) = 0.021 m up, 0.029 m when
    # leaning 0.15 rad forward, so a 0.05 m step's face is still seen at every lean of the approach.
    tof_floor_margin_m: 0.06
  extract:
    takeoff_height_m: 0.65       # take-off when the mean hip angle reaches this height's
    sync_kp_nm_rad: 200          # PID on the left-right hip difference
    sync_ki_nm_rad_s: 400
    sync_kd_nm_s_rad: 5
    timeout_s: 0.5
    # The take-off model's calibration (components/jump/README.md "Calibration"): what the rigid
    # model leaves out (series spring, leg inertia, transmission), fitted to jumps in the
    # simulator by components/jump/calibration/calibrate.sh.
    torque_efficiency: 1.006
    torque_offset_nm: 0.74
    liftoff_ratio: 0.776
    predict_dt_s: 1.0e-4
  flight:
    height_m: 0.40               # tucked posture (virtual spring-damper target)
    kp_nm_rad: 25
    kd_nm_s_rad: 1.5
    contact_min_flight_s: 0.05
    contact_torque_nm: 0.5       # mean hip torque toward extension that means touchdown
    timeout_s: 1.2               # no touchdown by then: aborted
    tuck_share: 0.614            # calibration: the tuck's wheel lift reached by the apex
    tuck_time_s: 0.130
  land:
    height_m: 0.45               # the balancing height: the LQR's hip targets take over smoothly
    kp_nm_rad: 80
    kd_nm_s_rad: 4
    duration_s: 0.25
