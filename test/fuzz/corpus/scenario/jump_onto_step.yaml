# The paper's jump onto a 0.10 m step with 0.9 m before and after it (V-B, Fig. 8).
scenario:
  name: jump_onto_step
  description: >
    A ${step_m} m step starts ${runup_m} m in front of the wheels' front (wheel radius 0.1 m)
    and is 0.9 m deep. The operator sets the onto_step preset (take-off at 0.65 +- 0.15 m/s,
    extension once the ToF sensors put the step's face 0.18 m ahead of the wheels) with an apex
    0.10 m above the step, drives at the preset's 0.65 m/s and requests a jump at once; once the
    jump has ended (balancing again) the operator stops, and the robot must come to rest within
    the 0.9 m of landing room.
  deployment: composed
  world:
    name: step_scenario
    ground_friction: 1.0
    obstacles:
      - {type: step, x_m: ${runup_m+0.1}, height_m: ${step_m}, depth_m: 0.9, width_m: 4.0}
  initial_state: standing
  seed: 47
  duration_s: 6
  variables: {step_m: 0.10, runup_m: 0.9}
  events:
    - {t: 0.2, jump_params: {preset: onto_step, height_m: ${step_m+0.10}}}
  operator:
    timeline:
      - {t: 0.0, enable: true}
      - {t: 0.5, v: 0.65, request: jump}
      - {t: 1.0, on_mode: balancing, v: 0.0}   # the jump has ended
  plots: [jump]
  criteria:
    - name: jumps
      why: the supervisor gives the hips to the jump controller
      mode: jumping
      when: ever
    - name: on the step at the end
      why: the wheels stand on the step's top (its height, less 1 cm for the tyre's compliance)
      signal: lowest_z
      reduce: final
      at_least: ${step_m-0.01}
    - name: stops on the step
      why: "0.9 m of landing room; the axle stays before the step's far edge less the wheel radius"
      signal: x
      reduce: final
      below: ${runup_m+0.9}
    - name: lands upright, tilt under 25 deg
      why: a landing the LQR can catch; the safety limit is 40 deg (0.7 rad)
      signal: theta_deg
      reduce: max_abs
      below: 25
    - name: balancing at the end
      why: the jump ends with the LQR holding the robot
      mode: balancing
      when: final
    - name: body never touches
      why: the jump clears the step's edge with the wheels
      signal: body_contact
      reduce: max
      below: 0.5
  envelope:
    variable: step_m
    low: 0.05
    high: 0.40
    passes: low
    resolution: 0.02
    figure: the highest step the robot jumps onto [m]
