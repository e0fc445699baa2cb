# How far the balancing robot runs once asked to stop, against the planner's stopping model
# (components/planner, "Stopping distance"; issue: a speed capped so that the stopping distance
# stays inside what the sensors see).
scenario:
  name: braking_distance
  description: >
    The operator asks for 1.0 m/s (the planner's top speed) and, at 4 s, for 0. The planner
    caps its speed so that stopping_distance(v) = v brake_delay_s + v^2 / (2 brake_decel_m_s2)
    and a margin fit in the free travel its sensors and map show; config/planner.yaml safety
    (0.55 s, 1.5 m/s^2) gives 0.883 m from 1.0 m/s. The robot leans back before it brakes (for
    about half a second, gaining a little speed) and the supervisor ramps the reference at 1.5
    m/s^2: measured 0.845 m (from 2.19 m/s, the supervisor's cap: 2.70 m against the model's
    2.82 m). The bound is the model's (a unit test, planner_navigator_test
    BrakingScenario.*, keeps it equal to config/planner.yaml), so a robot that outruns its
    planner's model fails here.
  deployment: composed
  world: flat
  initial_state: standing
  seed: 23
  duration_s: 7
  operator:
    timeline:
      - {t: 0.0, enable: true}
      - {t: 0.5, v: 1.0}
      - {t: 4.0, v: 0.0}
  criteria:
    - name: at 1 m/s when asked to stop
      why: the stop is measured from the planner's top speed
      signal: v
      reduce: min
      from_s: 3.0
      to_s: 4.0
      at_least: 0.97
    - name: stops within the planner's stopping distance
      why: >
        the planner's stopping_distance(1.0 m/s) with config/planner.yaml safety (0.55 s, 1.5
        m/s^2) is 0.883 m; a robot that runs further meets what its speed cap was meant to stop
        it before (with a 0.55 m model, nav_explore met a wall once the trajectory changed)
      signal: x
      reduce: delta
      from_s: 4.0
      below: 0.88
    - name: at rest at the end
      why: the LQR holds the robot where it stopped
      signal: v
      reduce: max_abs
      from_s: 6.0
      below: 0.05
    - name: balancing throughout
      why: braking is a normal manoeuvre
      mode: balancing
      when: throughout
      from_s: 0.5
