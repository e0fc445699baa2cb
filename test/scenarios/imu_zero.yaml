# The IMU reads zeros while balancing (a dead sensor behind a live bridge).
scenario:
  name: imu_zero
  description: >
    While balancing, the IMU reads zeros on every channel from 1.5 s on (simulator disturbance
    sensor_zero): no rate, no specific force, stamps and counters going on. The first zero
    sample is new; from the second repeat of it on the estimator refuses them as frozen
    (estimator.limits.imu_frozen_repeats) and predicts without the IMU, after
    estimator.limits.imu_predict_steps (4) such steps it publishes no estimate, and the
    supervisor answers the step without one with the safe command.
  deployment: composed
  world: flat
  initial_state: standing
  seed: 95
  duration_s: 4
  operator:
    timeline:
      - {t: 0.0, enable: true}
  disturbances:
    - {kind: sensor_zero, sensor: imu, start_s: 1.5}
  criteria:
    - name: balancing before the fault
      why: the fault happens to a healthy robot
      mode: balancing
      when: throughout
      from_s: 0.5
      to_s: 1.499
    - name: drives safe within 10 ms of the fault
      why: >
        the zeros of 1.500 s are a new reading, 1.501 s repeats it once, 1.502 s twice and is
        refused; the estimates of 1.502 to 1.505 s are predicted without the IMU, the step at
        1.506 s gets none and is answered with the safe command (measured: safe from 1.506 s),
        within the 10 ms the reliability issue asks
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
        bounded by the height the body falls from (0.45 m; measured 0.43 m)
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
