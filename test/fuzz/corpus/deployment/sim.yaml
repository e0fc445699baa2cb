# The Bullet simulator and every component on one host, one process each, in lockstep.
# The supervisor waits for the jump and recovery proposals of every step (they are deployed).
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
    - name: jump
      executable: ascento_jump
      config: [config/robot.yaml, config/jump.yaml]
    - name: recovery
      executable: ascento_recovery
      config: [config/robot.yaml, config/recovery.yaml]
    - name: supervisor
      executable: ascento_supervisor
      config: [config/robot.yaml, config/controllers.yaml]
      params:
        supervisor.fusion.wait_for_jump: "true"
        supervisor.fusion.wait_for_recovery: "true"
    - name: simulator
      executable: ascento_sim
      after: [estimator, lqr, jump, recovery, supervisor]
      config: [config/robot.yaml, config/sim.yaml, config/simulator.yaml, sim/worlds/flat.yaml,
               sim/initial_states.yaml]
