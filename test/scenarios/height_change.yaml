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
    - name: reaches 0.31 m
      why: the lowest height within 1.5 cm, 0.8 s after the 0.7 s ramp
      signal: h
      reduce: min
      from_s: 0.5
      to_s: 2.0
      at_most: 0.325
    - name: reaches 0.66 m
      why: the highest height within 1.5 cm, 0.7 s after the 1.75 s ramp
      signal: h
      reduce: max
      from_s: 2.0
      to_s: 4.5
      at_least: 0.645
    - name: back at 0.45 m
      why: the final height within 1.5 cm
      signal: h
      reduce: final
      at_least: 0.435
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
