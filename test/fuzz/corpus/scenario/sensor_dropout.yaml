# Sensor dropouts shorter than the staleness bounds are ridden through.
scenario:
  name: sensor_dropout
  description: >
    While balancing, the wheel encoders go silent for 15 ms (under the estimator's 20 ms
    input_timeout_s: it predicts through them) and later the IMU for 3 ms (3 steps, under the
    supervisor's estimate_stale_steps of 5). Short gaps on a serial line or a CAN bus happen;
    neither may cost the robot its balance or trip the safe state.
  deployment: composed
  world: flat
  initial_state: standing
  seed: 71
  duration_s: 4
  operator:
    timeline:
      - {t: 0.0, enable: true}
  disturbances:
    - {kind: sensor_dropout, sensor: wheel, start_s: 1.0, duration_s: 0.015}
    - {kind: sensor_dropout, sensor: imu, start_s: 2.0, duration_s: 0.003}
  criteria:
    - name: balancing throughout
      why: a dropout shorter than the bounds must not trip the safe state
      mode: balancing
      when: throughout
      from_s: 0.5
    - name: tilt stays under 3 deg
      why: the same bound as balancing at standstill
      signal: theta_deg
      reduce: max_abs
      from_s: 0.5
      below: 3
    - name: no drift in velocity
      why: the same bound as balancing at standstill
      signal: v
      reduce: max_abs
      from_s: 1.0
      below: 0.05
    # Against the ground truth of each step (estimate minus truth at the same stamp): the
    # estimator predicts through both gaps (measured 0.06 deg and 0.007 m/s at most).
    - name: tilt estimate within 0.3 deg of the truth
      precision: true
      why: a tenth of the balance bound; a gap ridden through must not leave the LQR a tilt error
      signal: estimate_error_theta_deg
      reduce: max_abs
      from_s: 0.5
      below: 0.3
    - name: velocity estimate within 0.02 m/s of the truth
      precision: true
      why: 15 ms without wheels predicted from the accelerometer; 0.02 m/s is what 1.3 m/s^2 of
        unmodelled acceleration would leave over the gap
      signal: estimate_error_v
      reduce: max_abs
      from_s: 0.5
      below: 0.02
