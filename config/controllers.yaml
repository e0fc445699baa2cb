# Controller parameters. One top-level section per component: `lqr:` (components/lqr) here;
# `supervisor:`, `jump:`, `recovery:`, ... are added by their components below it.

lqr:
  period_s: 0.001          # control period (s); the 1 kHz chain (ARCHITECTURE.md, Rates)
  heights: 10              # design heights, equally spaced over robot.leg.height_min..max (paper IV-A)
  # Diagonal weights (paper IV-A: six of them). Bryson-style: 1 / (acceptable deviation)^2.
  # The paper's four-state LQR: what runs while jumping (and in every mode without `integral`).
  weights:
    q_theta: 100.0         # 1/rad^2: 0.1 rad of tilt
    q_theta_dot: 1.0       # s^2/rad^2: 1 rad/s of pitch rate
    q_v: 4.0               # s^2/m^2: 0.5 m/s of velocity error
    q_omega: 4.0           # s^2/rad^2: 0.5 rad/s of yaw rate error
    r_left: 0.33           # 1/Nm^2: ~1.75 Nm, half the wheel motor's 3.5 Nm
    r_right: 0.33
  # Integral action while balancing: the design augmented by p = integral of (v - v_ref) dt,
  # with its own weights (components/lqr/README.md: holding 20 N at the top of the body needs a
  # 20 deg lean reached without giving way at 1 m/s, which takes a stiffer pitch loop; the
  # pitch-rate weight keeps the response to a stick hit inside the IMU's 100 deg/s gyro range).
  integral:
    weights:
      q_theta: 1000.0      # 1/rad^2: 0.03 rad of tilt
      q_theta_dot: 16.0    # s^2/rad^2: 0.25 rad/s of pitch rate
      q_v: 4.0             # s^2/m^2: 0.5 m/s of velocity error
      q_omega: 4.0         # s^2/rad^2: 0.5 rad/s of yaw rate error
      r_left: 0.15         # 1/Nm^2: ~2.6 Nm
      r_right: 0.15
      q_position: 400.0    # 1/m^2: 0.05 m behind or ahead of the reference's position
    limit_m: 3.0           # anti-windup: |p| clamped to this (m)
    hold_above_accel_m_s2: 0.05  # p held while the reference accelerates faster (m/s^2)
  reference:
    smoothing_s: 0.25      # the setpoint's v through a critically damped filter (poles -1/this)
    accel_max_m_s2: 2.0    # its acceleration limit; that acceleration is fed forward (lean, torque)
  torque_limit_nm: 3.5     # per wheel; <= robot.wheel_motor.peak_torque_nm (paper II-B)
  height:
    height_rate_m_s: 0.2   # commanded height changes at most this fast
    hip_rate_rad_s: 3.0    # hip targets move at most this fast (ANYdrive limit 12 rad/s)
  # Lean (components/lqr/README.md, "Lean"): the legs at h +- (track/2) tan(beta) roll the body by
  # beta (+ left side up, the estimator's convention) about the commanded height.
  lean:
    # command: the operator's beta (Setpoint.beta_rad, gated by supervisor.setpoint.beta_*);
    # auto: into the turn, beta = -atan(v_ref omega_ref / g); off: level. No client sends a beta
    # today (teleop and the console send 0), so `command` changes no run.
    mode: command
    # |beta| at most (rad), from any source; the legs' range about h limits it further (0 at 0.31
    # and 0.66 m, 0.61 rad at 0.45 m, 0.50 at 0.55 m). 0.1 rad under supervisor.safety.roll_limit_rad
    # (0.5: SAFE_STOP) for the roll the hips' compliance adds or takes. The auto lean asks for it
    # at 4.1 m/s^2; the paper's limits (2.2 m/s x 1.1 rad/s) ask for 0.24 rad.
    max_rad: 0.4
    # The limited beta goes through a critically damped filter (poles at -1/smoothing_s): a step
    # in the legs' speeds would have to roll the body (~2 kg m^2 about the axle line) at once and
    # lifts the wheel whose leg retracts instead (seen in the sim). A ramp of r rad/s then starts
    # and ends with at most r / (e smoothing_s) of roll acceleration: 1.2 rad/s^2 for the
    # supervisor's 0.5 rad/s beta ramp, 2.2 for the auto lean of a 3 m/s turn whose yaw rate
    # ramps at 3 rad/s^2. Rolling inward costs the inner wheel load, so the lean has to be built
    # before the lateral acceleration is: at 3 m/s the lean holds a yaw ramp of 2 rad/s^2, not
    # 2.5 (test/scenarios/turn_lean.yaml ramps at 1.5).
    smoothing_s: 0.15
    # Roll rate limit of the filtered reference (rad/s): 1 rad/s moves each leg at 0.20-0.24 m/s,
    # about the height rate, which bounds each leg too.
    rate_max_rad_s: 1.0
  # The jump's extraction: the legs' thrust pitches the body up to lift-off (0.7 rad/s at a 0.40 m
  # jump on the spot without this, landing at 22 deg and falling); the wheels damp it, per wheel
  # this x theta_dot on top of the LQR (components/lqr/README.md, "Take-off").
  takeoff:
    pitch_damping_nm_s_rad: 15.0

# State estimator (components/estimator, README there): Kalman filters on imu, wheel_state and
# hip_state. Every key is optional (defaults in estimator_params.hpp); units SI, noise figures are
# standard deviations.
estimator:
  period_s: 0.001              # nominal IMU period (s)
  initializing_s: 0.2          # INITIALIZING this long after start (s)
  dropout_hold_s: 0.05         # IMU_DROPOUT stays set this long after a gap (s)
  input_timeout_s: 0.02        # wheel/hip missing longer than this: DEGRADED (s)
  degraded_theta_sigma_rad: 0.035  # theta sigma above this: DEGRADED (2 deg)
  imu_position_m: [0.0, 0.0, 0.05] # IMU in the body frame (m): where the simulator mounts it (config/sim.yaml imu.position_body_m); set to the robot's mount on hardware
  sync:
    match: exact               # exact (lockstep sim: same stamp) | latest (hardware)
    max_age_s: 0.005           # latest: wheel/hip samples at most this far from the IMU stamp (s)
    exact_wait_s: 0.02         # exact, with no clock saying what the step carries (a player):
                               # an IMU sample waits this much wall time for its wheel and hip
                               # samples, then goes without (the simulator's clock says it) (s)
  noise:
    gyro_rad_s: 0.005          # per-sample gyro noise at period_s (rad/s)
    gyro_bias_walk_rad_s2: 0.0002  # bias random walk (rad/s per sqrt(s))
    gyro_bias_initial_rad_s: 0.005 # initial bias uncertainty (rad/s): the IMU driver calibrates
                                   # the gyro at standstill (residual ~0.001 rad/s, 0.05 deg/s)
    accel_m_s2: 0.8            # tilt measurement noise incl. unmodelled motion (m/s^2)
    accel_gate_m_s2: 2.0       # | |f - a_known| - g | above this: no tilt from the accelerometer
    accel_gate_leg_speed_m_s: 0.5  # the legs move the IMU faster (a jump; balancing: 0.2 m/s): no tilt
    accel_process_m_s2: 0.5    # velocity prediction noise (m/s^2 per sqrt(Hz))
    wheel_rad_s: 0.05          # wheel speed noise (rad/s)
    yaw_rate_rad_s: 0.05       # yaw rate from the wheels (rad/s)
    hip_rad: 0.002             # hip encoder noise (rad)
    accel_comp_tau_s: 0.02     # low-pass of the tilt measurement (f, known acceleration, u) (s)
  slip:
    gate_sigma: 5.0            # wheel speed innovation beyond this many sigma ...
    gate_min_m_s: 0.15         # ... and beyond this (m/s): slip, wheels not used
    yaw_gate_rad_s: 0.6        # wheel vs gyro yaw rate beyond this (rad/s): slip
    max_duration_s: 0.3        # slip longer than this: re-anchor the velocity to the wheels (s)
  contact:
    add_knee_spring: true      # hip_state torque is the actuator's: add the knee spring for the load
    load_low: 0.10             # leg load / standing load: below = flight evidence
    load_high: 0.35            # above = contact evidence
    freefall_low: 0.25         # |accel| / g: below = flight evidence
    freefall_high: 0.6         # above = contact evidence
    tau_s: 0.005               # smoothing of the contact probability (s)
    enter: 0.6                 # contact when the probability rises above this
    leave: 0.4                 # no contact when it falls below this
  resting:
    still_rate_rad_s: 0.15     # |body rate| below this counts as still (rad/s)
    leave_rate_rad_s: 1.0      # above: no longer resting (rad/s)
    dwell_s: 0.5               # still in a region this long: resting (s)
    hysteresis_rad: 0.15       # a region is left only this far outside it (rad)
    sideways_roll_rad: 0.9     # |roll| above: sideways
    # The simulated robot (config/sim.yaml, bumpers) rests crouched at -0.68 rad sitting and
    # +0.76 rad planking, legs extended at -1.15 / +0.99 rad, and laying on its back at -1.57 rad
    # with the wheels in the air.
    planking_theta_rad: 0.5    # theta above: planking
    sitting_theta_rad: -0.5    # theta below: on the back, sitting ...
    laying_theta_rad: -1.35    # ... and below this laying, if the legs are retracted
    laying_max_height_m: 0.55  # leg height below which a robot far back is laying (m)
    hysteresis_m: 0.03         # the height bound is left only this far beyond it (m)
  saturation:
    # The ADIS16460 clips at +-100 deg/s and +-5 g and flags it (IMU_STATUS_GYRO_/ACCEL_SATURATED;
    # the sim likewise, config/sim.yaml imu.gyro_range_rad_s / accel_range_m_s2). A hard hit makes
    # the body pitch faster than that: the clipped rate must not be integrated as if exact.
    gyro_range_rad_s: 1.745    # gyro full scale (rad/s), 100 deg/s; <= limits.gyro_max_rad_s
    range_margin_rad_s: 0.005  # a flagged axis this close to full scale is the clipped one (rad/s):
                               # the clip is at full scale exactly, noise below it is 0.0013 rad/s
    # While the pitch axis clips its rate comes from the wheels and the accelerometer's velocity
    # (rolling without slip): w = r (wheel + rate_y) + lever arm, solved for rate_y over about
    # 0.6 m. A velocity error of 1-2 cm/s, persisting over a ~0.1 s saturation, is a tilt error of
    # ~0.3 deg: a walk of 0.1 rad/sqrt(s) covers it by several sigma.
    wheel_tilt_walk_rad_sqrt_s: 0.1
    # Without a substitute (no wheels, in flight, or the accelerometer clipping too) the clipped
    # value is held: the true rate is beyond it by up to several rad/s (the sim's stick hits reach
    # 4-6 rad/s), 0.6 rad/sqrt(s) = 11 deg after 0.1 s.
    held_tilt_walk_rad_sqrt_s: 0.6
    accel_range_m_s2: 49.0     # accelerometer full scale (m/s^2), 5 g; <= limits.accel_max_m_s2
    accel_range_margin_m_s2: 0.1  # as range_margin_rad_s (noise 0.01-0.05 m/s^2)
    # A clipped accelerometer sample hid up to (accel_max - range) * period of velocity, 0.25 m/s
    # at 1 kHz; the hit of a stick (3-6 N s on 10 kg) is 0.3-0.6 m/s in one sample. The velocity
    # filter's variance grows by this squared, so the wheels re-anchor it instead of being taken
    # for slip (m/s per clipped sample).
    accel_clip_velocity_sigma_m_s: 0.2
    # The accelerometer's tilt is used again this long after the last clipped sample (s): 3 time
    # constants of noise.accel_comp_tau_s, when the low-pass keeps 5 % of the clipped samples.
    tilt_resume_s: 0.06
  limits:
    gyro_max_rad_s: 40.0       # |rate| above: malformed sample
    accel_max_m_s2: 300.0
    wheel_speed_max_rad_s: 200.0
    hip_margin_rad: 0.3        # hip angle this far beyond the mechanical range: malformed
    max_gap_s: 0.5             # IMU stamps further apart: rejected as an absurd gap
    # Samples equal to the one before on all six channels, this many in a row: a hung IMU (its
    # noise, hundreds of counts of its resolution, never repeats); rejected until they move.
    imu_frozen_repeats: 2
    # Steps in a row without a usable IMU sample (missing, malformed, frozen) still published,
    # predicted from the last rates; later ones are not: dead reckoning is no estimate to balance
    # on, and the supervisor's missing-estimate rule (fusion) takes over. 4 rides through the
    # short gaps of a serial line (3 ms in test/scenarios/sensor_dropout.yaml).
    imu_predict_steps: 4

# The supervisor (components/supervisor): modes, ownership, setpoint gating, safety. Steps are
# control steps (one per state estimate); times in s, angles in rad.
supervisor:
  period_s: 0.001            # control period, for the reference rate limits
  fusion:
    wait_for_lqr: true       # waited for from step 0 (determinism in lockstep); others once seen
    wait_for_jump: false
    wait_for_recovery: false
    wait_for_operator: false # lockstep: each step waits for the operator's command of that step
    estimate_stale_steps: 5  # clock ticks whose estimate never came before SAFE_STOP (1..9)
    realtime_timeout_s: 0.02 # wall bound on a step's inputs in real time / on hardware
    lockstep_timeout_s: 2.0  # wall bound in lockstep (a loaded 2-core machine stalls for 100s of ms)
  setpoint:
    enable_on_start: false   # true: enabled without an operator (sim scenarios)
    operator_stale_steps: 250  # silent operator for 0.25 s: v and omega ramp to zero
    v_max_m_s: 2.2           # paper: 8 km/h
    omega_max_rad_s: 1.1     # paper: 1.1 rad/s
    accel_max_m_s2: 1.5
    yaw_accel_max_rad_s2: 3.0
    height_rate_m_s: 0.2
    height_default_m: 0.45   # within robot.leg.height_min_m..height_max_m
    # The operator's lean (lqr.lean.mode command) is a static lean: nothing balances it, so it
    # keeps half the track of margin (0.2 rad moves the CoM 0.09-0.10 m inward at 0.45-0.60 m; at
    # lqr.lean.max_rad 0.4 a standing robot at 0.55 m would tip over its inner wheel at 0.7 m/s^2
    # of push). The auto lean does not pass here: it is computed in the LQR from the gated v and
    # omega, balanced by the turn that asks for it, and capped by lqr.lean.max_rad.
    beta_max_rad: 0.2
    beta_rate_rad_s: 0.5
  safety:
    tilt_limit_rad: 0.7      # |theta| beyond: SAFE_STOP (balancing, jumping)
    roll_limit_rad: 0.5
    upright_tilt_rad: 0.15   # |theta| within: balancing may start
    maneuver_start_timeout_steps: 500
    mode_publish_period_steps: 100   # robot_mode at 10 Hz of steps
    # Proposal limits default to robot.yaml's (wheel 3.5 Nm, hip 40 Nm, 12 rad/s); only tighter.
    hip_kp_max_nm_rad: 500.0
    hip_kd_max_nm_s_rad: 20.0
    wheel_damping_max_nm_s_rad: 5.0
  safe_state:
    wheels: damping          # damping or zero_torque (startup, resting)
    wheel_damping_nm_s_rad: 0.3
    # SAFE_STOP and FAULT, a robot that falls: zero torque, as the drivers' watchdog leaves the
    # wheels. Damped wheels tip a falling robot over its head (test/faults, docs/faults.md).
    stop_wheels: zero_torque
    stop_wheel_damping_nm_s_rad: 0.0
    hip_damping_nm_s_rad: 2.0
    hold_hip_kp_nm_rad: 60.0   # hips held while the LQR asks only for the wheels
    hold_hip_kd_nm_s_rad: 2.0
