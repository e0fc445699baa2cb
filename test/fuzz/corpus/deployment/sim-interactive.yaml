# The simulated robot for people: the simulator and the whole stack in one container process,
# in lockstep paced to at most real time (simulator.lockstep.max_rate_factor 1: a loaded machine
# slows the simulated world down instead of tripping the stack's real-time bounds), and
# `ascento bridge` serving the operator console and Foxglove on one port.
#   ASCENTO_BRIDGE_TOKEN=$(openssl rand -hex 16) ascento launch config/deployments/sim-interactive.yaml
#   then open http://127.0.0.1:8765/?token=$ASCENTO_BRIDGE_TOKEN (or: bash scripts/interactive_sim.sh)
# The bridge's port is $ASCENTO_BRIDGE_PORT (default 8765), its address $ASCENTO_BRIDGE_BIND
# (default 127.0.0.1: this machine only). Nothing commands the robot until an operator takes over.
deployment:
  name: sim-interactive
  processes:
    - name: simulator
      executable: ascento_container
      nodes: [simulator, estimator, lqr, jump, recovery, supervisor, planner]
      config: [config/robot.yaml, config/controllers.yaml, config/jump.yaml, config/recovery.yaml,
               config/planner.yaml,
               config/sim.yaml, config/simulator.yaml, sim/worlds/flat.yaml,
               sim/initial_states.yaml]
      params:
        supervisor.fusion.wait_for_jump: "true"
        supervisor.fusion.wait_for_recovery: "true"
        simulator.lockstep.max_rate_factor: "1.0"
        # As a robot is switched on: sitting on its stand-up bar; Enable, then Stand up.
        simulator.initial_state: sitting
        # People take their time: the simulator waits for its readers, not the other way round.
        simulator.lockstep.ready_timeout_s: "120"
    - name: bridge
      executable: ascento-bridge
      args: [--allow-commands]
      ready: started
