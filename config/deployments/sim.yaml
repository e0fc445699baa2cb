# The Bullet simulator and every component on one host, one process each, in lockstep.
# Components join as their issues land (jump, recovery: issue 8).
deployment:
  name: sim
  qos_variant: reliable          # lockstep: every sample is a step of the loop
  processes:
    - name: estimator
      executable: ascento_estimator
      config: [config/robot.yaml, config/controllers.yaml]
    - name: lqr
      executable: ascento_lqr
      config: [config/robot.yaml, config/controllers.yaml]
    - name: supervisor
      executable: ascento_supervisor
      config: [config/robot.yaml, config/controllers.yaml]
    - name: simulator
      executable: ascento_sim
      after: [estimator, lqr, supervisor]
      config: [config/robot.yaml, config/sim.yaml, config/simulator.yaml, sim/worlds/flat.yaml,
               sim/initial_states.yaml]
