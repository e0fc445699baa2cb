# Single glitched IMU samples while balancing are ridden through.
scenario:
  name: imu_spike
  description: >
    While balancing, three single IMU samples (at 1.0, 1.5 and 2.0 s) carry a glitch of 1 rad/s
    on every gyro axis and 1 m/s^2 on every accelerometer axis (simulator disturbance
    sensor_spike; under full scale, so nothing flags them): a bit error on the line that the
    CRC let through. One sample moves the estimate for one step: the robot must keep balancing
    and the estimate must be back on the truth at once.
  deployment: composed
  world: flat
  initial_state: standing
  seed: 96
  duration_s: 3
  operator:
    timeline:
      - {t: 0.0, enable: true}
  disturbances:
    - {kind: sensor_spike, sensor: imu, start_s: 1.0, magnitude: 1.0}
    - {kind: sensor_spike, sensor: imu, start_s: 1.5, magnitude: -1.0}
    - {kind: sensor_spike, sensor: imu, start_s: 2.0, magnitude: 1.0}
  criteria:
    - name: balancing throughout
      why: a glitched sample is no reason to stop
      mode: balancing
      when: throughout
      from_s: 0.5
    - name: tilt stays under 1 deg
      why: >
        standstill with sensor noise only stays within about 0.5 deg with this seed's residual
        bias; one sample's 1 rad/s integrates to 0.06 deg and the step's velocity glitch to one
        torque step of the LQR
        (measured: 0.62 deg at most)
      signal: theta_deg
      reduce: max_abs
      from_s: 0.5
      below: 1
    - name: tilt estimate within 0.7 deg of the truth
      why: >
        this seed's residual IMU bias after the start-up calibration already puts the tilt
        estimate 0.43 deg off before the first spike (the bias walk moves it by about 0.1 deg
        over the run); a spike adds about 0.06 deg (one sample of 1 rad/s), which the
        accelerometer then corrects (measured: 0.60 deg at most)
      signal: estimate_error_theta_deg
      reduce: max_abs
      from_s: 0.5
      below: 0.7
    - name: velocity estimate back within 0.03 m/s at once
      why: >
        the glitched step's velocity estimate is off by 0.4 m/s (the pitch rate enters the
        wheel-based velocity), the next within 0.03 m/s (the bound of sensor_dropout, 0.02, plus
        the decay of the one step): the time from the last spike until the error stays under
        0.03 m/s is at most 2 steps
      signal: estimate_error_v
      reduce: settle_time
      threshold: 0.03
      from_s: 2.0
      below: 0.0025
