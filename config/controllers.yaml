# Controller parameters. One top-level section per component: `lqr:` (components/lqr) here;
# `supervisor:`, `jump:`, `recovery:`, ... are added by their components below it.

lqr:
  period_s: 0.001          # control period (s); the 1 kHz chain (ARCHITECTURE.md, Rates)
  heights: 10              # design heights, equally spaced over robot.leg.height_min..max (paper IV-A)
  # Diagonal weights (paper IV-A: six of them). Bryson-style: 1 / (acceptable deviation)^2.
  weights:
    q_theta: 100.0         # 1/rad^2: 0.1 rad of tilt
    q_theta_dot: 1.0       # s^2/rad^2: 1 rad/s of pitch rate
    q_v: 4.0               # s^2/m^2: 0.5 m/s of velocity error
    q_omega: 4.0           # s^2/rad^2: 0.5 rad/s of yaw rate error
    r_left: 0.33           # 1/Nm^2: ~1.75 Nm, half the wheel motor's 3.5 Nm
    r_right: 0.33
  torque_limit_nm: 3.5     # per wheel; <= robot.wheel_motor.peak_torque_nm (paper II-B)
  height:
    height_rate_m_s: 0.2   # commanded height changes at most this fast
    hip_rate_rad_s: 3.0    # hip targets move at most this fast (ANYdrive limit 12 rad/s)
