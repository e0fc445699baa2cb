# The planner (components/planner/README.md): map, mapping, costmap, follower, safety stop,
# progress and recovery. SI units; poses in the estimator's odometry frame, or in a loaded map's.
planner:
  rate_hz: 20                      # follower updates per second (of estimate stamps)
  map:
    file: ""                       # a saved map (nav2 map_server YAML + PGM); "": start unknown
    initial_pose: [0.0, 0.0, 0.0]  # the robot's start on that map (x, y, yaw)
    size_m: [16.0, 16.0]           # the unknown map, centred on the start
    resolution_m: 0.05
    publish_hz: 2                  # changed tiles of 32 x 32 cells on `map`
    sweep_tiles: 4                 # and 4 more in turn: a late reader has a 10 x 10 tile map in 12 s
    save_file: ""
  mapping:
    enabled: true
    max_range_m: 2.0               # TeraRanger Multiflex class (config/sim.yaml sim.tof)
    min_range_m: 0.05
    floor_margin_m: 0.05           # a return within 5 cm of the floor is the floor (the estimate's
                                   # tilt and leg height place the ray to about 2 cm at 2 m)
    ceiling_m: 1.0                 # the robot is 0.9 m tall at full height
    # The ToF mount: config/sim.yaml's sim.tof.sensors on the simulated robot (a test keeps the
    # two equal); the robot's own on hardware. Sensors 0 and 1 serve the jump trigger too.
    sensors:
      - {position_body_m: [0.12, 0.15, -0.07], direction_body: [0.940, 0.0, -0.342]}
      - {position_body_m: [0.12, -0.15, -0.07], direction_body: [0.940, 0.0, -0.342]}
      - {position_body_m: [0.11, 0.0, 0.05], direction_body: [1.0, 0.0, 0.0]}
      - {position_body_m: [0.10, 0.10, 0.05], direction_body: [0.819, 0.574, 0.0]}
      - {position_body_m: [0.10, -0.10, 0.05], direction_body: [0.819, -0.574, 0.0]}
      - {position_body_m: [0.05, 0.16, 0.05], direction_body: [0.259, 0.966, 0.0]}
      - {position_body_m: [0.05, -0.16, 0.05], direction_body: [0.259, -0.966, 0.0]}
      - {position_body_m: [-0.31, 0.0, 0.05], direction_body: [-1.0, 0.0, 0.0]}
  costmap:
    # The circle the robot sweeps turning on the spot: the corners of safety.footprint_m,
    # sqrt(0.35^2 + 0.25^2) = 0.43 m, and a map cell's half diagonal: 0.45 m. On every path the
    # planner gives the robot can turn on the spot (it does not where it strays closer: it
    # moves clear first).
    inscribed_radius_m: 0.45
    inflation_radius_m: 0.8
    cost_scaling: 4.0
    allow_unknown: true            # unknown space is planned through (and mapped on the way)
    keep_out: []                   # [{min_m: [x, y], max_m: [x, y]}, ...]
  follower:
    max_speed_m_s: 1.0             # indoors; at most the supervisor's 2.2 m/s
    max_yaw_rate_rad_s: 1.0        # under the supervisor's 1.1 rad/s
    accel_m_s2: 0.6                # well under the supervisor's 1.5 m/s^2: the LQR leans into it
    decel_m_s2: 0.6
    yaw_accel_rad_s2: 2.0
    lookahead_time_s: 1.0
    lookahead_min_m: 0.35
    lookahead_max_m: 1.0
    min_turn_radius_m: 0.8
    min_speed_m_s: 0.1
    # A route through space no ray has cleared was planned blind: enter it no faster than this,
    # so a wall found there still leaves room to stop (stopping_distance(0.6) + stop_margin_m
    # = 0.65 m; the level sensors at +-35 deg see a wall across the way 1.6 m ahead).
    unknown_speed_m_s: 0.6
    response_time_s: 0.3           # the LQR's lag behind a velocity reference (the arrival)
    rotate_to_heading_rad: 0.9
    heading_gain: 1.5
    cost_slowdown: 0.5
    goal_tolerance_m: 0.05
    heading_tolerance_rad: 0.04
    hold_gain: 0.8
    hold_max_speed_m_s: 0.2
  safety:
    # Braking of the balancing robot: it leans back before it decelerates, and the supervisor
    # ramps the reference at 1.5 m/s^2. Measured in the closed loop (test/scenarios/
    # braking_distance.yaml, whose bound is stopping_distance(1.0 m/s) from these two):
    # 0.845 m from 1.0 m/s, 2.70 m from 2.19 m/s; the model gives 0.883 and 2.82 m (and 1.85 m
    # from 1.64 m/s, the cap with nothing seen in the sensors' 2 m).
    brake_decel_m_s2: 1.5
    brake_delay_s: 0.55
    # The footprint swept along the follower's arc must stop this far short of an obstacle of
    # the map or a range reading.
    stop_margin_m: 0.2
    # The footprint swept along the follower's arc (half-length, half-width): the bumpers at
    # +-0.30 m and 5 cm more for the body's sway ahead of or behind the axle as the robot leans
    # to speed up or brake; the wheels' outer faces at +-0.215 m (config/sim.yaml geometry) and
    # half a map cell (an obstacle is where its cells' centres are, to 2.5 cm).
    footprint_m: [0.35, 0.25]
  progress:
    replan_period_s: 1.0
    timeout_s: 6.0
    distance_m: 0.25               # moved this far within timeout_s: progress (nav2: 0.5 m, 10 s)
    backup_m: 0.3
    backup_speed_m_s: 0.15
    max_recoveries: 3
    frontier_min_cells: 6
    frontier_max_cost: 128         # targets 0.62 m or more from obstacles (the sensors see 2 m)
    cost_weight: 3.0               # A* keeps paths off walls: 1 m at cost 252 weighs 4 m
