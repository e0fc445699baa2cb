# Envelope only: the speed of a 1.5 rad/s turn at 0.55 m at which the inner wheel lifts, with
# (lean: auto) and without (lean: off) the lean; registered twice (test/scenarios/CMakeLists.txt).
scenario:
  name: turn_lift_${lean}
  description: >
    turn_lean / turn_upright at speed v instead of 3.5 m/s (limits lifted; lqr.lean.mode
    ${lean}): from v the robot turns left at 1.5 rad/s for 2.5 s after the yaw ramp
    (1.5 rad/s^2). It passes while both wheels stay on the ground, the turn is held and the
    robot balances; the boundary times 1.5 rad/s is the lateral acceleration at which the inner
    wheel lifts (or, leaning, whatever gives first). The model's quasi-static figures at 0.55 m:
    4.09 m/s^2 upright (2.73 m/s), 8.96 leaning at the 0.4 rad cap, the tyres slide beyond 7.85.
  deployment: composed
  world: flat
  initial_state: standing
  seed: 53
  duration_s: 10
  variables: {v: 3.5, lean: auto}
  operator:
    initial_h_m: 0.55
    timeline:
      - {t: 0.0, enable: true}
      - {t: 0.5, v: ${v}}
      - {t: 4.5, omega: 1.5}
      - {t: 8.0, omega: 0.0}
      - {t: 8.5, v: 0.0}
  stack_params:
    supervisor.setpoint.v_max_m_s: "${v}"
    supervisor.setpoint.omega_max_rad_s: "1.5"
    supervisor.setpoint.yaw_accel_max_rad_s2: "1.5"
    lqr.lean.mode: "${lean}"
  criteria:
    - name: both wheels on the ground throughout
      why: the boundary searched
      signal: wheels_on_ground
      reduce: min
      from_s: 0.2
      at_least: 2
    - name: turns at 1.4 rad/s or more
      why: the turn is carried out (not given up to keep the wheels down)
      signal: omega
      reduce: min
      from_s: 6.0
      to_s: 8.0
      above: 1.4
    - name: balancing throughout
      why: a safe stop is a failure whatever lifted
      mode: balancing
      when: throughout
      from_s: 0.5
  envelope:
    variable: v
    low: 1.5
    high: 5.0
    passes: low
    resolution: 0.05
    figure: the highest speed of a 1.5 rad/s turn at 0.55 m with both wheels on the ground [m/s]
