# A jump while driving (paper IV-B: the jump parameters differ for jumping while driving) at
# 1 m/s, 0.30 m high.
scenario:
  name: jump_while_driving
  description: >
    Driving at 1 m/s, the operator sets the while_driving preset (take-off at 1 m/s) with the
    wheels' lowest point ${apex_m} m above the floor at the apex and requests a jump; the LQR keeps the wheels during retract, trigger and extract, so the robot
    keeps its speed through the jump, lands and is stopped by the operator.
  deployment: composed
  world: flat
  initial_state: standing
  seed: 43
  duration_s: 6
  variables: {apex_m: 0.30}
  events:
    - {t: 0.2, jump_params: {preset: while_driving, height_m: ${apex_m}}}
  operator:
    timeline:
      - {t: 0.0, enable: true}
      - {t: 0.5, v: 1.0}
      - {t: 2.0, request: jump}
      - {t: 4.0, v: 0.0}
  plots: [jump]
  criteria:
    - name: jumps
      why: the supervisor gives the hips to the jump controller
      mode: jumping
      when: ever
    - name: apex at least the request less 0.03 m
      precision: true
      why: the wheels' lowest point reaches the height asked (the take-off model is vertical; the
        forward speed must not cost height)
      signal: lowest_z
      reduce: max
      from_s: 2.0
      at_least: ${apex_m-0.03}
    - name: apex at most the request plus 0.03 m
      precision: true
      why: and no higher
      signal: lowest_z
      reduce: max
      from_s: 2.0
      at_most: ${apex_m+0.03}
    - name: lands upright, tilt under 25 deg
      why: a landing the LQR can catch; the safety limit is 40 deg (0.7 rad)
      signal: theta_deg
      reduce: max_abs
      below: 25
    - name: travels on through the jump
      why: 1 m/s for about 3.5 s with the ramps is over 2.5 m
      signal: x
      reduce: final
      above: 2.5
    - name: balancing at the end
      why: the jump ends with the LQR holding the robot
      mode: balancing
      when: final
    - name: body never touches
      why: a jump lands on the wheels
      signal: body_contact
      reduce: max
      below: 0.5
