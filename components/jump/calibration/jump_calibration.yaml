# One calibration jump (components/jump/README.md "Calibration"): on the spot from balancing at
# 0.45 m, the extraction at the fixed torque scale ${scale} whatever height is asked, so the
# take-off speed and the apex it gives can be measured (calibrate.sh runs it with --signals).
scenario:
  name: jump_calibration
  description: >
    Balancing at 0.45 m, the operator requests a jump on the spot; the jump controller extends
    the legs at ${scale} of the hips' torque envelope (jump.extract.calibration_scale).
  deployment: composed
  world: flat
  initial_state: standing
  seed: 41
  duration_s: 4
  variables: {scale: 0.3}
  stack_params: {jump.extract.calibration_scale: "${scale}"}
  operator:
    timeline:
      - {t: 0.0, enable: true}
      - {t: 1.0, request: jump}
  criteria:
    - name: jumps
      why: the supervisor gives the hips to the jump controller
      mode: jumping
      when: ever
    - name: balancing after landing
      why: a calibration jump must land like any other
      mode: balancing
      when: final
    - name: body never touches
      why: a jump lands on the wheels
      signal: body_contact
      reduce: max
      below: 0.5
