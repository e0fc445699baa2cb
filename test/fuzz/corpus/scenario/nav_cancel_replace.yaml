# A goal cancelled mid-run and replaced by another (what a nav2 user does from RViz).
scenario:
  name: nav_cancel_replace
  description: >
    In the unknown room, a goal at (6.0, -0.5) is sent at 1 s and cancelled at 4 s while the
    robot drives toward it: the planner brakes as its safety stop does (the reference ramped
    down at 1.5 m/s^2) and holds the pose where the robot comes to rest. At 6 s a new goal at (-0.3, 1.8) with heading pi/2 replaces it; the robot turns, drives
    there and holds it. From where the cancel leaves it (about 2 m out) the new goal is about
    3 m away: at the planner's 1.0 m/s that is 3 s; the turn, the arrival and the final heading
    are allowed 3 x: within 10 s.
  deployment: config/deployments/sim-nav.yaml
  world: room
  initial_state: standing
  seed: 53
  duration_s: 20
  operator:
    timeline:
      - {t: 0.0, enable: true}
      - {t: 0.9, control: release}
      - {t: 1.0, goal: {id: 1, waypoints: [{x: 6.0, y: -0.5}], heading: 0.0}}
      - {t: 4.0, goal: {id: 1, command: cancel}}
      - {t: 6.0, goal: {id: 2, waypoints: [{x: -0.3, y: 1.8}], heading: 1.5708}}
  plots: [navigation]
  criteria:
    - name: stops after the cancel
      why: >
        braking from about 0.9 m/s ends 1.2 s after the cancel (the lean-back, then 1.5 m/s^2;
        braking_distance) and the planner holds the pose there; the LQR settles within 1.5 s
      signal: v
      reduce: max_abs
      from_s: 5.5
      to_s: 6.0
      below: 0.05
    - name: arrives at the new goal within 0.10 m
      why: the issue's arrival bound, on ground truth
      signal: goal_distance
      reduce: final
      below: 0.10
    - name: heading within 0.1 rad (5.7 deg)
      why: the issue's bound on the final heading, on ground truth
      signal: goal_heading_error_deg
      reduce: final
      below: 5.73
    - name: arrives within 10 s of the new goal
      why: 3 x the 3 s the 3 m take at 1.0 m/s (see description)
      signal: goal_distance
      reduce: settle_time
      threshold: 0.10
      from_s: 6.0
      below: 10
    - name: never touches an obstacle
      why: no part of the robot in contact with a wall or cabinet
      signal: obstacle_contact
      reduce: max
      below: 0.5
    - name: balancing throughout
      why: the planner drives the balancing robot through the supervisor
      mode: balancing
      when: throughout
      from_s: 0.5
