# The IMU hangs while balancing: its samples keep coming, their values frozen.
scenario:
  name: imu_stuck
  description: >
    While balancing, the IMU (or its bridge) hangs at 1.5 s: samples keep their stamps and
    counters but repeat the last reading (simulator disturbance sensor_stuck). A live IMU never
    repeats all six channels bit for bit, so the estimator refuses the second repeat and every
    later one (estimator.limits.imu_frozen_repeats) and predicts without the IMU, flagging
    IMU_DROPOUT; after estimator.limits.imu_predict_steps (4) such steps it publishes no
    estimate (dead reckoning is nothing to balance on), and the supervisor answers the step
    without one with the safe command: the robot falls softly instead of balancing blind.
  deployment: composed
  world: flat
  initial_state: standing
  seed: 95
  duration_s: 4
  operator:
    timeline:
      - {t: 0.0, enable: true}
  disturbances:
    - {kind: sensor_stuck, sensor: imu, start_s: 1.5}
  criteria:
    - name: balancing before the fault
      why: the fault happens to a healthy robot
      mode: balancing
      when: throughout
      from_s: 0.5
      to_s: 1.499
    - name: drives safe within 10 ms of the fault
      why: >
        the sample at 1.500 s is the first repeat (detectable from then on), the one at 1.501 s
        the second, refused; the estimates of 1.501 to 1.504 s are predicted without the IMU, the
        step at 1.505 s gets none and is answered with the safe command (measured: safe from
        1.505 s), within the 10 ms the reliability issue asks
      signal: drives_safe
      reduce: min
      from_s: 1.51
      at_least: 1
    - name: safe stop to the end
      why: nothing may leave the safe stop while the IMU stays hung
      mode: safe_stop
      when: throughout
      from_s: 1.51
    - name: a fall, not a roll-over
      why: >
        with the wheels at zero torque and the hips damped the robot tips onto its body (about
        76 deg) and no further; beyond 120 deg it would have gone over its head
      signal: theta_deg
      reduce: max_abs
      from_s: 1.5
      below: 120
    - name: no uncontrolled motion
      why: >
        nothing drives the wheels: the axle moves no more than the fall rolls it, which is
        bounded by the height the body falls from (0.45 m; measured 0.44 m)
      signal: distance
      reduce: delta
      from_s: 1.5
      below: 0.5
    - name: at rest at the end
      why: a fallen robot with nothing driven comes to rest
      signal: v
      reduce: max_abs
      from_s: 3.7
      below: 0.05
