# The framework demo as a deployment: pong serves, ping measures and ends the deployment.
deployment:
  name: demo
  processes:
    - name: pong
      executable: ascento_pong
      ready: heartbeat
    - name: ping
      executable: ascento_ping
      after: [pong]
      params: {ping.count: "2000"}
      ends_deployment: true
