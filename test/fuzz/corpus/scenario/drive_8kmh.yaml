# Driving at the paper's top speed, 8 km/h = 2.22 m/s (Table II), and stopping again.
scenario:
  name: drive_8kmh
  description: >
    From rest the operator asks for 2.3 m/s for 5 s, then for 0. The supervisor's cap is set
    just above 8 km/h for this run (2.3 m/s; as configured it is 2.2 m/s, 7.9 km/h), so the
    robot is asked for a little more than the paper's top speed and the criterion is the ground
    truth's mean over 2 s. The supervisor ramps the reference at 1.5 m/s^2: at speed by about
    2.2 s, stopped about 2 s after the command drops.
  deployment: composed
  world: flat
  initial_state: standing
  seed: 21
  duration_s: 9
  stack_params: {supervisor.setpoint.v_max_m_s: "2.3"}
  operator:
    timeline:
      - {t: 0.0, enable: true}
      - {t: 0.5, v: 2.3}
      - {t: 5.5, v: 0.0}
  criteria:
    - name: 8 km/h over 2 s
      why: the paper's top speed, 2.22 m/s, as the mean of the ground truth over 3.0 to 5.0 s
      signal: v
      reduce: mean
      from_s: 3.0
      to_s: 5.0
      at_least: 2.222
    - name: holds it
      why: every sample of those 2 s within 0.1 m/s of it (no surge hiding a slow part)
      signal: v
      reduce: min
      from_s: 3.0
      to_s: 5.0
      above: 2.12
    - name: no faster than 2.53 m/s
      why: an overshoot of more than 10 % of the 2.3 m/s cap would mean the speed limit does not hold
      signal: v
      reduce: max
      below: 2.53
    - name: stopped within 3 s
      why: the ramp down takes 1.5 s; 3 s leaves the LQR time to settle
      signal: v
      reduce: settle_time
      threshold: 0.05
      from_s: 5.5
      below: 3.0
    - name: tilt stays under 15 deg
      why: 1.5 m/s^2 needs about 9 deg of lean; 15 deg leaves room for the transients
      signal: theta_deg
      reduce: max_abs
      below: 15
    - name: drove at least 6 m
      why: 4 s at up to 2.2 m/s with the ramps is about 7 m
      signal: x
      reduce: final
      above: 6.0
    - name: balancing throughout
      why: driving is balancing with a velocity reference
      mode: balancing
      when: throughout
      from_s: 0.5
    - name: body never touches
      why: only the wheels may touch the floor
      signal: body_contact
      reduce: max
      below: 0.5
