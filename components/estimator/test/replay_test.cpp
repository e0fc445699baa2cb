// Replay: a sensor stream is written to a file in a small binary format of its own (one record
// per arriving sample, in arrival order across topics), read back and fed through the
// synchronizer and the estimator twice. Both runs, and the estimates recorded from the first run,
// must agree bit for bit: the estimator is deterministic for a given input stream.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <vector>

#include "ascento/estimator/estimator.hpp"
#include "ascento/estimator/synchronizer.hpp"
#include "synthetic.hpp"

namespace ascento::estimator {
namespace {

constexpr char kMagic[8] = {'A', 'S', 'C', 'S', 'E', 'N', 'S', '1'};
enum class Topic : std::uint8_t { kImu = 1, kWheel = 2, kHip = 3 };

// A record: topic byte, then the sample's fields in declaration order (little-endian doubles
// and integers as the machine writes them; the file is read back on the machine that wrote it).
struct Event {
  Topic topic;
  data::Imu imu;
  data::WheelState wheel;
  data::HipState hip;
};

template <class T>
void put(std::ofstream& f, const T& v) {
  f.write(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <class T>
void get(std::ifstream& f, T& v) {
  f.read(reinterpret_cast<char*>(&v), sizeof(T));
  if (!f) throw std::runtime_error("truncated stream");
}

void write_stream(const std::string& path, const std::vector<Event>& events) {
  std::ofstream f(path, std::ios::binary);
  f.write(kMagic, sizeof(kMagic));
  put(f, static_cast<std::uint64_t>(events.size()));
  for (const auto& e : events) {
    put(f, e.topic);
    switch (e.topic) {
      case Topic::kImu:
        put(f, e.imu.header.stamp_ns), put(f, e.imu.angular_velocity_rad_s),
            put(f, e.imu.linear_acceleration_m_s2), put(f, e.imu.status);
        break;
      case Topic::kWheel:
        put(f, e.wheel.header.stamp_ns), put(f, e.wheel.position_rad),
            put(f, e.wheel.velocity_rad_s);
        put(f, e.wheel.torque_nm), put(f, e.wheel.drive_state);
        break;
      case Topic::kHip:
        put(f, e.hip.header.stamp_ns), put(f, e.hip.position_rad), put(f, e.hip.velocity_rad_s);
        put(f, e.hip.torque_nm), put(f, e.hip.drive_state);
        break;
    }
  }
}

std::vector<Event> read_stream(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  char magic[8];
  f.read(magic, sizeof(magic));
  if (!f || std::memcmp(magic, kMagic, sizeof(magic)) != 0)
    throw std::runtime_error("not a sensor stream");
  std::uint64_t n = 0;
  get(f, n);
  std::vector<Event> events(n);
  for (auto& e : events) {
    get(f, e.topic);
    switch (e.topic) {
      case Topic::kImu:
        get(f, e.imu.header.stamp_ns), get(f, e.imu.angular_velocity_rad_s),
            get(f, e.imu.linear_acceleration_m_s2), get(f, e.imu.status);
        break;
      case Topic::kWheel:
        get(f, e.wheel.header.stamp_ns), get(f, e.wheel.position_rad),
            get(f, e.wheel.velocity_rad_s);
        get(f, e.wheel.torque_nm), get(f, e.wheel.drive_state);
        break;
      case Topic::kHip:
        get(f, e.hip.header.stamp_ns), get(f, e.hip.position_rad), get(f, e.hip.velocity_rad_s);
        get(f, e.hip.torque_nm), get(f, e.hip.drive_state);
        break;
      default:
        throw std::runtime_error("bad topic byte");
    }
  }
  return events;
}

// The numbers of an estimate that leave the node, as raw bytes for a bitwise comparison.
std::vector<double> numbers(const Estimate& e) {
  std::vector<double> v = {static_cast<double>(e.header.stamp_ns),
                           e.theta_rad,
                           e.theta_dot_rad_s,
                           e.v_m_s,
                           e.omega_rad_s,
                           e.h_m,
                           e.beta_rad,
                           e.roll_rad,
                           e.x_m,
                           e.y_m,
                           e.gamma_rad,
                           e.s_m,
                           e.contact_probability,
                           static_cast<double>(e.ground_contact),
                           static_cast<double>(e.resting_position),
                           static_cast<double>(e.status),
                           static_cast<double>(e.rejected_inputs)};
  for (double c : e.covariance_diag) v.push_back(c);
  for (double h : e.hip_position_rad) v.push_back(h);
  for (double w : e.wheel_velocity_rad_s) v.push_back(w);
  return v;
}

std::vector<double> replay(const testing::Config& c, const std::vector<Event>& events,
                           int* estimates) {
  Synchronizer sync(c.estimator.sync);
  Estimator est(c.robot, c.estimator);
  std::vector<double> out;
  *estimates = 0;
  for (const auto& e : events) {
    Ready r;
    if (e.topic == Topic::kImu) r = sync.push_imu(e.imu);
    if (e.topic == Topic::kWheel) r = sync.push_wheel(e.wheel);
    if (e.topic == Topic::kHip) r = sync.push_hip(e.hip);
    for (int i = 0; i < r.count; ++i) {
      const Estimate& x = est.update(r.items[static_cast<std::size_t>(i)]);
      if (!x.valid) continue;
      ++*estimates;
      const auto n = numbers(x);
      out.insert(out.end(), n.begin(), n.end());
    }
  }
  return out;
}

TEST(Replay, RecordedStreamGivesBitIdenticalEstimates) {
  const auto c = testing::load_config();
  testing::Scenario sc;
  sc.duration_s = 4;
  sc.v_ref = [](double t) { return t > 1 ? 1.2 : 0.0; };
  sc.omega_ref = [](double t) { return t > 2 ? -0.5 : 0.0; };
  testing::SensorNoise noise;
  noise.gyro_bias_rad_s = {0.003, -0.002, 0.004};
  const auto steps = testing::simulate(c, sc, noise);

  // Arrival order shuffled across topics per step; a few wheel and hip samples lost; one NaN.
  std::mt19937 rng(21);
  std::vector<Event> events;
  int imu_samples = 0;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    std::array<int, 3> order{0, 1, 2};
    std::shuffle(order.begin(), order.end(), rng);
    for (int t : order) {
      Event e{};
      if (t == 0) {
        e.topic = Topic::kImu;
        e.imu = steps[k].in.imu;
        if (k == 2500) e.imu.angular_velocity_rad_s[2] = std::nan("");
        ++imu_samples;
      } else if (t == 1) {
        if (k % 397 == 5) continue;
        e.topic = Topic::kWheel;
        e.wheel = steps[k].in.wheel;
      } else {
        if (k % 511 == 7) continue;
        e.topic = Topic::kHip;
        e.hip = steps[k].in.hip;
      }
      events.push_back(e);
    }
  }

  const auto dir =
      std::filesystem::temp_directory_path() / ("estimator_replay_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string stream = (dir / "sensors.bin").string();
  write_stream(stream, events);
  const auto read = read_stream(stream);
  ASSERT_EQ(read.size(), events.size());

  int n1 = 0, n2 = 0;
  const auto first = replay(c, read, &n1);
  // Record the first run's estimates, then read them back for the comparison.
  const std::string recorded = (dir / "estimates.bin").string();
  {
    std::ofstream f(recorded, std::ios::binary);
    f.write(reinterpret_cast<const char*>(first.data()),
            static_cast<std::streamsize>(first.size() * sizeof(double)));
  }
  std::vector<double> from_file(first.size());
  {
    std::ifstream f(recorded, std::ios::binary);
    f.read(reinterpret_cast<char*>(from_file.data()),
           static_cast<std::streamsize>(from_file.size() * sizeof(double)));
    ASSERT_TRUE(f);
  }
  const auto second = replay(c, read_stream(stream), &n2);

  EXPECT_EQ(n1, imu_samples) << "one estimate per IMU sample";
  EXPECT_EQ(n1, n2);
  ASSERT_EQ(first.size(), second.size());
  EXPECT_EQ(std::memcmp(first.data(), second.data(), first.size() * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(from_file.data(), second.data(), first.size() * sizeof(double)), 0);
  // The stream is not trivial: the robot drove and the estimate moved with it.
  const std::size_t per = first.size() / static_cast<std::size_t>(n1);
  EXPECT_GT(std::abs(first[(static_cast<std::size_t>(n1) - 1) * per + 8]), 1.0);  // x_m
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ascento::estimator
