# sim-single.yaml with the planner composed in: the Bullet simulator, every component and the
# planner in one container process, in lockstep (the planner scenarios, test/scenarios/nav_*).
# The planner's operator_command reaches the supervisor on the estimate's call chain, so a run
# repeats exactly. The world is the scenario's (sim/worlds/room.yaml for the planner's).
deployment:
  name: sim-nav
  processes:
    - name: simulator
      executable: ascento_container
      nodes: [simulator, estimator, lqr, jump, recovery, supervisor, planner]
      config: [config/robot.yaml, config/controllers.yaml, config/jump.yaml, config/recovery.yaml,
               config/planner.yaml, config/sim.yaml, config/simulator.yaml, sim/worlds/flat.yaml,
               sim/initial_states.yaml]
      params:
        supervisor.fusion.wait_for_jump: "true"
        supervisor.fusion.wait_for_recovery: "true"
