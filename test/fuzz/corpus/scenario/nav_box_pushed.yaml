# A box pushed into the robot's way mid-run: the planner sees it, replans round it, arrives.
scenario:
  name: nav_box_pushed
  description: >
    nav_room_goal's run (unknown room, goal at (6.0, -0.5) through the doorway), with a 0.4 m
    box that appears at 16 s at (4.4, -0.4), on the route the robot takes without it, while the
    robot is in the doorway about 2.5 m before it (beyond what its sensors see, and more than the
    1.08 m it needs to stop from 1.0 m/s). The ToF rays map it, the path it blocks is replanned
    round it, and the robot arrives without touching it. The detour adds about 1.2 m to
    nav_room_goal's 8.3 m route; nav_room_goal's 3 x allowance at 1.0 m/s gives 28 s
    (measured: 13.8 m driven, dead end included, arrival 27.2 s after the goal).
  deployment: config/deployments/sim-nav.yaml
  world: room
  initial_state: standing
  seed: 41
  duration_s: 40
  operator:
    timeline:
      - {t: 0.0, enable: true}
      - {t: 0.9, control: release}
      - {t: 1.0, goal: {id: 1, waypoints: [{x: 6.0, y: -0.5}], heading: 0.0}}
  disturbances:
    - {kind: obstacle, start_s: 16.0, center_m: [4.4, -0.4, 0.45], size_m: [0.4, 0.4, 0.9]}
  plots: [navigation]
  criteria:
    - name: replans when the box appears
      why: the box blocks the path it had (navigation_status.replans grows after 16 s)
      signal: nav_replans
      reduce: delta
      from_s: 16.0
      above: 0.5
    - name: arrives within 0.10 m
      why: the issue's arrival bound, on ground truth
      signal: goal_distance
      reduce: final
      below: 0.10
    - name: arrives within 28 s of the goal
      why: 3 x the 9.5 m of route and detour at the planner's 1.0 m/s (see description)
      signal: goal_distance
      reduce: settle_time
      threshold: 0.10
      from_s: 1.0
      below: 28
    - name: never touches an obstacle
      why: no part of the robot on a wall, a cabinet or the box
      signal: obstacle_contact
      reduce: max
      below: 0.5
    - name: balancing throughout
      why: the planner drives the balancing robot through the supervisor
      mode: balancing
      when: throughout
      from_s: 0.5
