# A short closed-loop run with both maneuvers, recorded: the robot starts sitting, stands up
# (recovery), balances, jumps on the spot (jump) and lands. The simulator, estimator, LQR, jump,
# recovery, supervisor and a scripted operator in lockstep, and the recorder as one more process
# and an expected reader of the simulator's topics (step 0 waits for it, so the file holds every
# step of every topic). The second reference recording of the replay tests
# (test/replay/data/maneuvers_reference.mcap) is made with it (test/replay/data/regenerate.sh
# BUILD maneuvers); anyone can record the same run:
#   cd /tmp/somewhere && /path/to/build/bin/ascento launch /path/to/config/deployments/sim-recorded-maneuvers.yaml
# writes sim-recorded-maneuvers.mcap into the working folder (config paths resolve against the
# repository). The replay reads the parameters from the same files and takes the supervisor's
# overrides below (test/replay/README.md).
deployment:
  name: sim-recorded-maneuvers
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
        # As in sim.yaml: every step waits for the jump and recovery proposals too.
        supervisor.fusion.wait_for_jump: "true"
        supervisor.fusion.wait_for_recovery: "true"
    - name: operator
      executable: ascento_operator_script
      args: [--sim-time]
      params:
        # Enable; stand up once resting is detected (0.576 s); jump on the spot once balancing
        # has settled (the stand-up hands over at 1.46 s). Fixed times, no `on_mode` waits: an
        # operator reacting to robot_mode sees it before or after the next clock tick, as the
        # machine's load decides, and the run would move by a step from one recording to the next.
        operator_script.timeline: >-
          [{t: 0.0, enable: true}, {t: 0.6, request: stand_up}, {t: 1.72, request: jump}]
    # The recorder is ready once every topic it records from the controllers and the operator has
    # a matched writer; the simulator starts after it and waits for it on its own topics. Not
    # recorded: clock (the supervisor's replay takes each step's tick from its sensors' stamps)
    # and heartbeat.
    - name: recorder
      executable: ascento_recorder
      after: [estimator, lqr, jump, recovery, supervisor, operator]
      params:
        recorder.output: sim-recorded-maneuvers.mcap
        recorder.include: "imu,wheel_state,hip_state,tof,state_estimate,setpoint,robot_mode,\
          ctrl/lqr,ctrl/jump,ctrl/recovery,maneuver_status,actuator_command,operator_command,\
          jump_params"
        recorder.compression: zstd
        recorder.compression_level: "19"   # a small file to commit; the writer thread has time
        recorder.chunk_kb: "8192"          # larger chunks compress better
        recorder.ready_topics: "state_estimate,setpoint,robot_mode,ctrl/lqr,ctrl/jump,\
          ctrl/recovery,maneuver_status,actuator_command,operator_command"
    - name: simulator
      executable: ascento_sim
      after: [estimator, lqr, jump, recovery, supervisor, operator, recorder]
      ends_deployment: true
      config: [config/robot.yaml, config/sim.yaml, config/simulator.yaml, sim/worlds/flat.yaml,
               sim/initial_states.yaml]
      params:
        simulator.duration_s: "3.67"
        simulator.seed: "1"
        simulator.initial_state: sitting
        # The estimator and the recorder on each sensor topic, the jump node and the recorder on
        # tof.
        simulator.lockstep.expect_readers.imu: "2"
        simulator.lockstep.expect_readers.wheel_state: "2"
        simulator.lockstep.expect_readers.hip_state: "2"
        simulator.lockstep.expect_readers.tof: "2"
