# The operator's laptop, in the robot's DDS domain over WiFi: no multicast (unicast discovery to
# the robot's address), best-effort downsampled telemetry (tm/*) only, never the 1 kHz control
# topics. Records what it sees for later inspection (ascento info, Foxglove). Clients that command
# the robot (a GUI, a teleop device) publish operator_command; the supervisor on the robot gates it.
#   ascento launch config/deployments/operator.yaml -p deployment.discovery.peers=[ROBOT_IP,LAPTOP_IP]
deployment:
  name: operator
  discovery: {mode: initial_peers, peers: [127.0.0.1]}
  processes:
    - name: telemetry_recorder
      executable: ascento-record
      args: [-o, log/operator/telemetry.mcap, -t, "tm/*,robot_mode,maneuver_status,heartbeat,setpoint",
             --telemetry]
      ready: started
      respawn: {policy: on_failure, max_restarts: 5, backoff_s: 1.0}
