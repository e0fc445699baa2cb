# Turning on the spot at the paper's top yaw rate, 1.1 rad/s (Table II).
scenario:
  name: turn
  description: >
    The operator asks for 1.1 rad/s (the supervisor's omega_max_rad_s) on the spot for 3 s,
    then for 0. The yaw reference ramps at 3 rad/s^2.
  deployment: composed
  world: flat
  initial_state: standing
  seed: 23
  duration_s: 5
  operator:
    timeline:
      - {t: 0.0, enable: true}
      - {t: 0.5, omega: 1.1}
      - {t: 3.5, omega: 0.0}
  criteria:
    - name: turns at 1.0 rad/s or more
      why: within 10 % of the commanded 1.1 rad/s once the ramp is over
      signal: omega
      reduce: min
      from_s: 2.0
      to_s: 3.5
      above: 1.0
    - name: stops turning
      why: the yaw rate must be back under 0.05 rad/s within 1.5 s of the command dropping
      signal: omega
      reduce: settle_time
      threshold: 0.05
      from_s: 3.5
      below: 1.5
    - name: stays on the spot
      why: turning on the spot moves the axle midpoint by little; 0.2 m allowed
      signal: distance
      reduce: max
      below: 0.2
    - name: tilt stays under 10 deg
      why: a turn on the spot needs no lean
      signal: theta_deg
      reduce: max_abs
      below: 10
    - name: balancing throughout
      why: turning is balancing with a yaw reference
      mode: balancing
      when: throughout
      from_s: 0.5
