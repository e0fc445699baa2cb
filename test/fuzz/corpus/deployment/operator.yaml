# The operator's laptop, in the robot's DDS domain over WiFi: no multicast (unicast discovery to
# the robot's address), best-effort downsampled telemetry (tm/*) only, never the 1 kHz control
# topics. Records what it sees for later inspection (ascento info, Foxglove), and serves the
# operator console and Foxglove on http://127.0.0.1:8765 (ascento bridge, this laptop only; with
# $ASCENTO_BRIDGE_TOKEN set, http://127.0.0.1:8765/?token=$ASCENTO_BRIDGE_TOKEN commands). Clients
# that command the robot (the console, `ascento teleop`) publish operator_command; the supervisor
# on the robot gates it (one source in control).
#   ASCENTO_BRIDGE_TOKEN=$(openssl rand -hex 16) \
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
    - name: bridge
      executable: ascento-bridge
      # Refuses to start without $ASCENTO_BRIDGE_TOKEN: commands need a secret the page presents.
      args: [--allow-commands]
      ready: started
      respawn: {policy: on_failure, max_restarts: 5, backoff_s: 1.0}
