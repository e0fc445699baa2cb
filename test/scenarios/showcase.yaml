# The main job (scripts/main.sh): balance, drive, turn, jump, in one short run.
scenario:
  name: showcase
  description: >
    The robot starts standing. The operator enables it; it balances, drives forward at 1 m/s,
    turns on the spot at 1 rad/s, jumps on the spot and stops. The estimator, LQR, supervisor,
    jump and recovery controllers run against the Bullet simulator in lockstep. (The paper's
    stand-up is not part of it yet: the stand-up scenarios do not pass in this linkage, issue 8.)
  deployment: composed
  world: flat
  initial_state: standing
  seed: 1
  duration_s: 9.5
  operator:
    timeline:
      - {t: 0.0, enable: true}
      - {t: 1.5, v: 1.0}
      - {t: 3.5, v: 0.0}
      - {t: 4.5, omega: 1.0}
      - {t: 6.0, omega: 0.0}
      - {t: 7.0, request: jump}
  plots: [jump]
  criteria:
    - name: balancing
      why: enabled and upright, the supervisor hands the robot to the LQR
      mode: balancing
      when: ever
      to_s: 1.5
    - name: drives 1.5 m
      why: 2 s at 1 m/s with the ramps
      signal: distance
      reduce: delta
      from_s: 1.5
      to_s: 4.5
      above: 1.5
    - name: turns at 0.9 rad/s
      why: within 10 % of the commanded 1 rad/s after the ramp
      signal: omega
      reduce: max
      from_s: 4.5
      to_s: 6.0
      above: 0.9
    - name: jumps
      why: the supervisor gives the hips to the jump controller
      mode: jumping
      when: ever
      from_s: 7.0
    - name: clears 0.10 m
      why: the on_spot preset's apex
      signal: lowest_z
      reduce: max
      from_s: 7.0
      at_least: 0.10
    - name: balancing at the end
      why: back on its wheels, held by the LQR
      mode: balancing
      when: final
    - name: tilt under 25 deg
      why: the safety limit is 40 deg; balancing, driving and the landing stay well inside it
      signal: theta_deg
      reduce: max_abs
      below: 25
