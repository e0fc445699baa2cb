# The planner's go-to-goal (paper II-C, VI: position control and collision-free path following)
# across an unknown room: through the partition's doorway and round a cabinet.
scenario:
  name: nav_room_goal
  description: >
    The robot stands at the origin of sim/worlds/room.yaml facing +x, the planner's map unknown.
    At 1 s a goal at (6.0, -0.5) with heading 0 is sent: the planner plans through unknown
    space, maps the partition and the cabinets with the ToF rays as it goes (estimator's pose,
    no ground truth), replans through the doorway at y 0.9 to 2.1 m, and holds the goal pose.
    The shortest collision-free route is about 8.3 m (origin -> doorway at (3, 1.5) -> round the
    cabinet at (5, 1) -> goal); at the planner's 1.0 m/s that is 8.3 s, and a first plan straight
    at the partition, a turn back to the doorway and slowing near walls and for the arrival
    (0.6 m/s^2) are allowed 3 x that: arrival within 25 s of the goal. (Measured: the first
    plan goes round the partition's unseen south end, a dead end where the robot brakes, moves
    clear and turns; 11.5 m driven, arrival 22.0 s after the goal.)
  deployment: config/deployments/sim-nav.yaml
  world: room
  initial_state: standing
  seed: 41
  duration_s: 32
  operator:
    timeline:
      - {t: 0.0, enable: true}
      # The operator hands the robot over: the goal's planner takes control (one source in
      # control at a time; an operator's take-over would pause the goal).
      - {t: 0.9, control: release}
      - {t: 1.0, goal: {id: 1, waypoints: [{x: 6.0, y: -0.5}], heading: 0.0}}
  plots: [navigation]
  criteria:
    - name: arrives within 0.10 m
      why: the issue's arrival bound, on ground truth (the planner holds 0.05 m on its estimate)
      signal: goal_distance
      reduce: final
      below: 0.10
    - name: heading within 0.1 rad (5.7 deg)
      why: the issue's bound on the final heading, on ground truth
      signal: goal_heading_error_deg
      reduce: final
      below: 5.73
    - name: arrives within 25 s of the goal
      why: 3 x the 8.3 s the shortest route takes at the planner's 1.0 m/s (see description)
      signal: goal_distance
      reduce: settle_time
      threshold: 0.10
      from_s: 1.0
      below: 25
    - name: never touches an obstacle
      why: no part of the robot (body, legs, wheels) in contact with a wall or cabinet
      signal: obstacle_contact
      reduce: max
      below: 0.5
    - name: tilt stays under 15 deg
      why: the follower's accelerations (0.6 m/s^2) need little lean
      signal: theta_deg
      reduce: max_abs
      below: 15
    - name: balancing throughout
      why: the planner drives the balancing robot through the supervisor
      mode: balancing
      when: throughout
      from_s: 0.5
