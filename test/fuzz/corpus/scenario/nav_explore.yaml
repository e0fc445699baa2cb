# Frontier exploration of the unknown room (paper VI: the planner maps an unknown environment).
scenario:
  name: nav_explore
  description: >
    The robot stands at the origin of sim/worlds/room.yaml, its map unknown. At 1 s the operator
    asks the planner to explore: it drives to the nearest reachable frontier (free cells beside
    unknown ones) again and again, mapping with its ToF rays and the estimator's pose, until no
    reachable frontier is left, and then holds its pose. The room's 42 m^2 of free space seen
    through the sensors' 4 m wide swath takes about 11 m of driving, the doorway there and back
    6 m more: 17 m, at the planner's 1.0 m/s and half that near obstacles and in turns about
    35 s; done within 60 s of simulated time is the bound (measured: 24.2 m driven, done 49.4 s
    after the goal: nearest-frontier exploration goes back for frontiers it passed, and it
    enters unknown space at 0.6 m/s).
  deployment: config/deployments/sim-nav.yaml
  world: room
  initial_state: standing
  seed: 43
  duration_s: 60
  operator:
    timeline:
      - {t: 0.0, enable: true}
      - {t: 0.9, control: release}
      - {t: 1.0, goal: {id: 1, command: explore}}
  plots: [navigation]
  criteria:
    - name: exploration done within 60 s
      why: no reachable frontier left (navigation result SUCCEEDED = 1) by the end (see above)
      signal: nav_result
      reduce: final
      above: 0.5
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
    - name: maps the reachable space
      why: >
        the planner drives to frontiers 0.53 m or more from obstacles and its sensors see 2 m, so
        only slivers behind cabinets and in corners should stay unknown: 90 % of the free space
        the robot's centre can reach must be known free (measured 98.7 %, seed 43)
      signal: map_coverage_pct
      reduce: final
      above: 90
    - name: the map agrees with the world
      why: >
        known cells that contradict the world (a cell's width of every boundary not counted):
        odometry drift and 1 cm range noise over 2 m place a wall within a cell or two; 2 % at
        most (measured 0.04 %)
      signal: map_wrong_pct
      reduce: final
      below: 2
