// The driver node processes over real DDS. Serial nodes: the node runs on the slave side of a
// pseudo-terminal, this test plays the device on the master side (frames from the protocol
// encoders, with garbage, bad checksums, lost and truncated frames) and checks what a subscriber
// of `imu` / `tof` receives, and the heartbeat's rejected-input count. CAN nodes: this machine's
// kernel has no CAN, so the test checks that they refuse to start and name the interface.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <signal.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <mutex>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

#include "ascento/data/sensors.hpp"
#include "ascento/data/system.hpp"
#include "ascento/framework/context.hpp"
#include "ascento/framework/node.hpp"
#include "ascento/hardware/serial/imu_bridge.hpp"
#include "ascento/hardware/serial/multiflex.hpp"
#include "ascento/testing/process.hpp"
#include "ascento/topics.hpp"

namespace fw = ascento::fw;
namespace data = ascento::data;
namespace topics = ascento::topics;
namespace serial = ascento::hardware::serial;
using ascento::testing::bin_path;
using ascento::testing::ChildProcess;
using ascento::testing::make_temp_dir;
using ascento::testing::source_path;
using ascento::testing::wait_until;

namespace {

std::int64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

class Observer : public fw::Node {
 public:
  using Node::Node;
};

// The device side of a pseudo-terminal; the node opens `slave`.
struct Pty {
  Pty() {
    int s = -1;
    char name[128];
    if (openpty(&master, &s, name, nullptr, nullptr) != 0) throw std::runtime_error("openpty");
    slave = name;
    ::close(s);
    // Not inherited by the node: its copy would keep the line from hanging up.
    ::fcntl(master, F_SETFD, FD_CLOEXEC);
  }
  ~Pty() { close_master(); }
  void write_bytes(const std::uint8_t* p, std::size_t n) {
    while (n > 0) {
      const ssize_t w = ::write(master, p, n);
      if (w <= 0) throw std::runtime_error("pty write");
      p += w;
      n -= static_cast<std::size_t>(w);
    }
  }
  template <std::size_t N>
  void write_bytes(const std::array<std::uint8_t, N>& a, std::size_t n = N) {
    write_bytes(a.data(), n);
  }
  void close_master() {
    if (master >= 0) ::close(master);
    master = -1;
  }
  int master = -1;
  std::string slave;
};

std::vector<std::string> node_argv(const std::string& exe, std::vector<std::string> extra) {
  std::vector<std::string> a{bin_path(exe), "--config",
                             source_path("hardware/config/hardware.yaml")};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// Latest heartbeat of a node, by name.
struct Heartbeats {
  std::mutex m;
  std::map<std::string, data::Heartbeat> last;
  std::uint32_t rejected(const std::string& name) {
    std::lock_guard<std::mutex> l(m);
    auto it = last.find(name);
    return it == last.end() ? 0xFFFFFFFF : it->second.loop.rejected_inputs;
  }
};

// An observer node that keeps every sample of one topic (and the latest heartbeat of each node).
// The containers come first: DDS callbacks may run until the node is destroyed.
template <class Sample>
struct Received {
  explicit Received(const ascento::data::Topic<Sample>& topic)
      : ctx(fw::ContextOptions{.process_name = "observer", .domain_id = fw::resolve_domain_id()}),
        obs(ctx, "observer"),
        sub(obs.subscribe(topic, [this](const Sample& s, const fw::SampleMeta&) {
          std::lock_guard<std::mutex> l(m);
          got.push_back(s);
        })) {
    obs.subscribe(topics::kHeartbeat, [this](const data::Heartbeat& h, const fw::SampleMeta&) {
      std::lock_guard<std::mutex> l(hb.m);
      hb.last[std::string(h.name.view())] = h;
    });
    obs.activate();
  }
  std::size_t size() {
    std::lock_guard<std::mutex> l(m);
    return got.size();
  }
  // Best-effort samples written before the node's writer has matched this reader are lost:
  // `write_one()` until the first sample arrives (at most `timeout_s`).
  template <class F>
  bool first_sample(F write_one, double timeout_s) {
    return wait_until(
        [&] {
          write_one();
          return size() > 0;
        },
        timeout_s);
  }
  // Waits for the stragglers of the priming frames, then forgets every sample so far.
  void settle_and_clear() {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    std::lock_guard<std::mutex> l(m);
    got.clear();
  }
  bool wait_for(std::size_t n, double timeout_s) {
    return wait_until([&] { return size() >= n; }, timeout_s);
  }

  std::mutex m;
  std::vector<Sample> got;
  Heartbeats hb;
  fw::Context ctx;
  Observer obs;
  fw::Subscription<Sample>& sub;
};

serial::ImuRaw imu_raw(std::uint32_t k) {
  serial::ImuRaw r;
  r.counter = k;
  r.gyro = {static_cast<std::int16_t>(k), static_cast<std::int16_t>(-2 * static_cast<int>(k)), 40};
  r.accel = {static_cast<std::int16_t>(3 * k), 0, 4000};
  r.temperature = 20;  // 26 degC
  return r;
}

// The IMU driver reading `pty`, calibrating over its first `calibration_samples` samples.
ChildProcess spawn_imu_driver(const Pty& pty, int calibration_samples) {
  return ChildProcess::spawn(node_argv(
      "ascento_imu_driver", {"-p", "imu.device=" + pty.slave, "-p",
                             "imu.calibration_samples=" + std::to_string(calibration_samples)}));
}

std::string file_with(const std::string& dir, const std::string& name, const std::string& text) {
  std::string f = dir + "/" + name;
  std::ofstream(f) << text;
  return f;
}

}  // namespace

TEST(ImuDriverNode, PublishesEveryValidFrameWithCountersAndGapsAndCountsCorruptOnes) {
  Received<data::Imu> rx(topics::kImu);

  Pty pty;
  // A calibration window longer than the run: every sample goes out uncalibrated, as decoded.
  auto node = spawn_imu_driver(pty, 100000);
  ASSERT_TRUE(wait_until([&] { return rx.sub.matched_writers() >= 1; }, 20)) << node.stderr_text();
  // Valid frames until the first sample arrives, then the counted stream continues the counter.
  std::uint32_t base = 0;
  ASSERT_TRUE(
      rx.first_sample([&] { pty.write_bytes(serial::encode_imu_frame(imu_raw(base++))); }, 20))
      << node.stderr_text();
  rx.settle_and_clear();

  // 300 samples; counters base+100..102 never sent (lost by the bridge), every 40th frame with a
  // flipped payload bit, a truncated frame at 200, garbage (no sync byte in it) every 25th.
  const std::int64_t t0 = now_ns();
  std::vector<std::uint32_t> expected;
  int corrupt = 0;
  for (std::uint32_t j = 0; j < 300; ++j) {
    const std::uint32_t k = base + j;
    if (j >= 100 && j <= 102) continue;
    auto f = serial::encode_imu_frame(imu_raw(k));
    if (j % 25 == 3) {
      const std::array<std::uint8_t, 7> junk{0x00, 0xFF, 0x5A, 0x13, 0x37, 0x5A, 0x01};
      pty.write_bytes(junk);
    }
    if (j % 40 == 7) {
      f[9] ^= 0x10;
      ++corrupt;
      pty.write_bytes(f);
    } else if (j == 200) {
      ++corrupt;
      pty.write_bytes(f, 15);
    } else {
      pty.write_bytes(f);
      expected.push_back(k);
    }
    std::this_thread::sleep_for(std::chrono::microseconds(1500));
  }
  const std::int64_t t1 = now_ns();
  ASSERT_TRUE(rx.wait_for(expected.size(), 10)) << rx.size() << " of " << expected.size() << "\n"
                                                << node.stderr_text();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // nothing more may come
  std::lock_guard<std::mutex> l(rx.m);
  ASSERT_EQ(rx.got.size(), expected.size());
  std::int64_t last_stamp = t0;
  for (std::size_t i = 0; i < rx.got.size(); ++i) {
    const auto& s = rx.got[i];
    const std::uint32_t k = expected[i];
    ASSERT_EQ(s.sample_counter, k) << "sample " << i;
    // The gyro in 0.005 deg/s, the accelerometer in 0.25 mg, the temperature in 0.05 degC + 25.
    const double lsb_gyro = 0.005 * std::numbers::pi / 180.0;
    EXPECT_NEAR(s.angular_velocity_rad_s[0], k * lsb_gyro, 1e-12);
    EXPECT_NEAR(s.angular_velocity_rad_s[1], -2.0 * k * lsb_gyro, 1e-12);
    EXPECT_NEAR(s.angular_velocity_rad_s[2], 40 * lsb_gyro, 1e-12);
    EXPECT_NEAR(s.linear_acceleration_m_s2[0], 3.0 * k * 0.25e-3 * 9.80665, 1e-6);
    EXPECT_NEAR(s.linear_acceleration_m_s2[2], 9.80665, 1e-6);
    EXPECT_NEAR(s.temperature_c, 26.0, 1e-9);
    // A gap in the bridge's counter (lost or corrupt frame before) is flagged on this sample.
    const bool gap = i > 0 && k != expected[i - 1] + 1;
    EXPECT_EQ((s.status & data::ImuStatus::kSampleMissed) != 0, gap) << "counter " << k;
    EXPECT_NE(s.status & data::ImuStatus::kNotCalibrated, 0);
    // Stamped at read on this machine's monotonic clock, in order.
    EXPECT_GE(s.header.stamp_ns, last_stamp);
    EXPECT_LE(s.header.stamp_ns, t1 + 1'000'000'000);
    last_stamp = s.header.stamp_ns;
  }
  // The corrupt frames reach the heartbeat's rejected inputs (a 10 Hz sample, so wait for it).
  EXPECT_TRUE(wait_until(
      [&] { return rx.hb.rejected("imu_driver") == static_cast<std::uint32_t>(corrupt); }, 5))
      << "rejected " << rx.hb.rejected("imu_driver") << ", corrupt " << corrupt;

  // The device goes away (USB serial unplugged): the node ends with status 1, naming the port.
  pty.close_master();
  const auto rc = node.wait_for_exit(15);
  ASSERT_TRUE(rc.has_value()) << node.stderr_text();
  EXPECT_EQ(*rc, 1) << node.stderr_text();
  EXPECT_NE(node.stderr_text().find(pty.slave), std::string::npos) << node.stderr_text();
}

TEST(ImuDriverNode, CalibratesAtStandstillThenRemovesTheGyroBias) {
  Received<data::Imu> rx(topics::kImu);
  Pty pty;
  auto node = spawn_imu_driver(pty, 100);
  ASSERT_TRUE(wait_until([&] { return rx.sub.matched_writers() >= 1; }, 20)) << node.stderr_text();
  std::uint32_t k = 0;
  auto send = [&] {
    serial::ImuRaw r;
    r.counter = k++;
    r.gyro = {20, -10, 4};   // a constant bias at standstill
    r.accel = {0, 0, 4000};  // level, 1 g
    pty.write_bytes(serial::encode_imu_frame(r));
  };
  // Until the first sample arrives (see above), then 150 more; the window counts them all.
  ASSERT_TRUE(rx.first_sample(send, 20));
  for (int i = 0; i < 150; ++i) {
    send();
    std::this_thread::sleep_for(std::chrono::microseconds(1500));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  std::lock_guard<std::mutex> l(rx.m);
  ASSERT_GT(rx.got.size(), 100u);
  // Samples before the 100th the node read are uncalibrated; the 100th completes the window.
  int uncalibrated = 0;
  for (const auto& s : rx.got) uncalibrated += (s.status & data::ImuStatus::kNotCalibrated) ? 1 : 0;
  const auto first_calibrated = std::find_if(rx.got.begin(), rx.got.end(), [](const data::Imu& s) {
    return (s.status & data::ImuStatus::kNotCalibrated) == 0;
  });
  ASSERT_NE(first_calibrated, rx.got.end());
  EXPECT_EQ(first_calibrated->sample_counter, 99u);
  EXPECT_EQ(uncalibrated, first_calibrated - rx.got.begin());
  EXPECT_NE(rx.got.front().status & data::ImuStatus::kNotCalibrated, 0);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(rx.got.back().angular_velocity_rad_s[i], 0.0, 1e-9);
  EXPECT_NEAR(rx.got.back().linear_acceleration_m_s2[2], 9.80665, 1e-6);
  node.send_signal(SIGTERM);
  EXPECT_EQ(node.wait_for_exit(15), 0) << node.stderr_text();
  EXPECT_NE(node.stderr_text().find("standstill calibration"), std::string::npos);
}

TEST(TofDriverNode, PublishesBothSensorsWithValidityAndDropsBadCrcFrames) {
  Received<data::Tof> rx(topics::kTof);
  Pty pty;
  // Left sensor on board channel 5, right on channel 2; range 0.05..2.0 m (hardware.yaml).
  auto node = ChildProcess::spawn(node_argv(
      "ascento_tof_driver",
      {"-p", "tof.device=" + pty.slave, "-p", "tof.channels=[5, 2, -1, -1, -1, -1, -1, -1]"}));
  ASSERT_TRUE(wait_until([&] { return rx.sub.matched_writers() >= 1; }, 20)) << node.stderr_text();
  // Frames until the first sample arrives (see the IMU test), then the counted stream.
  ASSERT_TRUE(
      rx.first_sample([&] { pty.write_bytes(serial::encode_multiflex_frame({}, 0xFF)); }, 20));
  rx.settle_and_clear();

  struct Sent {
    std::uint16_t left_mm, right_mm;
    std::uint8_t mask;
  };
  std::vector<Sent> expected;
  int corrupt = 0;
  for (int k = 0; k < 120; ++k) {
    std::array<std::uint16_t, 8> mm{};
    for (int c = 0; c < 8; ++c) mm[c] = static_cast<std::uint16_t>(7000 + c);  // other channels
    mm[5] = static_cast<std::uint16_t>(100 + 10 * k);  // left: 0.10 .. 1.29 m
    mm[2] =
        k % 3 == 0 ? 2500 : static_cast<std::uint16_t>(1800 - k);  // right: 2.5 m is out of range
    const std::uint8_t mask = k % 7 == 0 ? 0xDF : 0xFF;            // channel 5 not reporting
    auto f = serial::encode_multiflex_frame(mm, mask);
    if (k % 11 == 4) pty.write_bytes(std::array<std::uint8_t, 5>{0x00, 0x46, 0xFF, 0x12, 0x46});
    if (k % 13 == 6) {
      f[19] ^= 0x01;
      ++corrupt;
    } else {
      expected.push_back({mm[5], mm[2], mask});
    }
    pty.write_bytes(f);
    std::this_thread::sleep_for(std::chrono::milliseconds(3));
  }
  ASSERT_TRUE(rx.wait_for(expected.size(), 10)) << rx.size() << " of " << expected.size() << "\n"
                                                << node.stderr_text();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  {
    std::lock_guard<std::mutex> l(rx.m);
    ASSERT_EQ(rx.got.size(), expected.size());
    for (std::size_t i = 0; i < rx.got.size(); ++i) {
      const auto& s = rx.got[i];
      const auto& e = expected[i];
      EXPECT_EQ(s.num_sensors, 2);
      const bool left_valid = (e.mask & 0x20) != 0;
      const bool right_valid = e.right_mm <= 2000;
      EXPECT_EQ((s.valid_mask & 1) != 0, left_valid) << "frame " << i;
      EXPECT_EQ((s.valid_mask & 2) != 0, right_valid) << "frame " << i;
      EXPECT_EQ(s.valid_mask & ~3u, 0u);
      if (left_valid) {
        EXPECT_NEAR(s.distance_m[0], e.left_mm / 1000.0, 1e-6);
      }
      if (right_valid) {
        EXPECT_NEAR(s.distance_m[1], e.right_mm / 1000.0, 1e-6);
      }
    }
  }
  EXPECT_TRUE(wait_until(
      [&] { return rx.hb.rejected("tof_driver") == static_cast<std::uint32_t>(corrupt); }, 5))
      << "rejected " << rx.hb.rejected("tof_driver") << ", corrupt " << corrupt;
  node.send_signal(SIGTERM);
  EXPECT_EQ(node.wait_for_exit(15), 0) << node.stderr_text();
}

TEST(SerialDriverNodes, MalformedPortConfigurationExitsTwoWithFileAndLine) {
  const std::string dir = make_temp_dir("hw_nodes_cfg");
  const auto imu = file_with(dir, "imu.yaml", "imu:\n  baud: 1000000\n  device: ttyUSB0\n");
  auto a = ChildProcess::spawn({bin_path("ascento_imu_driver"), "--config", imu});
  ASSERT_EQ(a.wait_for_exit(20), 2) << a.stderr_text();
  EXPECT_NE(a.stderr_text().find(imu + ":3:"), std::string::npos) << a.stderr_text();
  EXPECT_NE(a.stderr_text().find("device"), std::string::npos) << a.stderr_text();

  const auto tof = file_with(
      dir, "tof.yaml",
      "tof:\n  device: /dev/ttyACM0\n  channels: [0, 1, 2, 3, 4, 5, 6, 7]\n  baud: 12345\n");
  auto b = ChildProcess::spawn({bin_path("ascento_tof_driver"), "--config", tof});
  ASSERT_EQ(b.wait_for_exit(20), 2) << b.stderr_text();
  EXPECT_NE(b.stderr_text().find(tof + ":4:"), std::string::npos) << b.stderr_text();
  EXPECT_NE(b.stderr_text().find("baud"), std::string::npos) << b.stderr_text();

  // A well-formed path that is not there: a runtime error (1) naming it, not a silent node.
  auto c = ChildProcess::spawn(
      node_argv("ascento_imu_driver", {"-p", "imu.device=/dev/ascento-test-no-such-port"}));
  ASSERT_EQ(c.wait_for_exit(20), 1) << c.stderr_text();
  EXPECT_NE(c.stderr_text().find("/dev/ascento-test-no-such-port"), std::string::npos)
      << c.stderr_text();
}

TEST(CanDriverNodes, RefuseToStartNamingTheInterfaceWhenTheBusCannotBeOpened) {
  // This machine has no CAN in its kernel (socket(PF_CAN) fails); elsewhere the interface name
  // does not exist. Either way: status 1, the interface and its key named, nothing sent.
  struct Case {
    const char* exe;
    const char* key;
  };
  for (const Case c : {Case{"ascento_wheel_driver", "wheels.interface"},
                       Case{"ascento_hip_driver", "hips.interface"}}) {
    auto p = ChildProcess::spawn(node_argv(c.exe, {"-p", std::string(c.key) + "=ascnotest9"}));
    const auto rc = p.wait_for_exit(20);
    ASSERT_TRUE(rc.has_value()) << c.exe << " did not stop";
    EXPECT_EQ(*rc, 1) << p.stderr_text();
    EXPECT_NE(p.stderr_text().find("'ascnotest9'"), std::string::npos) << p.stderr_text();
    EXPECT_NE(p.stderr_text().find(c.key), std::string::npos) << p.stderr_text();
  }
  // A malformed interface name is a configuration error with its line.
  const std::string dir = make_temp_dir("hw_nodes_can");
  const auto f = file_with(dir, "wheels.yaml",
                           "wheels:\n  node_id: [1, 2]\n  product_code: 0x65520000\n"
                           "  interface: this-name-is-far-too-long-for-linux\n");
  auto p = ChildProcess::spawn({bin_path("ascento_wheel_driver"), "--config", f});
  ASSERT_EQ(p.wait_for_exit(20), 2) << p.stderr_text();
  EXPECT_NE(p.stderr_text().find(f + ":4:"), std::string::npos) << p.stderr_text();
}
