# The balancing stack alone against the Bullet simulator, one process each, in lockstep: the
# estimator, the LQR and the supervisor, without the jump and recovery controllers (sim.yaml has
# them). The base of the closed-loop tests of the estimator and the supervisor
# (test/closed_loop), which add the run's settings and a scripted operator to it.
deployment:
  name: sim-balance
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
