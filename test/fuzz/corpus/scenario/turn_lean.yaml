# A fast turn beyond the upright robot's wheel-lift threshold, leaning into it (lean mode auto).
scenario:
  name: turn_lean
  description: >
    With the supervisor's speed and yaw-rate limits lifted (the paper's 8 km/h at 1.1 rad/s is
    2.4 m/s^2, below the upright robot's lift threshold at every height), the operator drives at
    3.5 m/s at 0.55 m and turns left at 1.5 rad/s: 5.25 m/s^2 asked, 28 % above the quasi-static
    lift threshold of the upright robot there (4.09 m/s^2, components/model/README.md "Lean") and
    well below the leaning robot's (8.96 m/s^2 at the 0.4 rad cap) and the tyres' grip (7.85).
    The LQR's auto lean rolls the body into the turn by -atan(v omega / g), capped at 0.4 rad
    (lqr.lean), and both wheels stay on the ground. turn_upright is the same run without the
    lean. 1.5 rad/s stays under the IMU gyro's 100 deg/s (1.745 rad/s) full scale; the yaw
    reference ramps at 1.5 rad/s^2 (the supervisor's default 3 rad/s^2 asks for the lean faster
    than the legs can roll the body without unloading the inner wheel, components/lqr/README.md).
  deployment: composed
  world: flat
  initial_state: standing
  seed: 53
  duration_s: 10
  operator:
    initial_h_m: 0.55
    timeline:
      - {t: 0.0, enable: true}
      - {t: 0.5, v: 3.5}
      - {t: 4.5, omega: 1.5}
      - {t: 8.0, omega: 0.0}
      - {t: 8.5, v: 0.0}
  stack_params:
    supervisor.setpoint.v_max_m_s: "3.5"
    supervisor.setpoint.omega_max_rad_s: "1.5"
    supervisor.setpoint.yaw_accel_max_rad_s2: "1.5"
    lqr.lean.mode: auto
  criteria:
    - name: both wheels on the ground throughout
      why: the lean puts the resultant of gravity and the centripetal force between the wheels
      signal: wheels_on_ground
      reduce: min
      from_s: 0.2
      at_least: 2
    - name: turns at 1.4 rad/s or more
      why: within 7 % of the 1.5 rad/s asked once the yaw ramp is over
      signal: omega
      reduce: min
      from_s: 6.0
      to_s: 8.0
      above: 1.4
    - name: at 3.1 m/s or more in the turn
      why: "with 1.4 rad/s at least 4.34 m/s^2, above the upright robot's 4.09 m/s^2 lift threshold"
      signal: v
      reduce: min
      from_s: 4.5
      to_s: 8.0
      above: 3.1
    - name: leans into the turn by 18 deg or more
      why: "the auto lean asks for atan(5.25 / 9.81) = 28 deg, capped at 0.4 rad (22.9 deg); left turn, left side down"
      signal: roll_deg
      reduce: max
      from_s: 6.0
      to_s: 8.0
      below: -18
    - name: roll within the safety limit
      why: supervisor.safety.roll_limit_rad 0.5 rad (28.6 deg) would stop the robot
      signal: roll_deg
      reduce: max_abs
      below: 28
    - name: balancing throughout
      why: the turn and the lean are balancing with references
      mode: balancing
      when: throughout
      from_s: 0.5
    - name: body never touches
      why: only the wheels may touch the floor
      signal: body_contact
      reduce: max
      below: 0.5
