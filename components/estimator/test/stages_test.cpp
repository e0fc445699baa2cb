// The estimator's stages on their own (stages.hpp), each against what it must do physically or
// by contract: the time gate's verdicts, the attitude filter's tilt from a static accelerometer
// and from a known gyro rate, the pitch rate from the wheels, the wheels' ground speed, the
// velocity filter's slip gate, odometry of a straight drive and of a turn, the legs' height and
// lever arm, contact on free fall with hysteresis.
#include <gtest/gtest.h>

#include <cmath>

#include "ascento/estimator/stages.hpp"
#include "synthetic.hpp"

namespace ascento::estimator {
namespace {

using testing::kDeg;
constexpr std::int64_t kMs = 1'000'000;

// ---- time gate ----

class TimeGateTest : public ::testing::Test {
 protected:
  EstimatorParams p;  // period 1 ms, max gap 0.5 s, initializing 0.2 s, dropout hold 50 ms
  TimeGate gate{p};
  const std::int64_t t0 = 5'000 * kMs;

  TimeGate::Step next(std::int64_t stamp) { return gate.admit(stamp, true, false, false); }
};

TEST_F(TimeGateTest, StartsOnTheFirstGoodSampleWithOnePeriod) {
  EXPECT_EQ(gate.admit(t0, true, true, false).verdict, TimeGate::Verdict::kIgnore)
      << "a step without its IMU sample before the start: nothing to start from";
  EXPECT_EQ(gate.admit(t0, false, false, false).verdict, TimeGate::Verdict::kReject)
      << "a malformed first sample";
  EXPECT_FALSE(gate.started());
  const auto s = next(t0);
  EXPECT_EQ(s.verdict, TimeGate::Verdict::kStart);
  EXPECT_DOUBLE_EQ(s.dt_s, p.period_s);
  EXPECT_TRUE(gate.started());
  const auto s2 = next(t0 + 3 * kMs);
  EXPECT_EQ(s2.verdict, TimeGate::Verdict::kNext);
  EXPECT_DOUBLE_EQ(s2.dt_s, 0.003);
  // INITIALIZING lasts initializing_s from the start.
  EXPECT_TRUE(gate.initializing(t0 + 199 * kMs));
  EXPECT_FALSE(gate.initializing(t0 + 200 * kMs));
}

TEST_F(TimeGateTest, RefusesAStampGoingBackwardsOrRepeated) {
  next(t0);
  next(t0 + kMs);
  EXPECT_EQ(next(t0 + kMs).verdict, TimeGate::Verdict::kReject) << "repeated";
  EXPECT_EQ(next(t0).verdict, TimeGate::Verdict::kReject) << "backwards";
  // The stream goes on from the last accepted stamp.
  const auto s = next(t0 + 2 * kMs);
  EXPECT_EQ(s.verdict, TimeGate::Verdict::kNext);
  EXPECT_DOUBLE_EQ(s.dt_s, 0.001);
}

TEST_F(TimeGateTest, RefusesATooLargeGapUnlessTheStreamResumesFromIt) {
  next(t0);
  const std::int64_t far = t0 + 2'000 * kMs;  // 2 s ahead, max_gap_s 0.5
  EXPECT_EQ(next(far).verdict, TimeGate::Verdict::kReject) << "one corrupt stamp";
  // Back on the old time line: accepted, the corrupt stamp forgotten.
  EXPECT_EQ(next(t0 + kMs).verdict, TimeGate::Verdict::kNext);
  EXPECT_EQ(next(far).verdict, TimeGate::Verdict::kReject);
  // The next sample continues from the far one: the stream really resumed there.
  const auto s = next(far + kMs);
  EXPECT_EQ(s.verdict, TimeGate::Verdict::kRestart);
  EXPECT_DOUBLE_EQ(s.dt_s, p.period_s);
  EXPECT_TRUE(gate.imu_gap(far + kMs)) << "a restart is a dropout";
  EXPECT_TRUE(gate.initializing(far + kMs)) << "and starts INITIALIZING again";
  EXPECT_EQ(next(far + 2 * kMs).verdict, TimeGate::Verdict::kNext);
}

TEST_F(TimeGateTest, AGapStartsTheDropoutWindow) {
  next(t0);
  next(t0 + kMs);
  EXPECT_FALSE(gate.imu_gap(t0 + kMs));
  next(t0 + 3 * kMs);  // 2 periods: beyond 1.5
  EXPECT_TRUE(gate.imu_gap(t0 + 3 * kMs));
  EXPECT_TRUE(gate.imu_gap(t0 + 52 * kMs));
  EXPECT_FALSE(gate.imu_gap(t0 + 53 * kMs)) << "dropout_hold_s after the gap";
  // The IMU's own missed-sample bit and a step without its IMU sample count as gaps too.
  TimeGate missed(p);
  missed.admit(t0, true, false, false);
  missed.admit(t0 + kMs, true, false, false);
  EXPECT_FALSE(missed.imu_gap(t0 + kMs));
  missed.admit(t0 + 2 * kMs, true, false, true);
  EXPECT_TRUE(missed.imu_gap(t0 + 2 * kMs));
  TimeGate missing(p);
  missing.admit(t0, true, false, false);
  missing.admit(t0 + kMs, false, true, false);
  EXPECT_TRUE(missing.imu_gap(t0 + kMs));
}

// ---- attitude ----

class AttitudeTest : public ::testing::Test {
 protected:
  testing::Config c = testing::load_config();
  double g = c.robot.gravity_m_s2;
  double dt = c.estimator.period_s;
  AttitudeFilter att{c.estimator, g, c.robot.wheel_radius_m};

  // A static accelerometer at (theta, roll), fed with zero rates for `seconds`.
  void hold_still(const Vector3& f, double seconds) {
    const ImuClip none;
    for (int i = 0; i < static_cast<int>(seconds / dt); ++i) {
      att.predict(Vector3::Zero(), dt);
      att.measure_tilt(f, Vector3::Zero(), none, true, dt);
    }
  }
};

TEST_F(AttitudeTest, ConvergesToAStaticTiltFromTheAccelerometer) {
  const double theta = 0.3, roll = -0.1;
  const Vector3 f = g * testing::up_in_body(theta, roll);
  // Started with a specific force far from g (falling): upright, uncertain.
  att.initialize(Vector3(0, 0, 0.2 * g));
  EXPECT_NEAR(att.angles(Vector3::Zero()).theta_rad, 0.0, 1e-12);
  hold_still(f, 2.0);
  const auto a = att.angles(Vector3::Zero());
  EXPECT_NEAR(a.theta_rad, theta, 0.1 * kDeg);
  EXPECT_NEAR(a.roll_rad, roll, 0.1 * kDeg);
  EXPECT_LT(std::sqrt(att.theta_variance()), 1 * kDeg) << "and knows it";
  EXPECT_NEAR(att.u().norm(), 1.0, 1e-12);
}

TEST_F(AttitudeTest, StartsFromTheFirstSpecificForce) {
  att.initialize(g * testing::up_in_body(-0.5, 0.0));
  EXPECT_NEAR(att.angles(Vector3::Zero()).theta_rad, -0.5, 1e-12);
}

TEST_F(AttitudeTest, IntegratesAKnownGyroRate) {
  att.initialize(Vector3(0, 0, g));
  // 0.5 rad/s about +y (leaning forward) for 1 s, no accelerometer: 0.5 rad.
  for (int i = 0; i < 1000; ++i) att.predict(Vector3(0, 0.5, 0), dt);
  const auto a = att.angles(Vector3(0, 0.5, 0));
  EXPECT_NEAR(a.theta_rad, 0.5, 1e-9);
  EXPECT_NEAR(a.theta_dot_rad_s, 0.5, 1e-12);
  EXPECT_NEAR(a.roll_rad, 0.0, 1e-12);
  // Yawing upright is the world yaw rate; theta stays.
  AttitudeFilter yaw(c.estimator, g, c.robot.wheel_radius_m);
  yaw.initialize(Vector3(0, 0, g));
  for (int i = 0; i < 1000; ++i) yaw.predict(Vector3(0, 0, 1.0), dt);
  EXPECT_NEAR(yaw.angles(Vector3(0, 0, 1.0)).omega_rad_s, 1.0, 1e-12);
  EXPECT_NEAR(yaw.angles(Vector3(0, 0, 1.0)).theta_rad, 0.0, 1e-12);
  // Without measurements the tilt uncertainty only grows.
  EXPECT_GT(att.theta_variance(), 0.01 * 0.01);
}

TEST_F(AttitudeTest, LearnsAPitchGyroBiasAtStandstill) {
  att.initialize(Vector3(0, 0, g));
  const ImuClip none;
  const Vector3 bias(0, 0.01, 0);  // rad/s, read while still and upright
  for (int i = 0; i < 20000; ++i) {
    att.predict(bias, dt);
    att.measure_tilt(Vector3(0, 0, g), Vector3::Zero(), none, true, dt);
  }
  EXPECT_NEAR(att.bias().y(), 0.01, 0.001);
  EXPECT_NEAR(att.angles(bias).theta_rad, 0.0, 0.05 * kDeg);
}

TEST_F(AttitudeTest, AcceleratingIsNotTakenForTiltWhenTheAccelerationIsKnown) {
  att.initialize(Vector3(0, 0, g));
  const ImuClip none;
  // Upright, accelerating forward at 2 m/s^2: f = g u + a. Known, the tilt stays 0.
  const Vector3 a(2.0, 0, 0);
  for (int i = 0; i < 2000; ++i) {
    att.predict(Vector3::Zero(), dt);
    att.measure_tilt(Vector3(0, 0, g) + a, a, none, true, dt);
  }
  EXPECT_NEAR(att.angles(Vector3::Zero()).theta_rad, 0.0, 0.05 * kDeg);
  // Unknown (taken as zero), the same specific force reads as leaning back by atan(a / g).
  AttitudeFilter blind(c.estimator, g, c.robot.wheel_radius_m);
  blind.initialize(Vector3(0, 0, g));
  for (int i = 0; i < 2000; ++i) {
    blind.predict(Vector3::Zero(), dt);
    blind.measure_tilt(Vector3(0, 0, g) + a, Vector3::Zero(), none, true, dt);
  }
  EXPECT_LT(blind.angles(Vector3::Zero()).theta_rad, -0.5 * std::atan(2.0 / g));
}

TEST_F(AttitudeTest, NoTiltFromTheAccelerometerWhileTheLegsMoveFast) {
  // A compensation 0.35 m/s^2 short (what a jump's extension leaves, about 2 deg of tilt) for
  // 0.3 s: with the legs slow it is taken for tilt, with them fast the gyro carries the tilt.
  const ImuClip none;
  const Vector3 missed(-0.35, 0, 0);
  auto run = [&](bool legs_fast) {
    AttitudeFilter f(c.estimator, g, c.robot.wheel_radius_m);
    f.initialize(Vector3(0, 0, g));
    for (int i = 0; i < 1000; ++i) {  // settled upright first
      f.predict(Vector3::Zero(), dt);
      f.measure_tilt(Vector3(0, 0, g), Vector3::Zero(), none, true, dt);
    }
    for (int i = 0; i < 300; ++i) {
      f.predict(Vector3::Zero(), dt);
      f.measure_tilt(Vector3(0, 0, g) + missed, Vector3::Zero(), none, true, dt, legs_fast);
    }
    return f.angles(Vector3::Zero()).theta_rad;
  };
  EXPECT_GT(std::abs(run(false)), 0.5 * kDeg);
  EXPECT_NEAR(run(true), 0.0, 1e-9);
}

TEST_F(AttitudeTest, ClippedAxesFromTheValueAndTheStatusBit) {
  const double range = 1.745, margin = 0.005;
  using A = std::array<bool, 3>;
  EXPECT_EQ(clipped_axes(Vector3(0.1, 1.745, -0.2), false, range, margin), (A{false, true, false}))
      << "at full scale without the bit";
  EXPECT_EQ(clipped_axes(Vector3(0.1, 1.742, -0.2), false, range, margin), (A{}));
  EXPECT_EQ(clipped_axes(Vector3(0.1, 1.742, -0.2), true, range, margin), (A{false, true, false}))
      << "within the margin with the bit";
  EXPECT_EQ(clipped_axes(Vector3(0.1, -0.3, 1.2), true, range, margin), (A{false, false, true}))
      << "the bit with no axis near full scale: the largest";
}

TEST_F(AttitudeTest, PitchRateFromTheWheelsWhileTheGyroClips) {
  // Upright, the IMU H above the axle, rolling without slip at a pitch rate q beyond full scale:
  // the IMU moves at w = r (wheel + q) + H q.
  att.initialize(Vector3(0, 0, g));
  const double r = c.robot.wheel_radius_m, H = 0.5, q = 3.0;
  LeverArm arm;
  arm.d = Vector3(0, 0, H);
  data::WheelState wh;
  wh.velocity_rad_s = {2.0, 2.0};
  const double w = r * (2.0 + q) + H * q;
  Vector3 gyro(0, 1.745, 0);  // clipped
  const double var =
      att.substitute_pitch_rate(gyro, Vector3(0, 0, g), wh, {0.0, 0.0}, arm, w, 1e-4, dt);
  EXPECT_NEAR(gyro.y(), q, 1e-9);
  EXPECT_GT(var, 0);
  // A velocity below what the clip says: the rate is at least the clip, in its direction.
  Vector3 low(0, 1.745, 0);
  att.substitute_pitch_rate(low, Vector3(0, 0, g), wh, {0.0, 0.0}, arm, r * 2.0, 1e-4, dt);
  EXPECT_DOUBLE_EQ(low.y(), 1.745);
  Vector3 neg(0, -1.745, 0);
  att.substitute_pitch_rate(neg, Vector3(0, 0, g), wh, {0.0, 0.0}, arm, r * (2.0 - q) - H * q, 1e-4,
                            dt);
  EXPECT_NEAR(neg.y(), -q, 1e-9);
  // Lying on the side there is no forward velocity to take it from.
  AttitudeFilter side(c.estimator, g, r);
  side.initialize(Vector3(0, g, 0));
  Vector3 held(0, 1.745, 0);
  EXPECT_EQ(side.substitute_pitch_rate(held, Vector3(0, g, 0), wh, {0.0, 0.0}, arm, w, 1e-4, dt),
            0.0);
  EXPECT_EQ(held.y(), 1.745);
}

TEST(Heading, LeverArmVelocityOfAPitchingBody) {
  // Upright, the IMU 0.5 m above the axle, pitching forward at 2 rad/s: it moves forward at
  // 1 m/s; legs extending at 0.1 m/s move it up.
  LeverArm arm;
  arm.d = Vector3(0, 0, 0.5);
  arm.d_dot = Vector3(0, 0, 0.1);
  const Heading hd = heading(Vector3::UnitZ(), Vector3(0, 2.0, 0), arm);
  ASSERT_TRUE(hd.defined);
  EXPECT_NEAR(hd.e_f.x(), 1.0, 1e-12);
  EXPECT_NEAR(hd.lever_h, 1.0, 1e-12);
  EXPECT_NEAR(hd.lever_v, 0.1, 1e-12);
  EXPECT_FALSE(heading(Vector3::UnitY(), Vector3::Zero(), arm).defined) << "on the side";
}

// ---- velocity ----

TEST(WheelSpeeds, GroundSpeedIsRadiusTimesAbsoluteWheelSpin) {
  const double r = 0.1, track = 0.4;
  const auto s =
      wheel_speeds(data::WheelState{.velocity_rad_s = {4.0, 6.0}}, 0.5, {0.0, 0.0}, r, track);
  EXPECT_NEAR(s.v_m_s, r * (5.0 + 0.5), 1e-12);
  EXPECT_NEAR(s.omega_rad_s, r * (6.0 - 4.0) / track, 1e-12);
  // Pitching in place: the wheels turn back relative to the body by the pitch rate, the robot
  // does not move.
  const auto still =
      wheel_speeds(data::WheelState{.velocity_rad_s = {-1.5, -1.5}}, 1.5, {0.0, 0.0}, r, track);
  EXPECT_NEAR(still.v_m_s, 0.0, 1e-12);
  EXPECT_NEAR(still.omega_rad_s, 0.0, 1e-12);
  // The legs extending: the shanks (which carry the wheel motors) turn relative to the body and
  // the encoders read the wheels turning back against them; the robot does not move.
  const auto extending =
      wheel_speeds(data::WheelState{.velocity_rad_s = {-3.0, -2.5}}, 0.0, {3.0, 2.5}, r, track);
  EXPECT_NEAR(extending.v_m_s, 0.0, 1e-12);
  EXPECT_NEAR(extending.omega_rad_s, 0.0, 1e-12);
  // Driving while they extend: the shanks' rate is added to each wheel's.
  const auto both =
      wheel_speeds(data::WheelState{.velocity_rad_s = {7.0, 7.0}}, 0.0, {3.0, 1.0}, r, track);
  EXPECT_NEAR(both.v_m_s, r * 9.0, 1e-12);
  EXPECT_NEAR(both.omega_rad_s, r * (8.0 - 10.0) / track, 1e-12);
}

class VelocityTest : public ::testing::Test {
 protected:
  EstimatorParams p;
  VelocityFilter vel{p, 0.1};
  double dt = 0.001;
};

TEST_F(VelocityTest, IntegratesTheAccelerationAndFollowsTheWheels) {
  for (int i = 0; i < 1000; ++i) vel.predict(1.0, false, dt);
  EXPECT_NEAR(vel.w(), 1.0, 1e-9) << "1 m/s^2 for 1 s";
  const double var = vel.var_w();
  EXPECT_GT(var, 1.0) << "no measurement: the variance grows";
  // Wheels that agree within the gate are used: the variance drops, w moves to them.
  EXPECT_EQ(vel.correct(1.05, 0, 0, dt), VelocityFilter::Wheels::kUsed);
  EXPECT_LT(vel.var_w(), 0.01);
  EXPECT_NEAR(vel.w(), 1.05, 0.001);
  EXPECT_FALSE(vel.slipping());
}

TEST_F(VelocityTest, SlipIsKeptOutThenReanchoredAfterItsMaximumDuration) {
  for (int i = 0; i < 200; ++i) {
    vel.predict(0, false, dt);
    vel.correct(0, 0, 0, dt);
  }
  const double w0 = vel.w();
  // The wheels suddenly say 1 m/s: far beyond gate_sigma sigma and gate_min_m_s.
  int n = 0;
  while (vel.correct(1.0, 0, 0, dt) == VelocityFilter::Wheels::kSlip && vel.slipping()) {
    EXPECT_EQ(vel.w(), w0) << "slipping wheels are not used";
    ++n;
  }
  EXPECT_NEAR(n * dt, p.slip.max_duration_s, 2 * dt);
  EXPECT_EQ(vel.w(), 1.0) << "a disagreement that long re-anchors to the wheels";
  // Wheels and gyro turning at different rates is slip too, whatever the speed says.
  EXPECT_EQ(vel.correct(1.0, p.slip.yaw_gate_rad_s + 0.1, 0, dt), VelocityFilter::Wheels::kSlip);
}

TEST_F(VelocityTest, KnownAccelerationIsTheDerivativeOfTheKinematicVelocity) {
  LeverArm arm;
  const Heading hd = heading(Vector3::UnitZ(), Vector3::Zero(), arm);
  EXPECT_FALSE(
      vel.known_acceleration(0.0, 0, true, Vector3::UnitZ(), Vector3::Zero(), hd, dt).known)
      << "one sample: no derivative yet";
  const auto k = vel.known_acceleration(0.002, 0, true, Vector3::UnitZ(), Vector3::Zero(), hd, dt);
  ASSERT_TRUE(k.known);
  EXPECT_NEAR(k.a.x(), 2.0, 1e-9);
  EXPECT_NEAR(k.a.z(), 0.0, 1e-12);
  EXPECT_FALSE(
      vel.known_acceleration(0.004, 0, false, Vector3::UnitZ(), Vector3::Zero(), hd, dt).known)
      << "no usable wheels";
}

// ---- odometry ----

TEST(Odometry, StraightDrive) {
  Odometry odo;
  for (int i = 0; i < 2000; ++i) odo.update(1.0, 0.0, 1e-4, 0.0, 0.001);
  EXPECT_NEAR(odo.x_m(), 2.0, 1e-9);
  EXPECT_NEAR(odo.y_m(), 0.0, 1e-12);
  EXPECT_NEAR(odo.s_m(), 2.0, 1e-9);
  EXPECT_NEAR(odo.gamma_rad(), 0.0, 1e-12);
  // Speed noise alone widens x only: 2000 steps of (dt sigma_v)^2.
  EXPECT_NEAR(odo.P()(0, 0), 2000 * 1e-6 * 1e-4, 1e-12);
  EXPECT_NEAR(odo.P()(1, 1), 0.0, 1e-15);
}

TEST(Odometry, HalfCircleTurn) {
  Odometry odo;
  // 1 m/s at 0.5 rad/s: a circle of radius 2 m to the left; half of it ends 4 m to the left.
  const double dt = 0.001, T = M_PI / 0.5;
  const int n = static_cast<int>(std::round(T / dt));
  for (int i = 0; i < n; ++i) odo.update(1.0, 0.5, 0, 1e-4, dt);
  EXPECT_NEAR(odo.x_m(), 0.0, 1e-3);
  EXPECT_NEAR(odo.y_m(), 4.0, 1e-3);
  EXPECT_NEAR(std::abs(odo.gamma_rad()), M_PI, 1e-3);
  EXPECT_NEAR(odo.s_m(), n * dt, 1e-9);
  // Heading noise spreads the position too.
  EXPECT_GT(odo.P()(0, 0), 0);
  EXPECT_GT(odo.P()(1, 1), 0);
  // The heading stays in [-pi, pi].
  for (int i = 0; i < n; ++i) odo.update(1.0, 0.5, 0, 0, dt);
  EXPECT_LE(std::abs(odo.gamma_rad()), M_PI);
  EXPECT_NEAR(odo.gamma_rad(), 0.0, 1e-3);
}

// ---- legs and contact ----

class LegsTest : public ::testing::Test {
 protected:
  testing::Config c = testing::load_config();
  Legs legs{c.robot, c.estimator};

  data::HipState at(double q_left, double q_right) const {
    data::HipState hip;
    hip.position_rad = {q_left, q_right};
    return hip;
  }
};

TEST_F(LegsTest, HeightTiltAndLoadFromTheHips) {
  const auto& k = legs.kinematics();
  const double q = 0.5 * (k.hip_angle_min() + k.hip_angle_max());
  // Each leg holding half the standing load (the hip torque excludes the knee spring).
  const double standing =
      (c.robot.total_mass_kg - 2 * c.robot.wheel_mass_kg) * c.robot.gravity_m_s2;
  data::HipState hip = at(q, q);
  for (auto& tau : hip.torque_nm) {
    tau = k.hip_torque_for_vertical_force(q, 0.5 * standing) - k.spring_hip_torque(q);
  }
  ASSERT_TRUE(legs.accepts(hip));
  ASSERT_TRUE(legs.update(&hip, 0.001));
  EXPECT_NEAR(legs.h_m(), k.height(q), 1e-12);
  EXPECT_NEAR(legs.beta_rad(), 0.0, 1e-12);
  EXPECT_NEAR(legs.load_ratio(), 1.0, 1e-6);
  EXPECT_LT(legs.var_h(), 1e-4);

  // The left leg longer: beta > 0, h the mean.
  const double ql = q + 0.1;
  const data::HipState tilted = at(ql, q);
  ASSERT_TRUE(legs.update(&tilted, 0.001));
  EXPECT_NEAR(legs.h_m(), 0.5 * (k.height(ql) + k.height(q)), 1e-12);
  EXPECT_NEAR(legs.beta_rad(), std::atan2(k.height(ql) - k.height(q), c.robot.track_width_m),
              1e-12);
  EXPECT_GT(legs.beta_rad(), 0);
}

TEST_F(LegsTest, WithoutASampleTheHeightIsHeldAndItsVarianceGrows) {
  const double q = legs.kinematics().hip_angle_max() - 0.1;
  const data::HipState hip = at(q, q);
  legs.update(&hip, 0.001);
  const double h = legs.h_m(), var = legs.var_h();
  EXPECT_FALSE(legs.update(nullptr, 1.0));
  EXPECT_EQ(legs.h_m(), h);
  EXPECT_NEAR(legs.var_h(), var + 0.01, 1e-12) << "0.01 m^2/s";
  EXPECT_EQ(legs.hip_rate_mean(), 0.0) << "taken as still";
  for (int i = 0; i < 200; ++i) legs.update(nullptr, 1.0);
  EXPECT_EQ(legs.var_h(), 1.0) << "bounded";
}

TEST_F(LegsTest, ShankRatesFollowTheLinkage) {
  // The shank's direction (knee to axle) in the body's sagittal plane, as an angle about +y:
  // its rate against the body is what the wheel encoders turn with.
  const auto& k = legs.kinematics();
  const auto shank_angle = [&](double q) {
    const auto p = k.pose(q);
    const Eigen::Vector2d d = p.wheel_w - p.knee_b;  // (x, z)
    return std::atan2(-d.y(), d.x());
  };
  for (double q : {k.hip_angle_min() + 0.05, 0.5 * (k.hip_angle_min() + k.hip_angle_max()),
                   k.hip_angle_max() - 0.05}) {
    data::HipState hip = at(q, q + 0.02);
    hip.velocity_rad_s = {8.0, -3.0};  // a jump's extension on the left, the right folding
    ASSERT_TRUE(legs.update(&hip, 0.001));
    const double dq = 1e-5;
    for (int i = 0; i < 2; ++i) {
      const double qi = hip.position_rad[static_cast<std::size_t>(i)];
      const double slope = (shank_angle(qi + dq) - shank_angle(qi - dq)) / (2 * dq);
      EXPECT_NEAR(legs.shank_rates()[static_cast<std::size_t>(i)],
                  hip.velocity_rad_s[static_cast<std::size_t>(i)] * slope, 1e-4)
          << "q " << qi;
    }
  }
  EXPECT_FALSE(legs.update(nullptr, 0.001));
  EXPECT_EQ(legs.shank_rates()[0], 0.0) << "legs unknown: taken as still";
}

TEST_F(LegsTest, RefusesNonFiniteAndOutOfRangeAngles) {
  const auto& k = legs.kinematics();
  const double m = c.estimator.limits.hip_margin_rad;
  EXPECT_TRUE(legs.accepts(at(k.hip_angle_min() - 0.9 * m, k.hip_angle_max() + 0.9 * m)));
  EXPECT_FALSE(legs.accepts(at(k.hip_angle_min() - 1.1 * m, k.hip_angle_min())));
  EXPECT_FALSE(legs.accepts(at(k.hip_angle_max(), k.hip_angle_max() + 1.1 * m)));
  auto hip = at(k.hip_angle_min(), k.hip_angle_min());
  hip.torque_nm[1] = std::nan("");
  EXPECT_FALSE(legs.accepts(hip));
}

TEST_F(LegsTest, LeverArmIsTheImuAboveTheAxle) {
  const double q = legs.kinematics().hip_angle_min() + 0.2;
  const data::HipState hip = at(q, q);
  legs.update(&hip, 0.001);
  // The axle lies h below the hip axis, less the wheel radius above the floor.
  const auto arm = legs.lever_arm({0.02, 0.0, 0.08});
  EXPECT_NEAR(arm.d.z(), 0.08 + legs.h_m() - c.robot.wheel_radius_m, 1e-9);
  EXPECT_EQ(arm.d_dot, Vector3::Zero()) << "legs still";
  data::HipState moving = hip;
  moving.velocity_rad_s = {1.0, 1.0};
  legs.update(&moving, 0.001);
  // Extending the legs (dh/dq > 0) lowers the axle: the IMU rises relative to it.
  EXPECT_GT(legs.lever_arm({0.02, 0.0, 0.08}).d_dot.z(), 0);
}

class ContactTest : public ::testing::Test {
 protected:
  ContactParams p;
  double g = 9.81, dt = 0.001;
  ContactDetector contact{p, g};

  // Steps with the legs' load and the specific force until the flag changes (at most `max`).
  int until_change(bool legs_ok, double load, double accel, int max = 1000) {
    const bool before = contact.contact();
    for (int i = 1; i <= max; ++i) {
      contact.update(legs_ok, load, accel, dt);
      if (contact.contact() != before) return i;
    }
    return -1;
  }
};

TEST_F(ContactTest, LeavesOnFreeFallAndReentersWithHysteresis) {
  EXPECT_TRUE(contact.contact()) << "starts standing";
  EXPECT_EQ(until_change(true, 1.0, g, 100), -1) << "standing stays";
  // Free fall: no load, no specific force. Left within a few tau_s, on_ground at once.
  contact.update(true, 0.0, 0.0, dt);
  EXPECT_FALSE(contact.on_ground()) << "this sample says flight";
  const int left = until_change(true, 0.0, 0.0);
  ASSERT_GT(left, 0);
  EXPECT_LT(left * dt, 3 * p.tau_s);
  // Evidence between leave and enter (0.4 .. 0.6): no change either way.
  EXPECT_EQ(until_change(true, 0.5 * (p.load_low + p.load_high),
                         0.5 * (p.freefall_low + p.freefall_high) * g),
            -1);
  EXPECT_FALSE(contact.contact());
  // Landing: loaded legs and g.
  const int back = until_change(true, 1.0, g);
  ASSERT_GT(back, 0);
  EXPECT_LT(back * dt, 3 * p.tau_s);
  EXPECT_TRUE(contact.on_ground());
  EXPECT_EQ(until_change(true, 0.5 * (p.load_low + p.load_high),
                         0.5 * (p.freefall_low + p.freefall_high) * g),
            -1);
  EXPECT_TRUE(contact.contact());
}

TEST_F(ContactTest, WithoutTheLegsTheAccelerometerDecidesAlone) {
  // Unloaded legs (a robot lying on the floor) but gravity measured: the legs' evidence is not
  // used when the hips are unknown.
  EXPECT_EQ(until_change(false, 0.0, g, 200), -1);
  EXPECT_GT(until_change(false, 0.0, 0.0), 0);
}

}  // namespace
}  // namespace ascento::estimator
