# The topic manifest: every topic of the stack, written once. Code takes topic names, types, rates
# and QoS profiles from here (embedded in the framework at build time; `--manifest FILE` overrides).
#
#   type:          IDL-qualified type (idl/*.idl). DDS registers it in the ROS 2 form
#                  (ascento::msg::dds_::Imu_), and the DDS topic name is "rt/" + the name, so a
#                  ROS 2 machine on the same domain sees and echoes the topics.
#   rate_hz:       nominal publication rate; 0 = on event.
#   qos:           profile family in config/dds_profiles.xml (<qos>.writer / <qos>.reader).
#   telemetry_hz:  if set, writers also publish every n-th sample on "tm/<name>" with the
#                  best-effort `telemetry` profile, for remote readers on slow links.
manifest:
  dds_prefix: "rt/"
  telemetry_prefix: "tm/"
  topics:
    # sensors: hardware drivers or the simulator
    - {name: imu,              type: ascento::msg::Imu,             rate_hz: 1000, qos: control, telemetry_hz: 50}
    - {name: wheel_state,      type: ascento::msg::WheelState,      rate_hz: 1000, qos: control, telemetry_hz: 50}
    - {name: hip_state,        type: ascento::msg::HipState,        rate_hz: 1000, qos: control, telemetry_hz: 50}
    - {name: tof,              type: ascento::msg::Tof,             rate_hz: 100,  qos: control, telemetry_hz: 20}
    # estimation and control
    - {name: state_estimate,   type: ascento::msg::StateEstimate,   rate_hz: 1000, qos: control, telemetry_hz: 50}
    - {name: ctrl/lqr,         type: ascento::msg::ControlProposal, rate_hz: 1000, qos: control}
    - {name: ctrl/jump,        type: ascento::msg::ControlProposal, rate_hz: 1000, qos: control}
    - {name: ctrl/recovery,    type: ascento::msg::ControlProposal, rate_hz: 1000, qos: control}
    - {name: actuator_command, type: ascento::msg::ActuatorCommand, rate_hz: 1000, qos: control, telemetry_hz: 50}
    - {name: setpoint,         type: ascento::msg::Setpoint,        rate_hz: 1000, qos: control, telemetry_hz: 20}
    # modes and maneuvers
    - {name: robot_mode,       type: ascento::msg::RobotMode,       rate_hz: 10,   qos: state}
    - {name: maneuver_status,  type: ascento::msg::ManeuverStatus,  rate_hz: 0,    qos: event}
    # operators and planner
    - {name: operator_command, type: ascento::msg::OperatorCommand, rate_hz: 50,   qos: command}
    - {name: jump_params,      type: ascento::msg::JumpParams,      rate_hz: 0,    qos: state}
    - {name: goal,             type: ascento::msg::Goal,            rate_hz: 0,    qos: state}
    # the planner
    - {name: path,             type: ascento::msg::Path,            rate_hz: 1,    qos: state}
    - {name: navigation_status, type: ascento::msg::NavigationStatus, rate_hz: 5,  qos: state}
    - {name: map,              type: ascento::msg::MapTile,         rate_hz: 0,    qos: event}
    # system
    - {name: heartbeat,        type: ascento::msg::Heartbeat,       rate_hz: 10,   qos: event}
    - {name: clock,            type: ascento::msg::Clock,           rate_hz: 1000, qos: control}
    # simulator and test harness only
    - {name: ground_truth,     type: ascento::msg::GroundTruth,     rate_hz: 1000, qos: control, telemetry_hz: 50}
    - {name: disturbance,      type: ascento::msg::Disturbance,     rate_hz: 0,    qos: event}
