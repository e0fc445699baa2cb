# A room of 8 m x 6 m for the planner (components/planner): walls 1 m high all round, a partition
# with a 1.2 m doorway, and cabinet-sized boxes (0.9 m high, so the level ToF sensors at about
# 0.6 m see them as they see the walls). The robot starts at the origin, facing +x.
#   x from -1 to 7 m, y from -3 to 3 m; the partition at x = 3 m from y = -3 to 0.9 m, leaving a
#   doorway from y = 0.9 to 2.1 m and a 0.9 m gap to the north wall.
world:
  name: room
  ground_friction: 1.0
  obstacles:
    - {type: wall, position_m: [-1.05, 0.0], length_m: 6.2, height_m: 1.0, thickness_m: 0.1}
    - {type: wall, position_m: [7.05, 0.0], length_m: 6.2, height_m: 1.0, thickness_m: 0.1}
    - {type: wall, position_m: [3.0, -3.05], length_m: 8.2, height_m: 1.0, thickness_m: 0.1, yaw_rad: 1.5707963267948966}
    - {type: wall, position_m: [3.0, 3.05], length_m: 8.2, height_m: 1.0, thickness_m: 0.1, yaw_rad: 1.5707963267948966}
    # the partition: from the south wall to y = 0.9 m
    - {type: wall, position_m: [3.0, -1.05], length_m: 3.9, height_m: 1.0, thickness_m: 0.1}
    # a stub of wall hanging from the north wall: the doorway is y 0.9 .. 2.1 m
    - {type: wall, position_m: [3.0, 2.55], length_m: 0.9, height_m: 1.0, thickness_m: 0.1}
    # cabinets
    - {type: box, center_m: [1.5, 0.4, 0.45], size_m: [0.6, 0.6, 0.9]}
    - {type: box, center_m: [1.2, -1.8, 0.45], size_m: [0.8, 0.5, 0.9], yaw_rad: 0.4}
    - {type: box, center_m: [5.0, 1.0, 0.45], size_m: [0.5, 1.2, 0.9]}
    - {type: box, center_m: [5.5, -1.6, 0.45], size_m: [0.7, 0.7, 0.9], yaw_rad: -0.3}
