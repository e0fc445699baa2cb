# The main job (scripts/main.sh): stand up, balance, drive, turn, jump, in one short run.
scenario:
  name: showcase
  description: >
    The robot starts sitting (the paper's resting position, Fig. 5). The operator enables it and
    asks for a stand-up; it balances, drives forward at 1 m/s, turns on the spot at 1 rad/s,
    jumps on the spot and stops. The estimator, LQR, supervisor, jump and recovery controllers
    run against the Bullet simulator in lockstep.
  deployment: composed
  world: flat
  initial_state: sitting
  seed: 1
  duration_s: 14
  operator:
    timeline:
      - {t: 0.0, enable: true}
      - {t: 1.5, request: stand_up}   # after the resting position is detected (about 1.1 s)
      - {t: 6.0, v: 1.0}
      - {t: 8.0, v: 0.0}
      - {t: 9.0, omega: 1.0}
      - {t: 10.5, omega: 0.0}
      - {t: 11.5, request: jump}
  plots: [stand_up, jump]
  criteria:
    - name: stands up
      why: the supervisor hands the resting robot to the recovery controller
      mode: standing_up
      when: ever
      to_s: 3.0
    - name: balancing after the stand-up
      why: the recovery controller hands over to the LQR once the body is nearly upright
      mode: balancing
      when: ever
      to_s: 6.0
    - name: stand-up within 2 m
      why: the paper's stand-up needs less than 2 m of space (V-C)
      signal: excursion
      reduce: max
      to_s: 6.0
      below: 2.0
    - name: drives 1.5 m
      why: 2 s at 1 m/s with the ramps
      signal: distance
      reduce: delta
      from_s: 6.0
      to_s: 9.0
      above: 1.5
    - name: turns at 0.9 rad/s
      why: within 10 % of the commanded 1 rad/s, every sample after the 0.5 s ramp until the stop
      signal: omega
      reduce: min
      from_s: 9.5
      to_s: 10.5
      above: 0.9
    - name: jumps
      why: the supervisor gives the hips to the jump controller
      mode: jumping
      when: ever
      from_s: 11.5
    - name: apex within 0.03 m of the on_spot preset's 0.10 m
      precision: true
      why: the jump's height as asked (config/jump.yaml presets.on_spot), from below
      signal: lowest_z
      reduce: max
      from_s: 11.5
      at_least: 0.07
    - name: and from above
      precision: true
      why: no higher than asked
      signal: lowest_z
      reduce: max
      from_s: 11.5
      at_most: 0.13
    - name: balancing at the end
      why: back on its wheels, held by the LQR
      mode: balancing
      when: final
    - name: tilt under 25 deg once balancing
      why: the safety limit is 40 deg; balancing, driving and the landing stay well inside it
      signal: theta_deg
      reduce: max_abs
      from_s: 6.0
      below: 25
