# The same as sim-balance.yaml with the estimator, the LQR and the supervisor composed into one
# container process (intra-process delivery: the faster lockstep for long closed-loop runs).
deployment:
  name: sim-balance-composed
  qos_variant: reliable
  processes:
    - name: stack
      executable: ascento_container
      nodes: [estimator, lqr, supervisor]
      config: [config/robot.yaml, config/controllers.yaml]
    - name: simulator
      executable: ascento_sim
      after: [stack]
      config: [config/robot.yaml, config/sim.yaml, config/simulator.yaml, sim/worlds/flat.yaml,
               sim/initial_states.yaml]
