# A jump on the spot (paper IV-B, V-B; Fig. 8 shows hip torques and the lowest/highest points).
scenario:
  name: jump_on_spot
  description: >
    Balancing at 0.45 m, the operator requests a jump (preset on_spot: the wheels' lowest point
    0.10 m above the floor at the apex). The jump controller retracts the legs, extends them at
    full hip torque, tucks them in flight and lands; the LQR resumes on landing.
  deployment: composed
  world: flat
  initial_state: standing
  seed: 41
  duration_s: 4
  operator:
    timeline:
      - {t: 0.0, enable: true}
      - {t: 1.0, request: jump}
  plots: [jump]
  criteria:
    - name: jumps
      why: the supervisor gives the hips to the jump controller
      mode: jumping
      when: ever
    - name: clears 0.10 m
      why: the preset's apex is the wheels' lowest point 0.10 m above the floor
      signal: lowest_z
      reduce: max
      from_s: 1.0
      at_least: 0.10
    - name: lands upright, tilt under 25 deg
      why: a landing the LQR can catch; the safety limit is 40 deg (0.7 rad)
      signal: theta_deg
      reduce: max_abs
      below: 25
    - name: balancing after landing
      why: the jump ends with the LQR holding the robot
      mode: balancing
      when: final
    - name: body never touches
      why: a jump lands on the wheels
      signal: body_contact
      reduce: max
      below: 0.5
