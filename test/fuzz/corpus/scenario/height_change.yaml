# Changing the leg height over its whole range while balancing: 0.31 m to 0.66 m (Table II).
scenario:
  name: height_change
  description: >
    While balancing at 0.45 m the operator asks for the lowest height, 0.31 m, then for the
    highest, 0.66 m, then for 0.45 m again. The supervisor limits the height rate to 0.2 m/s,
    so each change takes 0.7 to 1.8 s; the LQR's gains follow the height (gain scheduling).
  deployment: composed
  world: flat
  initial_state: standing
  seed: 31
  duration_s: 7
  operator:
    initial_h_m: 0.45
    timeline:
      - {t: 0.0, enable: true}
      - {t: 0.5, h: 0.31}
      - {t: 2.0, h: 0.66}
      - {t: 4.5, h: 0.45}
  plots: [stand_up]
  criteria:
    # Each height held over the last 0.5 s before the next request (the 0.2 m/s ramps take 0.7
    # and 1.75 s), every sample within 1.5 cm: a single sample touching the target is no hold.
    - name: holds 0.31 m
      precision: true
      why: the lowest height (Table II), from above
      signal: h
      reduce: max
      from_s: 1.5
      to_s: 2.0
      at_most: 0.325
    - name: holds 0.31 m, from below
      precision: true
      why: the legs' stop is 0.31 m; 1.5 cm below it would mean a controller fighting the stop
      signal: h
      reduce: min
      from_s: 1.5
      to_s: 2.0
      at_least: 0.295
    - name: holds 0.66 m
      precision: true
      why: the highest height (Table II), from below
      signal: h
      reduce: min
      from_s: 4.0
      to_s: 4.5
      at_least: 0.645
    - name: holds 0.66 m, from above
      precision: true
      why: and no higher than 1.5 cm above it
      signal: h
      reduce: max
      from_s: 4.0
      to_s: 4.5
      at_most: 0.675
    - name: back at 0.45 m
      precision: true
      why: the last request, held over the last second
      signal: h
      reduce: min
      from_s: 6.0
      at_least: 0.435
    - name: back at 0.45 m, from above
      precision: true
      why: within 1.5 cm from above too
      signal: h
      reduce: max
      from_s: 6.0
      at_most: 0.465
    - name: tilt stays under 10 deg
      why: moving the body up and down shifts the centre of mass vertically only
      signal: theta_deg
      reduce: max_abs
      below: 10
    - name: stays within 0.3 m
      why: the robot should not wander while it changes height
      signal: x
      reduce: max_abs
      below: 0.3
    - name: balancing throughout
      why: a height change is part of balancing
      mode: balancing
      when: throughout
      from_s: 0.5
