# The same fast turn as turn_lean without the lean: the upright robot lifts its inner wheel.
scenario:
  name: turn_upright
  description: >
    A failure mode, shown on purpose: turn_lean's run (limits lifted, 3.5 m/s at 0.55 m, a left
    turn at 1.5 rad/s: 5.25 m/s^2 asked) with lqr.lean.mode off. The quasi-static lift
    threshold of the upright robot at 0.55 m is 4.09 m/s^2 (components/model/README.md "Lean"),
    and the outer leg gives under the shifted load (the hips hold position with the drive's
    stiffness), rolling the body outward, so the inner (left) wheel lifts during the yaw ramp,
    at about 4 m/s^2. The scenario passes when it does. What follows is not asserted: on this
    stack the lifted wheel spins free, the velocity estimate loses it within about 0.15 s, the
    LQR brakes at full torque and the robot falls (supervisor SAFE_STOP).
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
    lqr.lean.mode: "off"
  criteria:
    - name: both wheels on the ground before the turn
      why: driving straight at 3.5 m/s lifts nothing
      signal: wheels_on_ground
      reduce: min
      from_s: 0.2
      to_s: 4.5
      at_least: 2
    - name: at speed when the turn starts
      why: the same 3.5 m/s as turn_lean, within 3 %
      signal: v
      reduce: min
      from_s: 4.0
      to_s: 4.5
      above: 3.4
    - name: the inner wheel lifts in the turn
      why: "v omega passes the upright robot's 4.09 m/s^2 lift threshold during the yaw ramp"
      signal: wheels_on_ground
      reduce: min
      from_s: 4.5
      to_s: 8.0
      at_most: 1
    - name: the body rolls outward first
      why: "the outer leg gives under the load: right side down, roll > 0 in a left turn"
      signal: roll_deg
      reduce: max
      from_s: 4.5
      to_s: 6.0
      above: 3
    - name: level while leaning is off
      why: lqr.lean.mode off keeps both legs at the mean height until the wheel lifts
      signal: roll_deg
      reduce: max_abs
      from_s: 0.2
      to_s: 4.5
      below: 1
