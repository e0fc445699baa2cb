# Added weight (paper V-A): 2 kg put on top of the body while balancing.
scenario:
  name: payload
  description: >
    A ${payload_kg} kg mass is fixed on the top of the body (0.11 m above the hip axis) at t = 1 s
    and stays: a fifth more mass, higher up than the body's centre of mass. The robot has to
    find its new equilibrium tilt and keep balancing at rest.
  deployment: composed
  world: flat
  initial_state: standing
  seed: 13
  duration_s: 5
  variables: {payload_kg: 2.0}
  operator:
    timeline:
      - {t: 0.0, enable: true}
  disturbances:
    - {kind: payload, start_s: 1.0, magnitude: ${payload_kg}, point_body_m: [0.0, 0.0, 0.11]}
  plots: [stick_hit]
  criteria:
    - name: tilt stays under 15 deg
      why: a payload on the body's axis barely moves the equilibrium; the transient stays small
      signal: theta_deg
      reduce: max_abs
      from_s: 1.0
      below: 15
    - name: at rest again
      why: the added mass must not make the robot roll away; |v| under 0.05 m/s within 3 s
      signal: v
      reduce: settle_time
      threshold: 0.05
      from_s: 1.0
      below: 3.0
    - name: balancing throughout
      why: carrying weight is normal operation
      mode: balancing
      when: throughout
      from_s: 0.5
    - name: body never touches
      why: the legs carry the extra 20 N through their springs and hip motors
      signal: body_contact
      reduce: max
      below: 0.5
  envelope:
    variable: payload_kg
    low: 0.5
    high: 40.0   # 12 kg was still carried; at 40 kg the robot falls
    passes: low
    resolution: 0.5
    figure: the largest payload on top of the body the robot carries while balancing [kg]
