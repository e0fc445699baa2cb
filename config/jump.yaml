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
