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
    # The footprint's circumscribed radius: bumpers to x +-0.30 m, wheels to y +-0.20 m
    # (config/sim.yaml geometry): sqrt(0.30^2 + 0.20^2) = 0.36 m.
    inscribed_radius_m: 0.36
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
    response_time_s: 0.3           # the LQR's lag behind a velocity reference (the arrival)
    rotate_to_heading_rad: 0.9
    heading_gain: 1.5
    cost_slowdown: 0.5
    goal_tolerance_m: 0.05
    heading_tolerance_rad: 0.04
    hold_gain: 0.8
    hold_max_speed_m_s: 0.2
  safety:
    # Braking of the balancing robot: it must lean back before it decelerates. brake_delay_s and
    # brake_decel_m_s2 give 2.2 m/s -> 1.87 m (over the 1.5 m that braking from 8 km/h takes),
    # so with the sensors' 2 m the speed cap from what they see is about 2.0 m/s.
    brake_decel_m_s2: 2.0
    brake_delay_s: 0.3
    stop_margin_m: 0.2
    front_offset_m: 0.3            # readings ahead within inscribed_radius_m of
                                   # the heading line are in the way
  progress:
    replan_period_s: 1.0
    timeout_s: 6.0
    distance_m: 0.25               # moved this far within timeout_s: progress (nav2: 0.5 m, 10 s)
    backup_m: 0.3
    backup_speed_m_s: 0.15
    max_recoveries: 3
    frontier_min_cells: 6
    frontier_max_cost: 128         # targets 0.53 m or more from obstacles (the sensors see 2 m)
    cost_weight: 3.0               # A* keeps paths off walls: 1 m at cost 252 weighs 4 m
