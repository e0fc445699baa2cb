# Added weight (paper V-A, which puts 2 kg on the body): 5 kg, off the hip axis, while balancing.
# The paper's 2 kg on the axis moves nothing (0.2 deg, the robot never leaves rest; the found
# limit is 28 kg): half the robot's mass 5 cm ahead of the axis makes the controller find a new
# equilibrium tilt and hold it at rest.
scenario:
  name: payload
  description: >
    A ${payload_kg} kg mass is fixed on the top of the body (0.11 m above the hip axis, 0.05 m
    ahead of it) at t = 1 s and stays: half the robot's mass again, higher up and ahead of the
    body's centre of mass. The robot has to lean back to its new equilibrium tilt and keep
    balancing at rest.
  deployment: composed
  world: flat
  initial_state: standing
  seed: 13
  duration_s: 5
  variables: {payload_kg: 5.0}
  operator:
    timeline:
      - {t: 0.0, enable: true}
  disturbances:
    - {kind: payload, start_s: 1.0, magnitude: ${payload_kg}, point_body_m: [0.05, 0.0, 0.11]}
  plots: [stick_hit]
  criteria:
    - name: tilt stays under 15 deg
      why: the transient of taking the load on stays small (measured 2.8 deg)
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
    - name: leans back to carry it
      why: >
        the load ahead moves the centre of mass forward (1.6 cm at 5 kg): at rest the robot must
        lean back, about 0.5 deg per kg of it (measured -2.5 deg at 5 kg), here at least 0.2 deg
        per kg; upright it would have to keep accelerating forward
      signal: theta_deg
      reduce: final
      below: -${payload_kg*0.2}
    - name: stays within 0.3 m
      why: finding the new equilibrium costs a roll forward (measured 0.14 m), not a drive away
      signal: x
      reduce: max_abs
      below: 0.3
    - name: balancing throughout
      why: carrying weight is normal operation
      mode: balancing
      when: throughout
      from_s: 0.5
    - name: body never touches
      why: the legs carry the extra 49 N through their springs and hip motors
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
