# Goals the planner must refuse, on a saved map (nav2's map_server files), the robot holding still.
scenario:
  name: nav_refused
  description: >
    The planner loads the room's saved map (config/maps/room.yaml, from nav_explore) with the
    robot placed at its start, takes it as complete (unknown space is not planned through) and
    has a keep-out zone across the doorway. Four goals follow: one at (-0.85, 0), 0.15 m from the
    west wall (the robot's 0.45 m radius would be in it), one outside the map at (20, 0), one in the east half at (6.0, -0.5) that the
    keep-out zone cuts off, and one at (-2.5, 0) behind the west wall, never seen. Each is
    refused on maneuver_status with its reason and nothing is driven: the planner never takes
    control, and the robot keeps balancing where it stands.
  deployment: config/deployments/sim-nav.yaml
  world: room
  initial_state: standing
  seed: 47
  duration_s: 4
  stack_params:
    planner.map.file: "${source_root}/config/maps/room.yaml"
    planner.costmap.allow_unknown: "false"
    planner.costmap.keep_out: "[{min_m: [2.8, 0.8], max_m: [3.2, 2.2]}]"
  operator:
    timeline:
      - {t: 0.0, enable: true}
      - {t: 0.9, control: release}
      - {t: 1.0, goal: {id: 1, waypoints: [{x: -0.85, y: 0.0}]}}
      - {t: 1.5, goal: {id: 2, waypoints: [{x: 20.0, y: 0.0}]}}
      - {t: 2.0, goal: {id: 3, waypoints: [{x: 6.0, y: -0.5}]}}
      - {t: 2.5, goal: {id: 4, waypoints: [{x: -2.5, y: 0.0}]}}
  criteria:
    - name: four goals refused
      why: in an obstacle, outside the map, unreachable, unknown (navigation_status.refused_goals)
      signal: nav_refused
      reduce: final
      above: 3.5
    - name: nothing driven
      why: a refused goal never reaches the follower (NAV_STATE_IDLE = 0 throughout)
      signal: nav_state
      reduce: max
      below: 0.5
    - name: the robot stays where it stands
      why: balancing in place moves the axle by centimetres
      signal: excursion
      reduce: max
      below: 0.05
    - name: balancing throughout
      why: refusals change nothing for the supervisor
      mode: balancing
      when: throughout
      from_s: 0.5
