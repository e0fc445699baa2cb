# The simulator node (sim/node): how it runs. The physics is config/sim.yaml, the robot
# config/robot.yaml, the world a sim/worlds/*.yaml file, the initial states sim/initial_states.yaml.
simulator:
  mode: lockstep             # lockstep (tests, CI) | realtime (people, GUIs) | freerun (benchmarks)
  seed: 1                    # every noise source; same seed + same commands = same trajectory
  initial_state: standing    # a name of sim/initial_states.yaml
  duration_s: 0              # sim time to run; 0 = until stopped
  lockstep:
    # Step 0 starts once these readers have matched (the recorder adds one to each topic it
    # records) and the command writer (the supervisor) has matched.
    expect_readers: {imu: 1, wheel_state: 1, hip_state: 1}
    expect_command_writers: 1
    ready_timeout_s: 60      # wall time to wait for them
    # A step whose actuator_command has not come after this wall time is reported and ends the
    # run with status 3: never hung on, never silently replaced (a loaded 2-core machine stalls
    # for hundreds of milliseconds now and then, so this is generous).
    answer_timeout_s: 10
    # What that step does instead: fail (the run ends with status 3: a lockstep test never
    # replaces a command silently) or drivers_watchdog (a supervisor killed on purpose: the
    # drives act as the drivers' command watchdog makes them, hardware/config/hardware.yaml:
    # the last command held until command_timeout_ms old, then zero wheel torque with the drives
    # enabled and the hips damped; no command is waited for again, and a later one, from a
    # respawned supervisor, is not taken, so the run still repeats).
    missing_command: fail
    drivers_watchdog: {command_timeout_ms: 20, safe_damping_nm_s_rad: 3.0}
    # After the last step the writers stay up this long (wall time) before the process ends, so
    # that a recorder still behind takes every step (scenario runs set it).
    end_linger_s: 0
    # Between the last expected match and step 0 (wall time): a writer sees a match before the
    # reader has matched it back, and a sample sent in between reaches nobody.
    match_settle_s: 0.25
    # At most this many sim seconds per wall second (a lockstep run paced for people, or to show
    # that the pace changes nothing); 0: as fast as the machine allows.
    max_rate_factor: 0
    # Sim times before whose steps the process stops itself (SIGSTOP) until a harness continues
    # it (SIGCONT): a fault injected then lands between two given steps. Empty: never.
    pause_at_s: []
  realtime:
    rate_factor: 1.0         # sim seconds per wall second
