# The main job: the stack composed against the Bullet simulator in lockstep, driven by a scripted
# operator: balance, drive forward, turn on the spot, drive back, stop.
deployment:
  name: showcase
  qos_variant: reliable
  processes:
    - name: stack
      executable: ascento_container
      nodes: [estimator, lqr, supervisor]
      config: [config/robot.yaml, config/controllers.yaml]
    - name: operator
      executable: ascento_operator_script
      args: [--sim-time]
      config: [config/showcase.yaml]
    - name: simulator
      executable: ascento_sim
      after: [stack, operator]
      ends_deployment: true
      config: [config/robot.yaml, config/sim.yaml, config/simulator.yaml, sim/worlds/flat.yaml,
               sim/initial_states.yaml]
      params: {simulator.duration_s: "14"}
