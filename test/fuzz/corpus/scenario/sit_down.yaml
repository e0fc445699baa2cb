# A controlled sit-down (paper IV-C: "going into these resting positions in a controlled manner").
scenario:
  name: sit_down
  description: >
    Balancing at 0.45 m, the operator requests a sit-down: the recovery controller turns the
    stabiliser off and puts a small wheel torque on to choose the direction of the fall, so the
    robot ends resting instead of toppling at random.
  deployment: composed
  world: flat
  initial_state: standing
  seed: 61
  duration_s: 5
  operator:
    timeline:
      - {t: 0.0, enable: true}
      - {t: 1.0, request: sit_down}
  plots: [stand_up]
  criteria:
    - name: sits down
      why: the supervisor hands the robot to the recovery controller's sit-down
      mode: sitting_down
      when: ever
    - name: resting at the end
      why: a finished sit-down leaves the robot in a resting position, detected by the estimator
      mode: resting
      when: final
    - name: tilt rate under 5 rad/s
      why: >
        controlled means slower than a fall: an unbraked topple from upright reaches about
        8 rad/s when the body hits the floor
      signal: theta_dot
      reduce: max_abs
      below: 5
    - name: sits back as asked
      why: >
        recovery.sit_down.direction is back: the robot ends sitting, about -44 deg; a fall the
        other way ends planking at about +60 deg, upright is 0
      signal: theta_deg
      reduce: final
      below: -20
    - name: no safe stop
      why: a requested sit-down is not a failure
      mode: safe_stop
      when: never
