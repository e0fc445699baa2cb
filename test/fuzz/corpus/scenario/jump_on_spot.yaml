# A jump on the spot (paper IV-B, V-B; Table II: a 0.4 m jump; Fig. 8 shows hip torques and the
# lowest/highest points). CI runs it at 0.40 m (this file) and at 0.10 and 0.25 m (--set apex_m).
scenario:
  name: jump_on_spot
  description: >
    Balancing at 0.45 m, the operator asks for a jump on the spot with the wheels' lowest point
    ${apex_m} m above the floor at the apex. The jump controller retracts the legs, chooses the
    extraction torque from its calibrated take-off model, extends them, tucks them in flight
    and lands; the LQR resumes on landing.
  deployment: composed
  world: flat
  initial_state: standing
  seed: 41
  duration_s: 4
  variables: {apex_m: 0.40}
  events:
    - {t: 0.2, jump_params: {preset: on_spot, height_m: ${apex_m}}}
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
    # The jump's height as asked: the take-off model is calibrated at fixed torque scales
    # (components/jump/README.md "Calibration"), not at these heights; +-0.03 m is the tolerance
    # the jump promises over 0.10 to 0.45 m (the calibration's fit is within 0.008 m).
    - name: apex at least the request less 0.03 m
      precision: true
      why: the wheels' lowest point reaches the height asked
      signal: lowest_z
      reduce: max
      from_s: 1.0
      at_least: ${apex_m-0.03}
    - name: apex at most the request plus 0.03 m
      precision: true
      why: and no higher (a jump higher than asked hits what is above it, lands harder)
      signal: lowest_z
      reduce: max
      from_s: 1.0
      at_most: ${apex_m+0.03}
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
