# The same as sim.yaml with the components composed into one container process: intra-process
# delivery, the faster lockstep for CI scenarios.
deployment:
  name: sim-composed
  qos_variant: reliable
  processes:
    - name: stack
      executable: ascento_container
      nodes: [estimator, lqr, jump, recovery, supervisor]
      config: [config/robot.yaml, config/controllers.yaml, config/jump.yaml, config/recovery.yaml]
      params:
        supervisor.fusion.wait_for_jump: "true"
        supervisor.fusion.wait_for_recovery: "true"
    - name: simulator
      executable: ascento_sim
      after: [stack]
      config: [config/robot.yaml, config/sim.yaml, config/simulator.yaml, sim/worlds/flat.yaml,
               sim/initial_states.yaml]
