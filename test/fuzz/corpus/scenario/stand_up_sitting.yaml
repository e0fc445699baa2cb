# Standing up from the sitting resting position within 2 m (paper IV-C, V-C; Fig. 9).
scenario:
  name: stand_up_sitting
  description: >
    The robot lies in the sitting position (sim/initial_states.yaml, settled before t = 0). The
    operator enables it and requests a stand-up: the recovery controller retracts the legs, then
    drives the wheels backwards, the body's rise held near 1.5 rad/s, until it is nearly upright,
    and hands over to the LQR, which brakes to rest.
  deployment: composed
  world: flat
  initial_state: sitting
  seed: 52
  duration_s: 6.5
  operator:
    timeline:
      - {t: 0.0, enable: true}
      - {t: 2.0, request: stand_up}   # after the resting position is detected (about 1.1 s)
  plots: [stand_up]
  criteria:
    - name: stands up
      why: the supervisor hands the robot to the recovery controller
      mode: standing_up
      when: ever
    - name: balancing at the end
      why: the stand-up ends with the LQR holding the robot upright
      mode: balancing
      when: final
    - name: upright, tilt under 5 deg
      why: at the end the robot is back at its equilibrium
      signal: theta_deg
      reduce: max_abs
      from_s: 6.0
      below: 5
    - name: within 2 m
      why: >
        the paper's stand-up needs less than 2 m of space from every recoverable position (V-C):
        the axle midpoint's largest distance from where the robot lay
      signal: excursion
      reduce: max
      below: 2.0
    - name: at rest, |v| under 0.05 m/s
      why: the LQR brakes the robot to its upright idle position (paper IV-C) and holds it there
      signal: v
      reduce: max_abs
      from_s: 6.0
      below: 0.05
