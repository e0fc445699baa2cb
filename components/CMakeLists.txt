# One folder per component (pure core + thin node), plus the shared framework and robot model.
# The framework and the robot model come first: nodes link the one, controllers, the estimator
# and the simulator the other.
ascento_add_children(FIRST framework model)
