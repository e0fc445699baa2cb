# Turning at the paper's top yaw rate, 1.1 rad/s (Table II), while driving at 1 m/s.
scenario:
  name: turn_while_driving
  description: >
    The operator drives at 1 m/s, asks for 1.1 rad/s (the supervisor's omega_max_rad_s) for 3 s
    while keeping the speed, then for 0 and stops. A 0.9 m radius at 1.1 m/s^2 of lateral
    acceleration: well under the upright turn's 4.1 m/s^2 lift threshold, so both wheels stay
    down without a lean.
  deployment: composed
  world: flat
  initial_state: standing
  seed: 29
  duration_s: 7
  operator:
    timeline:
      - {t: 0.0, enable: true}
      - {t: 0.5, v: 1.0}
      - {t: 2.0, omega: 1.1}
      - {t: 5.0, omega: 0.0}
      - {t: 5.5, v: 0.0}
  criteria:
    - name: turns at 1.0 rad/s or more
      why: within 10 % of the commanded 1.1 rad/s at every sample once the 0.4 s ramp is over
      signal: omega
      reduce: min
      from_s: 2.6
      to_s: 5.0
      above: 1.0
    - name: keeps driving at 0.9 m/s or more
      why: the turn must not cost the speed (within 10 % of 1 m/s at every sample of the turn)
      signal: v
      reduce: min
      from_s: 2.6
      to_s: 5.0
      above: 0.9
    - name: both wheels on the ground
      why: 1.1 m/s^2 of lateral acceleration lifts no wheel
      signal: wheels_on_ground
      reduce: min
      from_s: 0.5
      at_least: 2
    - name: stops turning
      why: the yaw rate back under 0.05 rad/s within 1.5 s of the command dropping
      signal: omega
      reduce: settle_time
      threshold: 0.05
      from_s: 5.0
      below: 1.5
    - name: tilt stays under 15 deg
      why: the bound of driving at speed
      signal: theta_deg
      reduce: max_abs
      below: 15
    - name: balancing throughout
      why: a turn while driving is balancing with two references
      mode: balancing
      when: throughout
      from_s: 0.5
    - name: body never touches
      why: the wheels carry the robot through the turn
      signal: body_contact
      reduce: max
      below: 0.5
