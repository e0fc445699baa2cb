# The paper's jump experiment (V-B): a 0.10 m step with 0.9 m run-up and landing room.
world:
  name: step_10cm
  ground_friction: 1.0
  obstacles:
    - {type: step, x_m: 1.5, height_m: 0.10, depth_m: 3.0, width_m: 4.0}
