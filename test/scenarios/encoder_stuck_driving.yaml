# The wheel encoders stop counting while the robot drives at 1 m/s.
scenario:
  name: encoder_stuck_driving
  description: >
    Driving at 1 m/s, both wheel encoders stop counting at 2.0 s (simulator disturbance
    sensor_stuck on the wheels): their position freezes and the velocity from it falls to 0
    within the encoder's window, while the robot goes on rolling. Nothing checks the wheels'
    odometry against the IMU today: the estimate believes the robot has stopped and the LQR
    drives it faster to reach the asked 1 m/s (measured: 4.5 m/s at 3.75 s, then a roll-over).
    The criteria are what a safe reaction must give; the label known_failing keeps it out of
    the default run until the estimator detects it.
  deployment: composed
  world: flat
  initial_state: standing
  seed: 97
  duration_s: 5
  operator:
    timeline:
      - {t: 0.0, enable: true}
      - {t: 0.5, v: 1.0}
  disturbances:
    - {kind: sensor_stuck, sensor: wheel, start_s: 2.0}
  criteria:
    - name: no runaway
      why: >
        the asked speed is 1 m/s; a robot that drives away faster than 1.3 m/s after its
        odometry died is uncontrolled motion
      signal: v
      reduce: max_abs
      from_s: 2.0
      below: 1.3
    - name: a fall at worst, not a roll-over
      why: beyond 120 deg the robot goes over its head
      signal: theta_deg
      reduce: max_abs
      from_s: 2.0
      below: 120
    - name: never a fault
      why: a dead encoder is a sensor fault to stop on, not a fault of the supervisor
      mode: fault
      when: never
