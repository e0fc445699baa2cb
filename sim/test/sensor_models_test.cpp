// The sensor models alone, on true states set by hand: noise statistics and biases as
// configured, saturation and its status bits, quantisation, the encoder's velocity window, the
// ToF rate and range, the sensor faults, and a random sequence that does not depend on the state.
#include "../src/sensor_models.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "test_support.hpp"

namespace ascento::sim::detail {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.81;
using Faults = DisturbanceQueue::SensorFaults;

// config/sim.yaml with every noise and bias off; tests switch on what they look at.
SimConfig quiet_config() {
  SimConfig c = test::setup("standing").sim;
  c.imu.gyro_noise_std_rad_s = c.imu.gyro_bias_std_rad_s = c.imu.gyro_bias_walk_rad_s_sqrt_s = 0;
  c.imu.accel_noise_std_m_s2 = c.imu.accel_bias_std_m_s2 = c.imu.accel_bias_walk_m_s2_sqrt_s = 0;
  c.wheel_encoder.torque_noise_std_nm = 0;
  c.hip_sensor.velocity_noise_std_rad_s = c.hip_sensor.torque_noise_std_nm = 0;
  c.tof.noise_std_m = 0;
  return c;
}

// A ray caster that hits at a fixed fraction (negative: nothing) and keeps the rays.
class FixedRays final : public RayCaster {
 public:
  explicit FixedRays(double fraction) : fraction_(fraction) {}
  double cast(const Eigen::Vector3d& from, const Eigen::Vector3d& to) const override {
    rays.emplace_back(from, to);
    return fraction_;
  }
  mutable std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> rays;

 private:
  double fraction_;
};

Faults no_faults() {
  Faults f;
  for (auto& b : f.bias_vector) b.setZero();
  return f;
}

// Sample k of a robot at rest (upright, still) at sim time k ms.
TrueState at_rest(std::uint64_t k) {
  TrueState x;
  x.step = k;
  x.seq = static_cast<std::uint32_t>(k);
  x.t_ns = static_cast<std::int64_t>(k) * 1'000'000;
  return x;
}

struct Stats {
  double mean = 0, std = 0;
};
Stats stats(const std::vector<double>& v) {
  Stats s;
  for (double x : v) s.mean += x;
  s.mean /= v.size();
  for (double x : v) s.std += (x - s.mean) * (x - s.mean);
  s.std = std::sqrt(s.std / (v.size() - 1));
  return s;
}

TEST(SensorModels, ImuWhiteNoiseHasTheConfiguredStdAndNoMean) {
  SimConfig c = quiet_config();
  c.imu.gyro_noise_std_rad_s = 0.01;
  c.imu.accel_noise_std_m_s2 = 0.05;
  SensorModels m(c, kG, 3);
  const FixedRays rays(-1);
  std::vector<double> gx, az;
  for (std::uint64_t k = 0; k < 20000; ++k) {
    m.update(at_rest(k), no_faults(), k > 0, rays);
    gx.push_back(m.imu().angular_velocity_rad_s[0]);
    az.push_back(m.imu().linear_acceleration_m_s2[2]);
  }
  const Stats g = stats(gx), a = stats(az);
  EXPECT_NEAR(g.std, 0.01, 0.03 * 0.01);
  EXPECT_NEAR(g.mean, 0, 4 * 0.01 / std::sqrt(20000.0));
  EXPECT_NEAR(a.std, 0.05, 0.03 * 0.05);
  EXPECT_NEAR(a.mean, kG, 4 * 0.05 / std::sqrt(20000.0));  // specific force at rest: +g up
}

TEST(SensorModels, ImuBiasIsDrawnPerSeedAndWalksOnlyIfConfigured) {
  SimConfig c = quiet_config();
  c.imu.gyro_bias_std_rad_s = 0.002;
  const FixedRays rays(-1);
  SensorModels a(c, kG, 1), b(c, kG, 1), other(c, kG, 2);
  EXPECT_EQ(a.gyro_bias(), b.gyro_bias());
  EXPECT_NE(a.gyro_bias(), other.gyro_bias());
  EXPECT_GT(a.gyro_bias().norm(), 0);
  // No noise: every sample is rate + bias; without a walk the bias stays.
  for (std::uint64_t k = 0; k < 100; ++k) a.update(at_rest(k), no_faults(), k > 0, rays);
  for (int i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(a.imu().angular_velocity_rad_s[i], b.gyro_bias()[i]);
  }
  // A walk of sigma per sqrt(s) spreads the bias by sigma sqrt(T) after T seconds.
  c.imu.gyro_bias_std_rad_s = 0;
  c.imu.gyro_bias_walk_rad_s_sqrt_s = 0.001;
  std::vector<double> end;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    SensorModels w(c, kG, seed);
    for (std::uint64_t k = 0; k <= 1000; ++k) w.update(at_rest(k), no_faults(), k > 0, rays);
    end.push_back(w.gyro_bias()[0]);
  }
  EXPECT_NEAR(stats(end).std, 0.001 * std::sqrt(1.0), 0.15 * 0.001);
}

TEST(SensorModels, ImuSaturatesAtItsRangeAndSaysSo) {
  const SimConfig c = quiet_config();
  SensorModels m(c, kG, 1);
  const FixedRays rays(-1);
  TrueState x = at_rest(0);
  m.update(x, no_faults(), false, rays);
  EXPECT_EQ(m.imu().status, data::ImuStatus::kOk);
  x.omega_w = Eigen::Vector3d(0, -2 * c.imu.gyro_range_rad_s, 0);
  m.update(x, no_faults(), false, rays);
  EXPECT_DOUBLE_EQ(m.imu().angular_velocity_rad_s[1], -c.imu.gyro_range_rad_s);
  EXPECT_TRUE(m.imu().status & data::ImuStatus::kGyroSaturated);
  EXPECT_FALSE(m.imu().status & data::ImuStatus::kAccelSaturated);
  // Accelerating up by 10 g over one control period (velocity difference).
  x = at_rest(1);
  x.com_velocity_w = Eigen::Vector3d(0, 0, 10 * kG * 1e-3);
  m.update(x, no_faults(), true, rays);
  EXPECT_DOUBLE_EQ(m.imu().linear_acceleration_m_s2[2], c.imu.accel_range_m_s2);
  EXPECT_TRUE(m.imu().status & data::ImuStatus::kAccelSaturated);
  EXPECT_EQ(m.imu().sample_counter, 1u);
}

TEST(SensorModels, ImuSeesTheBodyRateInBodyAxes) {
  SensorModels m(quiet_config(), kG, 1);
  const FixedRays rays(-1);
  TrueState x = at_rest(0);
  // Body yawed by 90 deg: a world x rate is a body -y rate; gravity stays on body z.
  x.body_to_world = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  x.omega_w = Eigen::Vector3d(0.3, 0, 0);
  m.update(x, no_faults(), false, rays);
  EXPECT_NEAR(m.imu().angular_velocity_rad_s[0], 0, 1e-12);
  EXPECT_NEAR(m.imu().angular_velocity_rad_s[1], -0.3, 1e-12);
  EXPECT_NEAR(m.imu().linear_acceleration_m_s2[2], kG, 1e-12);
}

TEST(SensorModels, SensorFaultsBiasAddNoiseAndMarkTheSampleAfterADropout) {
  SensorModels m(quiet_config(), kG, 1);
  const FixedRays rays(-1);
  Faults f = no_faults();
  const auto imu = data::to_underlying(data::Sensor::kImu);
  const auto hip = data::to_underlying(data::Sensor::kHip);
  f.bias_vector[imu] = Eigen::Vector3d(0.1, 0.2, 0.3);
  f.bias_magnitude[imu] = 0.5;
  f.bias_vector[hip] = Eigen::Vector3d(0.01, -0.02, 0);
  m.update(at_rest(0), f, false, rays);
  EXPECT_DOUBLE_EQ(m.imu().angular_velocity_rad_s[1], 0.2);
  EXPECT_DOUBLE_EQ(m.imu().linear_acceleration_m_s2[0], 0.5);
  EXPECT_DOUBLE_EQ(m.hip().position_rad[1], -0.02);
  f = no_faults();
  f.imu_dropped = true;
  m.update(at_rest(1), f, true, rays);
  EXPECT_EQ(m.imu().status, data::ImuStatus::kOk);
  m.update(at_rest(2), no_faults(), true, rays);
  EXPECT_EQ(m.imu().status, data::ImuStatus::kSampleMissed);
  m.update(at_rest(3), no_faults(), true, rays);
  EXPECT_EQ(m.imu().status, data::ImuStatus::kOk);
  // Extra noise of std s on a sensor's channels.
  f = no_faults();
  f.extra_noise[data::to_underlying(data::Sensor::kWheel)] = 0.02;
  std::vector<double> v;
  for (std::uint64_t k = 4; k < 8004; ++k) {
    m.update(at_rest(k), f, true, rays);
    v.push_back(m.wheel().position_rad[0]);
  }
  EXPECT_NEAR(stats(v).std, 0.02, 0.05 * 0.02);
}

TEST(SensorModels, EncodersQuantiseAndDifferenceOverTheWindow) {
  const SimConfig c = quiet_config();
  const double res = 2 * kPi / c.wheel_encoder.counts_per_rev;
  const double hip_res = 2 * kPi / c.hip_sensor.counts_per_rev;
  const int win = c.wheel_encoder.velocity_window_steps;
  SensorModels m(c, kG, 1);
  const FixedRays rays(-1);
  const double w = 5.0;  // rad/s
  for (std::uint64_t k = 0; k <= 200; ++k) {
    TrueState x = at_rest(k);
    x.wheel_angle_rad = {0.3 + w * 1e-3 * k, -0.3 - w * 1e-3 * k};
    x.hip_angle_rad = {0.7 + 0.3 * hip_res, 0.7 + 0.7 * hip_res};
    m.update(x, no_faults(), k > 0, rays);
    for (int s = 0; s < 2; ++s) {
      const double q = m.wheel().position_rad[s];
      EXPECT_NEAR(q / res, std::round(q / res), 1e-6) << "a whole number of counts";
      EXPECT_LE(q, x.wheel_angle_rad[s]);  // floor: counts reached
      EXPECT_GT(q, x.wheel_angle_rad[s] - res);
    }
    if (k == 0) EXPECT_EQ(m.wheel().velocity_rad_s[0], 0);  // the window starts full
    if (static_cast<int>(k) >= win) {
      EXPECT_NEAR(m.wheel().velocity_rad_s[0], w, 2 * res / (win * 1e-3));
      EXPECT_NEAR(m.wheel().velocity_rad_s[1], -w, 2 * res / (win * 1e-3));
    }
  }
  // Hips round to the nearest count.
  EXPECT_NEAR(m.hip().position_rad[0], std::round((0.7 + 0.3 * hip_res) / hip_res) * hip_res,
              1e-15);
  EXPECT_NEAR(m.hip().position_rad[1], std::round((0.7 + 0.7 * hip_res) / hip_res) * hip_res,
              1e-15);
}

TEST(SensorModels, DrivesReportTheExecutedModes) {
  SensorModels m(quiet_config(), kG, 1);
  const FixedRays rays(-1);
  TrueState x = at_rest(0);
  x.applied.wheel_mode = data::WheelMode::kTorque;
  x.applied.hip_mode = {data::HipMode::kPosition, static_cast<data::HipMode>(200)};
  x.hip_torque_nm = {1.5, -2.5};
  x.wheel_torque_nm = {0.25, -0.5};
  m.update(x, no_faults(), false, rays);
  EXPECT_EQ(m.wheel().drive_state[0], data::DriveState::kEnabled);
  EXPECT_DOUBLE_EQ(m.wheel().torque_nm[1], -0.5);
  EXPECT_EQ(m.hip().mode[0], data::to_underlying(data::HipMode::kPosition));
  // An unknown commanded mode is executed as DISABLED.
  EXPECT_EQ(m.hip().mode[1], data::to_underlying(data::HipMode::kDisabled));
  EXPECT_EQ(m.hip().drive_state[1], data::DriveState::kDisabled);
  EXPECT_DOUBLE_EQ(m.hip().torque_nm[0], 1.5);
  x.applied.wheel_mode = data::WheelMode::kDisabled;
  m.update(x, no_faults(), false, rays);
  EXPECT_EQ(m.wheel().drive_state[1], data::DriveState::kDisabled);
}

TEST(SensorModels, TofAtItsRateAlongItsAxesInsideItsRange) {
  const SimConfig c = quiet_config();
  ASSERT_FALSE(c.tof.sensors.empty());
  const int every = static_cast<int>(std::lround(c.control_rate_hz / c.tof.rate_hz));
  ASSERT_GT(every, 1);
  SensorModels m(c, kG, 1);
  const double frac = 0.5 * (c.tof.min_range_m + c.tof.max_range_m) / c.tof.max_range_m;
  FixedRays hit(frac);
  for (int k = 0; k < 3 * every; ++k) {
    EXPECT_EQ(m.tof_due(k), k % every == 0);
    m.update(at_rest(k), no_faults(), k > 0, hit);
  }
  ASSERT_EQ(hit.rays.size(), 3 * c.tof.sensors.size());  // one ray per sensor per sample
  EXPECT_EQ(m.tof().header.seq, 2u);
  EXPECT_EQ(m.tof().header.stamp_ns, 2 * every * 1'000'000);
  for (std::size_t i = 0; i < c.tof.sensors.size(); ++i) {
    const auto& [from, to] = hit.rays[i];
    EXPECT_NEAR((from - c.tof.sensors[i].position_body_m).norm(), 0, 1e-12);
    EXPECT_NEAR((to - from).normalized().dot(c.tof.sensors[i].direction_body), 1, 1e-12);
    EXPECT_NEAR((to - from).norm(), c.tof.max_range_m, 1e-12);
    EXPECT_NEAR(m.tof().distance_m[i], frac * c.tof.max_range_m, 1e-6);
    EXPECT_TRUE(m.tof().valid_mask & (1u << i));
  }
  // Nothing hit, or closer than the minimum range: invalid.
  for (double f : {-1.0, 0.5 * c.tof.min_range_m / c.tof.max_range_m}) {
    SensorModels n(c, kG, 1);
    n.update(at_rest(0), no_faults(), false, FixedRays(f));
    EXPECT_EQ(n.tof().valid_mask, 0) << f;
    EXPECT_EQ(n.tof().distance_m[0], 0.0f);
  }
}

TEST(SensorModels, RandomSequenceDoesNotDependOnWhatTheRaysHit) {
  SimConfig c = test::setup("standing").sim;  // every noise on
  SensorModels a(c, kG, 9), b(c, kG, 9);
  const FixedRays hit(0.3), miss(-1);
  for (std::uint64_t k = 0; k < 100; ++k) {
    a.update(at_rest(k), no_faults(), k > 0, hit);
    b.update(at_rest(k), no_faults(), k > 0, miss);
    ASSERT_EQ(a.imu(), b.imu()) << k;
    ASSERT_EQ(a.hip(), b.hip()) << k;
  }
}

}  // namespace

// A hung sensor repeats its last reading while stamps and counters go on, a dead one reads 0, a
// spike lands on one sample; the random sequence is the same as without them (the sample after
// the fault equals the unfaulted model's).
TEST(SensorModels, StuckZeroAndSpikeFaultsKeepTheRandomSequence) {
  SimConfig c = test::setup("standing").sim;  // with its noise: a live sensor never repeats
  FixedRays rays(0.1);
  SensorModels a(c, kG, 5), b(c, kG, 5);
  auto moving = [](std::uint64_t k) {
    TrueState x = at_rest(k);
    x.wheel_angle_rad = {0.01 * static_cast<double>(k), 0.01 * static_cast<double>(k)};
    x.hip_angle_rad = {0.3 + 0.001 * static_cast<double>(k), 0.3};
    return x;
  };
  for (std::uint64_t k = 0; k < 40; ++k) {
    a.update(moving(k), no_faults(), k > 0, rays);
    b.update(moving(k), no_faults(), k > 0, rays);
  }
  const data::Imu held = b.imu();
  const data::WheelState held_wheel = b.wheel();
  const data::HipState held_hip = b.hip();
  Faults stuck = no_faults();
  for (std::size_t s = 0; s < stuck.stuck.size(); ++s) stuck.stuck[s] = true;
  for (std::uint64_t k = 40; k < 60; ++k) {
    a.update(moving(k), no_faults(), true, rays);
    b.update(moving(k), stuck, true, rays);
    EXPECT_EQ(b.imu().angular_velocity_rad_s, held.angular_velocity_rad_s) << k;
    EXPECT_EQ(b.imu().linear_acceleration_m_s2, held.linear_acceleration_m_s2) << k;
    EXPECT_EQ(b.imu().header.stamp_ns, moving(k).t_ns);
    EXPECT_EQ(b.imu().sample_counter, k);
    EXPECT_EQ(b.hip().position_rad, held_hip.position_rad) << k;
    // The encoder stopped counting: its position is the last count, its velocity from it 0
    // once the window has passed.
    EXPECT_EQ(b.wheel().position_rad, held_wheel.position_rad) << k;
  }
  EXPECT_EQ(b.wheel().velocity_rad_s[0], 0.0);
  EXPECT_NE(a.wheel().velocity_rad_s[0], 0.0);
  // Zeros; a ToF reading 0 is no return.
  Faults zero = no_faults();
  for (std::size_t s = 0; s < zero.zero.size(); ++s) zero.zero[s] = true;
  a.update(moving(60), no_faults(), true, rays);
  b.update(moving(60), zero, true, rays);
  EXPECT_EQ(b.imu().angular_velocity_rad_s, (std::array<double, 3>{0, 0, 0}));
  EXPECT_EQ(b.imu().linear_acceleration_m_s2, (std::array<double, 3>{0, 0, 0}));
  EXPECT_EQ(b.hip().position_rad, (std::array<double, 2>{0, 0}));
  EXPECT_EQ(b.tof().valid_mask, 0);
  EXPECT_NE(a.tof().valid_mask, 0);
  // A spike adds to the one sample.
  Faults spike = no_faults();
  spike.spike[data::to_underlying(data::Sensor::kImu)] = 0.5;
  a.update(moving(61), no_faults(), true, rays);
  b.update(moving(61), spike, true, rays);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(b.imu().angular_velocity_rad_s[i] - a.imu().angular_velocity_rad_s[i], 0.5, 1e-12);
    EXPECT_NEAR(b.imu().linear_acceleration_m_s2[i] - a.imu().linear_acceleration_m_s2[i], 0.5,
                1e-12);
  }
  // After the faults the two models are one again: the same draws were made.
  a.update(moving(62), no_faults(), true, rays);
  b.update(moving(62), no_faults(), true, rays);
  EXPECT_EQ(b.imu().angular_velocity_rad_s, a.imu().angular_velocity_rad_s);
  EXPECT_EQ(b.imu().linear_acceleration_m_s2, a.imu().linear_acceleration_m_s2);
  EXPECT_EQ(b.hip().position_rad, a.hip().position_rad);
}

}  // namespace ascento::sim::detail
