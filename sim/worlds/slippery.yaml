# A polished floor: tyre friction coefficient 0.8 x 0.4 = 0.32.
world:
  name: slippery
  ground_friction: 0.4
