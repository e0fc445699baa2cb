# Every obstacle kind once: a box, a wall, a slope and a step.
world:
  name: obstacles
  ground_friction: 1.0
  obstacles:
    - {type: box, center_m: [2.0, 1.0, 0.1], size_m: [0.4, 0.4, 0.2], yaw_rad: 0.3}
    - {type: wall, position_m: [4.0, 0.0], length_m: 4.0, height_m: 1.0, thickness_m: 0.1}
    - {type: slope, x_m: -3.0, angle_rad: 0.1, length_m: 2.0, width_m: 2.0}
    - {type: step, x_m: 1.5, y_m: -2.0, height_m: 0.05, depth_m: 1.0, width_m: 1.0}
