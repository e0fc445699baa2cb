# The fall-recovery controller (components/recovery/README.md). SI units; heights are the leg
# height h (robot.yaml); tilts are |theta| from upright.
recovery:
  period_s: 0.001
  hip_kp_nm_rad: 200             # impedance of the hip targets (holds the crouch against the knee spring)
  hip_kd_nm_s_rad: 4
  crouch_height_m: 0.31          # legs in while the wheels act
  roll_limit_rad: 0.6            # tipping sideways aborts
  retract:                       # from laying: legs in first
    duration_s: 0.5
    timeout_s: 2.0
    tolerance_rad: 0.08
    wheel_damping_nm_s_rad: 2.0  # wheels damped while the legs move: the robot does not roll away
  controlled_extraction:         # from laying: extending tilts the robot onto its wheels
    height_m: 0.66               # fully out: the centre of mass passes the rear plate's edge
    duration_s: 0.6              # out in this time, then in again (retract.duration_s); at 1.5 s
                                 # to 0.60 m the robot stays on its back (measured)
    timeout_s: 3.0
    sitting_tilt_rad: 1.1        # below this, legs in again, the robot sits
  apply_torque:                  # from sitting (backward) or planking (forward)
    wheel_torque_nm: 3.5         # per wheel: the motors' peak, to break away
    coast_tilt_rad: 0.2          # no torque below this: the body coasts up
    energy_margin: 1.15          # torque until the body's energy reaches this x the climb left: the
                                 # pendulum model leaves out the wheels' and legs' drag (at 1.0 a
                                 # planking stand-up stopped rising at 11.1 deg, short of the
                                 # 11.5 deg hand-over, and fell forward)
    max_rise_rate_rad_s: 1.5     # the body rises no faster (the IMU's gyro saturates at 1.75 rad/s)
    rate_gain_nm_s_rad: 10.0     # torque taken off per rad/s above that rate (per wheel)
    handover_tilt_rad: 0.2       # the LQR takes over below this
    timeout_s: 4.0
    max_speed_m_s: 1.5           # faster while the body is not rising: skidding (aborted)
  sit_down:
    wheel_torque_nm: 0.6         # small torque that picks the direction
    direction: back              # back: sitting, front: planking
    timeout_s: 5.0
    rest_rate_rad_s: 0.2         # resting and slower than this: done
    max_fall_rate_rad_s: 1.2     # falling faster, the wheels brake it (apply_torque.rate_gain_nm_s_rad);
                                 # below the gyro's 1.75 rad/s range, or the estimate never shows it
