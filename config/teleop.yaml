# `ascento teleop` (components/teleop): the device, the limits of the references it sends and each
# device's mapping. Every key is optional (these are the defaults); the README's parameter table
# says what each does. Run with it, against the sim or the robot:
#   build/bin/ascento teleop --config config/robot.yaml --config config/teleop.yaml [--sim-time]
teleop:
  device: gamepad            # gamepad | spacemouse | keyboard (or --gamepad, --spacemouse, --keyboard)
  rate_hz: 50                # commands per second of wall time while the dead-man is held
  v_max_m_s: 2.2             # |v| at full deflection (the paper's 8 km/h); the supervisor gates too
  omega_max_rad_s: 1.1       # |omega| at full deflection
  accel_max_m_s2: 1.5        # the references approach the stick at these rates
  yaw_accel_max_rad_s2: 3.0
  height:
    min_m: 0.31              # within robot.leg.height_min_m .. height_max_m when robot.yaml is given
    max_m: 0.66
    step_m: 0.02             # one d-pad press (keyboard r/f)
    start_m: 0.45            # the first step starts here; before it no height is requested
  virtual_gamepad: ""        # test mode only (--virtual-gamepad FILE)
  gamepad:
    index: 0                 # which game controller SDL lists
    shaping: {deadzone: 0.1, expo: 0.0}
    take_over_on_arm: false  # true: holding the dead-man takes over control (no start needed)
    v_axis: lefty            # SDL axis names: leftx lefty rightx righty lefttrigger righttrigger
    v_invert: true           # up on the stick (negative in SDL) is forward
    omega_axis: rightx
    omega_invert: true       # right on the stick turns clockwise (negative omega)
    buttons:                 # SDL button names (a b x y back guide start leftstick rightstick
                             # leftshoulder rightshoulder dpup dpdown dpleft dpright misc1
                             # paddle1..4 touchpad) or none
      deadman: leftshoulder
      jump: a
      stand_up: y
      sit_down: x
      stop: b
      height_up: dpup
      height_down: dpdown
      take_over: start
      release: back
  spacemouse:
    full_scale: 350          # spacenavd units at full deflection
    shaping: {deadzone: 0.1, expo: 0.0}
    take_over_on_arm: true   # two buttons only: the dead-man takes over
    v_axis: z                # x y z rx ry rz; pushing the puck away from you is -z
    v_invert: true
    omega_axis: ry           # twisting counter-clockwise (seen from above) is +ry: turn left
    omega_invert: false
    reconnect_s: 1.0         # after spacenavd is lost
    buttons:                 # button numbers, -1: none
      deadman: 0
      jump: -1
      stand_up: -1
      sit_down: -1
      stop: -1
      height_up: -1
      height_down: -1
      take_over: -1
      release: 1
  keyboard:
    v_step_m_s: 0.1
    omega_step_rad_s: 0.1
    take_over_on_arm: true   # e arms and takes over
