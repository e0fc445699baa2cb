# The robot: the four hardware drivers and the control stack on the onboard NUC, one process
# each, real-time scheduled.
#   ascento launch config/deployments/robot.yaml --host nuc
#   ascento launch config/deployments/robot.yaml --systemd-units /etc/systemd/system
# CPU plan (4 cores): 0-1 for the OS, DDS discovery, logging and the operator link; 2 for the
# bus and sensor loops; 3 for the event-driven chain imu -> estimator -> lqr -> supervisor.
# SCHED_FIFO priorities: the bus loops highest (a late SYNC shifts both wheels' torque), then
# the IMU (it starts each control step), then the chain; the ToF stream is not time-critical.
# Every driver is safe without the rest: no actuator_command for 20 ms means zero wheel torque
# and damped hips, so the drivers start first and the stack may start, fail or restart after.
deployment:
  name: robot
  qos_variant: rt                  # Deadline and Liveliness on the control topics
  shutdown: {sigint_timeout_s: 5, sigterm_timeout_s: 3}
  processes:
    - name: wheel_driver
      executable: ascento_wheel_driver
      config: [hardware/config/hardware.yaml]
      host: nuc
      ready_timeout_s: 10
      respawn: {policy: on_failure, max_restarts: 3, backoff_s: 1.0}
      realtime: {priority: 90, cpus: [2], mlockall: true}
    - name: hip_driver
      executable: ascento_hip_driver
      config: [hardware/config/hardware.yaml]
      host: nuc
      ready_timeout_s: 10
      respawn: {policy: on_failure, max_restarts: 3, backoff_s: 1.0}
      realtime: {priority: 90, cpus: [2], mlockall: true}
    - name: imu_driver
      executable: ascento_imu_driver
      config: [hardware/config/hardware.yaml]
      host: nuc
      ready_timeout_s: 10
      respawn: {policy: on_failure, max_restarts: 5, backoff_s: 0.5}
      realtime: {priority: 85, cpus: [2], mlockall: true}
    - name: tof_driver
      executable: ascento_tof_driver
      config: [hardware/config/hardware.yaml]
      host: nuc
      ready_timeout_s: 10
      respawn: {policy: on_failure, max_restarts: 5, backoff_s: 1.0}
      fatal: false                 # balancing does not need it; the jump controller checks its age
      realtime: {priority: 40, cpus: [0, 1], mlockall: true}
    - name: estimator
      executable: ascento_estimator
      config: [config/robot.yaml, config/controllers.yaml]
      after: [imu_driver, wheel_driver, hip_driver]
      host: nuc
      respawn: {policy: on_failure, max_restarts: 3, backoff_s: 0.5}
      realtime: {priority: 80, cpus: [3], mlockall: true}
    - name: lqr
      executable: ascento_lqr
      config: [config/robot.yaml, config/controllers.yaml]
      after: [estimator]
      host: nuc
      respawn: {policy: on_failure, max_restarts: 3, backoff_s: 0.5}
      realtime: {priority: 80, cpus: [3], mlockall: true}
    - name: supervisor
      executable: ascento_supervisor
      config: [config/robot.yaml, config/controllers.yaml]
      after: [lqr]
      host: nuc
      respawn: {policy: on_failure, max_restarts: 3, backoff_s: 0.5}
      realtime: {priority: 80, cpus: [3], mlockall: true}
