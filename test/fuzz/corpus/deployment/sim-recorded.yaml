# A short closed-loop run recorded: the simulator, estimator, LQR, supervisor and a scripted
# operator in lockstep, and the recorder as one more process and an expected reader of the
# simulator's sensor topics (step 0 waits for it, so the file holds every step of every topic).
# The reference recording of the replay regression test is made with it
# (test/replay/data/regenerate.sh); anyone can record the same run:
#   cd /tmp/somewhere && /path/to/build/bin/ascento launch /path/to/config/deployments/sim-recorded.yaml
# writes sim-recorded.mcap into the working folder (config paths resolve against the repository).
deployment:
  name: sim-recorded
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
    - name: operator
      executable: ascento_operator_script
      args: [--sim-time]
      params:
        # Enable, then drive forward and turn: the LQR follows non-zero references.
        operator_script.timeline: "[{t: 0.0, enable: true}, {t: 0.3, v: 0.6}, {t: 0.9, omega: 0.8}]"
    # The recorder is ready once every topic it records from the controllers has a matched
    # writer; the simulator starts after it and waits for it on imu, wheel_state and hip_state.
    - name: recorder
      executable: ascento_recorder
      after: [estimator, lqr, supervisor]
      params:
        recorder.output: sim-recorded.mcap
        recorder.include: "imu,wheel_state,hip_state,state_estimate,setpoint,robot_mode,ctrl/lqr"
        recorder.compression: zstd
        recorder.compression_level: "9"   # a small file to commit; the writer thread has time
        recorder.ready_topics: "state_estimate,setpoint,robot_mode,ctrl/lqr"
    - name: simulator
      executable: ascento_sim
      after: [estimator, lqr, supervisor, operator, recorder]
      ends_deployment: true
      config: [config/robot.yaml, config/sim.yaml, config/simulator.yaml, sim/worlds/flat.yaml,
               sim/initial_states.yaml]
      params:
        simulator.duration_s: "1.5"
        simulator.seed: "1"
        # The estimator and the recorder on each sensor topic.
        simulator.lockstep.expect_readers.imu: "2"
        simulator.lockstep.expect_readers.wheel_state: "2"
        simulator.lockstep.expect_readers.hip_state: "2"
