# The robot placed on a saved map (nav2's map_server files) away from the map's origin: the
# planner plans on what the map knows from the first instant and the route holds.
scenario:
  name: nav_on_saved_map
  description: >
    The robot stands in the east half of sim/worlds/room.yaml at (6.2, -0.3) facing west
    (initial state room_east). The planner loads the room's saved map (config/maps/room.yaml,
    from nav_explore, origin of the room at the map's (0, 0)) with the robot placed at
    planner.map.initial_pose [6.2, -0.3, pi]: the estimator's odometry starts at zero, so every
    pose the planner uses is that placement composed with the odometry. At 1 s a goal in the
    west half at (0.0, 1.8), heading north, is sent. The known map has the partition and the
    cabinets: the first plan goes round the cabinet at (5, 1) and through the doorway (y 0.9 to
    2.1 m at x = 3), about 6.9 m ((6.2, -0.3) -> (4.4, 0.0) -> (3.0, 1.5) -> (0.0, 1.8)). At
    the planner's 1.0 m/s that is 6.9 s; slowing near walls and for the arrival and the turn to
    the final heading are allowed 2 x that: arrival within 14 s (measured 10.6 s, seed 53). A
    wrong placement fails: with its yaw 0.14 rad (8 deg) off the robot stops 0.94 m from the
    goal (arrival is measured on ground truth in the room's frame) and 2.4 % of the map
    contradicts the world.
  deployment: config/deployments/sim-nav.yaml
  world: room
  initial_state: room_east
  seed: 53
  duration_s: 20
  stack_params:
    planner.map.file: "${source_root}/config/maps/room.yaml"
    planner.map.initial_pose: "[6.2, -0.3, 3.14159265]"
  operator:
    timeline:
      - {t: 0.0, enable: true}
      - {t: 0.9, control: release}
      - {t: 1.0, goal: {id: 1, waypoints: [{x: 0.0, y: 1.8}], heading: 1.5707963}}
  plots: [navigation]
  criteria:
    - name: arrives within 0.10 m
      why: the issue's arrival bound, on ground truth in the room's frame (the map's)
      signal: goal_distance
      reduce: final
      below: 0.10
    - name: heading within 0.1 rad (5.7 deg)
      why: the issue's bound on the final heading, on ground truth
      signal: goal_heading_error_deg
      reduce: final
      below: 5.73
    - name: arrives within 14 s of the goal
      why: 2 x the 6.9 s the route takes at the planner's 1.0 m/s (see description)
      signal: goal_distance
      reduce: settle_time
      threshold: 0.10
      from_s: 1.0
      below: 14
    - name: the map agrees with the world
      why: >
        the readings the planner adds to the loaded map are placed through the placement and the
        odometry: placed right, they fall where the map already has the walls and cabinets
        (known cells contradicting the world, a cell's width of every boundary not counted, as in
        nav_explore): measured 0.04 %; 8 deg off in yaw gives 2.4 %; 0.5 % at most
      signal: map_wrong_pct
      reduce: final
      below: 0.5
    - name: never touches an obstacle
      why: no part of the robot (body, legs, wheels) in contact with a wall or cabinet
      signal: obstacle_contact
      reduce: max
      below: 0.5
    - name: balancing throughout
      why: the planner drives the balancing robot through the supervisor
      mode: balancing
      when: throughout
      from_s: 0.5
