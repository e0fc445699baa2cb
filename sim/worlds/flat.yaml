# An empty floor.
world:
  name: flat
  ground_friction: 1.0     # surface factor: tyre mu = robot.yaml friction_coefficient x this
