# The Ascento robot's physical parameters, SI units. Read by ascento::model::load_robot_params
# (components/model). Frames: body frame B, x forward, y left, z up, origin at the hip axis centre.
# Sources: [P] the paper (Klemm et al., ICRA 2019); [A] an assumption, with its reasoning.
# A change here changes every controller and the simulator: justify it physically in the commit.
robot:
  gravity_m_s2: 9.81
  total_mass_kg: 10.4                  # [P] Table II; the parts below must add up (1 %)

  body:
    # [A] Housing, NUC (~0.5 kg), 4 x 3S 5000 mAh + 1 x 4S 2200 mAh LiPo (~1.85 kg), two ANYdrive
    # hip actuators (~1.1 kg each, on the hip axis), IMU, CAN adapters, frame: the remainder of
    # 10.4 kg after the legs and wheels.
    mass_kg: 7.88
    # [A] CoM slightly behind and above the hip axis. x is chosen so that the whole robot's CoM
    # (legs included, which sit forward of the hip) lies on the wheel's vertical line x = 0, as
    # the paper's leg design requires (II-A).
    com_m: [-0.019, 0.0, 0.02]
    # [A] Uniform box 0.25 (x) by 0.32 (y) by 0.18 (z) m of 7.88 kg, rounded up slightly for the
    # hip actuators at the sides: Ixx = m (y^2 + z^2) / 12 etc.
    inertia_kg_m2: [0.090, 0.063, 0.110]

  leg:
    # [A] Topology-optimised PA12 bars (paper II-A); modelled as slender rods between the joints.
    thigh_mass_kg: 0.12                # 0.28 m bar with two bearings
    shank_mass_kg: 0.28                # 0.48 m bar incl. knee torsion spring and wheel mount
    coupler_mass_kg: 0.06              # 0.23 m bar
    # Six design parameters of the linkage (paper II-A: optimised for least squared error to a
    # vertical line through the CoM). Found by `ascento_linkage_design --branch -1` (defaults:
    # h 0.31-0.66 m, wheel radius 0.1 m, line x = 0, coupler pivot within the body, dh/dq between
    # 0.12 and 0.35 m/rad): rms deviation 1.4 mm, max 4.6 mm over the height range.
    linkage:
      thigh_length_m: 0.2842           # hip axis A to knee B
      shank_length_m: 0.3939           # knee B to wheel axle W
      shank_extension_m: 0.0837        # knee B to coupler joint C (beyond the knee)
      coupler_length_m: 0.2275         # body pivot D to C
      coupler_pivot_x_m: 0.1172        # D in the body frame
      coupler_pivot_z_m: 0.0603
      branch: -1                       # assembly mode of the closed chain
    # [A] Mechanical hip range (leg-model angle, increasing extends the leg): slightly beyond
    # the working height range so the stops are not hit in normal use.
    hip_angle_min_rad: -0.30
    hip_angle_max_rad: 0.87
    height_min_m: 0.31                 # [P] height 31 to 66 cm (taken as hip axis above ground)
    height_max_m: 0.66                 # [P]
    knee_spring:
      # [A] Sized to carry most of the weight while standing (paper II-A: springs counteract the
      # weight and add jump energy): at h = 0.48 m the spring supplies ~12 of the ~14 Nm per hip;
      # it stores ~13 J per leg from 0.31 m to full extension.
      stiffness_nm_rad: 7.0
      preload_nm: 4.0                  # knee torque at full extension

  wheel:
    # [A] EC90 frameless hub motor (stator and rotor ~0.45 kg) with rim and rubber tyre (~0.35 kg).
    mass_kg: 0.80
    radius_m: 0.10                     # [A] 0.2 m diameter wheels
    # [A] Tyre and rim 0.35 kg at ~0.085 m (0.0025) plus rotor 0.2 kg at ~0.04 m (0.0003).
    spin_inertia_kg_m2: 0.0028
    tilt_inertia_kg_m2: 0.0016         # [A] whole assembly about a diameter
    friction_coefficient: 0.8          # [A] rubber on a dry indoor floor (0.6-1.0)
    rolling_resistance_m: 0.002        # [A] soft rubber tyre on a hard floor
  track_width_m: 0.40                  # [A] wheel contact points; body 0.32 m wide + wheels

  wheel_motor:
    # Maxon EC90 frameless, direct drive, EPOS4 torque mode.
    peak_torque_nm: 3.5                # [P] II-B
    # [A] Winding for torque at 12S LiPo (44 V): full torque up to 35 rad/s, no-load 70 rad/s
    # (7 m/s at the rim; the paper's 8 km/h = 22 rad/s is well inside).
    corner_speed_rad_s: 35.0
    max_speed_rad_s: 70.0
    viscous_damping_nm_s_rad: 0.005    # [A] bearing and iron losses of a frameless EC motor
  hip_motor:
    # ANYdrive series-elastic actuator, position and torque control.
    peak_torque_nm: 40.0               # [P] II-B
    # [A] Joint speed about 12 rad/s (ANYdrive data, architecture notes): full torque up to 8 rad/s,
    # falling linearly to zero at 12 rad/s (back-EMF at the supply voltage).
    corner_speed_rad_s: 8.0
    max_speed_rad_s: 12.0
    viscous_damping_nm_s_rad: 0.1      # [A] gearbox and series-elastic joint friction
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
