# The Bullet simulator and every component in one container process, in lockstep: the fastest
# closed loop (CI scenarios). A step is one call chain on the simulator's thread: its sensor
# samples reach the estimator, the controllers and the supervisor through Fast DDS's
# intra-process delivery (synchronous, on the writer's thread), and the supervisor's
# actuator_command is back before the simulator's publish returns. Nothing is in flight between
# threads, so nothing can be lost: the control path keeps the default best-effort profiles
# (the reliable variant's acknowledgement traffic cost 0.5 ms a step here, three quarters of the
# step). A remote reader (a recorder or a GUI in another process) gets best-effort samples.
# A scenario run composes its recorder and scripted operator into this process too.
deployment:
  name: sim-single
  processes:
    - name: simulator
      executable: ascento_container
      nodes: [simulator, estimator, lqr, jump, recovery, supervisor]
      config: [config/robot.yaml, config/controllers.yaml, config/jump.yaml, config/recovery.yaml,
               config/sim.yaml, config/simulator.yaml, sim/worlds/flat.yaml,
               sim/initial_states.yaml]
      params:
        supervisor.fusion.wait_for_jump: "true"
        supervisor.fusion.wait_for_recovery: "true"
