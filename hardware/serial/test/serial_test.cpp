// Serial protocols, calibration and the termios port, against pseudo-terminals with device
// emulators (the encoders) feeding garbage, truncated frames and bad checksums.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "ascento/hardware/serial/byte_buffer.hpp"
#include "ascento/hardware/serial/crc.hpp"
#include "ascento/hardware/serial/imu_bridge.hpp"
#include "ascento/hardware/serial/imu_calibration.hpp"
#include "ascento/hardware/serial/imu_driver.hpp"
#include "ascento/hardware/serial/multiflex.hpp"
#include "ascento/hardware/serial/serial_config.hpp"
#include "ascento/hardware/serial/serial_port.hpp"
#include "config_refusals.hpp"

#include <ascento/framework/params.hpp>

namespace {

using namespace ascento::hardware::serial;
namespace data = ascento::data;
using Bytes = std::vector<std::uint8_t>;

const std::uint8_t kCheck[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};

TEST(Crc, CheckValues) {
  EXPECT_EQ(crc16_ccitt(kCheck, 9), 0x29B1);
  EXPECT_EQ(crc8(kCheck, 9), 0xF4);
  EXPECT_EQ(crc16_ccitt(nullptr, 0), 0xFFFF);
}

ImuRaw raw_sample(std::uint32_t counter) {
  ImuRaw r;
  r.counter = counter;
  r.gyro = {200, -400, 20};  // 1, -2, 0.1 deg/s
  r.accel = {0, 400, 4000};  // 0, 0.1, 1 g
  r.temperature = 100;       // 30 degC
  r.diag_stat = 0;
  return r;
}

void append(Bytes& b, const std::array<std::uint8_t, kImuFrameSize>& f) {
  b.insert(b.end(), f.begin(), f.end());
}

TEST(ByteBuffer, SkipsToTheNextSyncPairKeepingAPartialOne) {
  ByteBuffer<16> b;
  const std::uint8_t in[] = {1, 0xA5, 2, 0xA5, 0x5A, 7};
  ASSERT_EQ(b.append(in, sizeof in), sizeof in);
  EXPECT_EQ(b.skip_to_sync(0xA5, 0x5A), 3u);  // a lone 0xA5 is not a sync
  ASSERT_EQ(b.size(), 3u);
  EXPECT_EQ(b.data()[0], 0xA5);
  EXPECT_EQ(b.skip_to_sync(0xA5, 0x5A), 0u);  // already at one
  b.consume(2);
  EXPECT_EQ(b.skip_to_sync(0xA5, 0x5A), 1u);  // no sync: everything goes
  EXPECT_EQ(b.size(), 0u);
  const std::uint8_t tail[] = {9, 0xA5};
  b.append(tail, sizeof tail);
  EXPECT_EQ(b.skip_to_sync(0xA5, 0x5A), 1u);  // the last byte may start a pair
  EXPECT_EQ(b.size(), 1u);
}

TEST(ImuBridge, FrameLayoutAndUnits) {
  const auto f = encode_imu_frame(raw_sample(0x01020304));
  EXPECT_EQ(f[0], 0xA5);
  EXPECT_EQ(f[1], 0x5A);
  EXPECT_EQ(f[2], 22);
  EXPECT_EQ(f[3], 0x04);  // counter little-endian
  EXPECT_EQ(f[6], 0x01);
  EXPECT_EQ(f[7], 200);  // gyro x low byte
  EXPECT_EQ(f[9], static_cast<std::uint8_t>(-400 & 0xFF));
  EXPECT_EQ(f[10], static_cast<std::uint8_t>((-400 >> 8) & 0xFF));
  const std::uint16_t crc = crc16_ccitt(&f[2], 23);
  EXPECT_EQ(f[25], crc & 0xFF);
  EXPECT_EQ(f[26], crc >> 8);
  ImuParser p;
  p.feed(f.data(), f.size(), 777);
  data::Imu s;
  ASSERT_TRUE(p.next(s));
  EXPECT_EQ(s.sample_counter, 0x01020304u);
  EXPECT_EQ(s.header.stamp_ns, 777);
  EXPECT_NEAR(s.angular_velocity_rad_s[0], M_PI / 180.0, 1e-12);
  EXPECT_NEAR(s.angular_velocity_rad_s[1], -2 * M_PI / 180.0, 1e-12);
  EXPECT_NEAR(s.linear_acceleration_m_s2[2], 9.80665, 1e-9);
  EXPECT_NEAR(s.linear_acceleration_m_s2[1], 0.980665, 1e-9);
  EXPECT_NEAR(s.temperature_c, 30.0, 1e-12);
  EXPECT_EQ(s.status, 0);
  EXPECT_FALSE(p.next(s));
}

// A stream with every kind of damage, and how many valid frames it holds.
Bytes damaged_stream(int frames, int* valid, int* corrupt) {
  Bytes b;
  *valid = 0;
  *corrupt = 0;
  std::mt19937 rng(7);
  for (int i = 0; i < frames; ++i) {
    auto f = encode_imu_frame(raw_sample(static_cast<std::uint32_t>(i)));
    switch (i % 10) {
      case 3:  // garbage before the frame, including sync-like bytes
        for (int k = 0; k < 13; ++k) b.push_back(static_cast<std::uint8_t>(rng()));
        b.push_back(0xA5);
        b.push_back(0x5A);
        b.push_back(0x07);  // impossible length: counted as corrupt
        ++*corrupt;
        append(b, f);
        ++*valid;
        break;
      case 5:  // truncated: the line dropped the last 9 bytes
        b.insert(b.end(), f.begin(), f.begin() + 18);
        ++*corrupt;
        break;
      case 7:  // one flipped bit
        f[12] ^= 0x10;
        append(b, f);
        ++*corrupt;
        break;
      default:
        append(b, f);
        ++*valid;
    }
  }
  return b;
}

TEST(ImuBridge, ResynchronisesAndCounts) {
  int valid = 0, corrupt = 0;
  const Bytes b = damaged_stream(200, &valid, &corrupt);
  // Fed in odd-sized pieces, as reads return them.
  ImuParser p;
  std::vector<data::Imu> got;
  for (std::size_t i = 0; i < b.size(); i += 7) {
    p.feed(b.data() + i, std::min<std::size_t>(7, b.size() - i), static_cast<std::int64_t>(i));
    data::Imu s;
    while (p.next(s)) got.push_back(s);
  }
  ASSERT_EQ(static_cast<int>(got.size()), valid);
  EXPECT_EQ(p.counters().frames, static_cast<std::uint64_t>(valid));
  EXPECT_GE(p.counters().corrupt_frames, static_cast<std::uint64_t>(corrupt));
  EXPECT_GT(p.counters().garbage_bytes, 0u);
  // Samples 5, 15, ... (truncated) and 7, 17, ... (bit flip) are missing: 40 lost.
  EXPECT_EQ(p.counters().dropped_samples, 40u);
  int flagged = 0;
  for (const auto& s : got) {
    EXPECT_NE(s.sample_counter % 10, 5u);
    EXPECT_NE(s.sample_counter % 10, 7u);
    EXPECT_NEAR(s.angular_velocity_rad_s[0], M_PI / 180.0, 1e-12);  // nothing corrupt got through
    if (s.status & data::ImuStatus::kSampleMissed) ++flagged;
  }
  EXPECT_EQ(flagged, 40);  // the sample after each gap carries the flag
}

TEST(ImuBridge, BridgeRestartIsNotCountedAsLoss) {
  ImuParser p;
  Bytes b;
  append(b, encode_imu_frame(raw_sample(5000)));
  append(b, encode_imu_frame(raw_sample(0)));
  p.feed(b.data(), b.size(), 0);
  data::Imu s;
  ASSERT_TRUE(p.next(s));
  ASSERT_TRUE(p.next(s));
  EXPECT_EQ(p.counters().dropped_samples, 0u);
  EXPECT_EQ(p.counters().bridge_restarts, 1u);
  EXPECT_TRUE(s.status & data::ImuStatus::kSampleMissed);
}

TEST(ImuBridge, SaturationIsFlagged) {
  ImuRaw r = raw_sample(1);
  r.gyro[2] = 32767;
  ImuParser p;
  const auto f = encode_imu_frame(r);
  p.feed(f.data(), f.size(), 0);
  data::Imu s;
  ASSERT_TRUE(p.next(s));
  EXPECT_TRUE(s.status & data::ImuStatus::kGyroSaturated);
  EXPECT_FALSE(s.status & data::ImuStatus::kAccelSaturated);
}

using V3 = std::array<double, 3>;
V3 rx(const V3& v, double a) {
  return {v[0], std::cos(a) * v[1] - std::sin(a) * v[2], std::sin(a) * v[1] + std::cos(a) * v[2]};
}
V3 ry(const V3& v, double a) {
  return {std::cos(a) * v[0] + std::sin(a) * v[2], v[1], -std::sin(a) * v[0] + std::cos(a) * v[2]};
}

TEST(ImuCalibration, FindsBiasAndMountingTilt) {
  const double g = 9.80665, ref = 0.12;  // the robot sits 0.12 rad forward on its stand
  const V3 f_body{-g * std::sin(ref), 0.0, g * std::cos(ref)};
  // The sensor is mounted rotated: v_imu = Ry(0.07) Rx(-0.04) v_body.
  const V3 f_imu = ry(rx(f_body, -0.04), 0.07);
  const V3 bias{0.011, -0.023, 0.004};
  ImuCalibrationConfig cfg;
  cfg.reference_pitch_rad = ref;
  cfg.window_samples = 1000;
  ImuCalibrator cal(cfg);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.002);
  auto sample = [&](double wobble) {
    data::Imu s;
    for (int i = 0; i < 3; ++i) {
      s.angular_velocity_rad_s[i] = bias[i] + noise(rng) + wobble;
      s.linear_acceleration_m_s2[i] = f_imu[i] + 10 * noise(rng);
    }
    return s;
  };
  // The robot is moved during the first window: rejected.
  bool done = false;
  for (int i = 0; i < 1000; ++i) done = cal.add(sample(0.2 * std::sin(i * 0.05)));
  EXPECT_FALSE(done);
  EXPECT_EQ(cal.windows_rejected(), 1);
  EXPECT_STREQ(cal.rejection_reason(), "moving: gyro spread too large");
  for (int i = 0; i < 1000 && !done; ++i) done = cal.add(sample(0.0));
  ASSERT_TRUE(done);
  const auto& c = cal.calibration();
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(c.gyro_bias_rad_s[i], bias[i], 3e-4);
  // Corrected gravity is the body-frame gravity of the reference pose.
  data::Imu s;
  s.linear_acceleration_m_s2 = f_imu;
  s.angular_velocity_rad_s = bias;
  apply_calibration(c, s);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(s.linear_acceleration_m_s2[i], f_body[i], 5e-3) << i;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(s.angular_velocity_rad_s[i], 0.0, 3e-4);
  // A rotation about the body y axis shows up on the corrected y gyro only.
  s.angular_velocity_rad_s = ry(rx(V3{0, 1.0, 0}, -0.04), 0.07);
  for (int i = 0; i < 3; ++i) s.angular_velocity_rad_s[i] += bias[i];
  apply_calibration(c, s);
  EXPECT_NEAR(s.angular_velocity_rad_s[1], 1.0, 1e-3);
  EXPECT_NEAR(s.angular_velocity_rad_s[0], 0.0, 5e-3);
  data::Imu u;
  apply_calibration(ImuCalibration{}, u);
  EXPECT_TRUE(u.status & data::ImuStatus::kNotCalibrated);
}

TEST(ImuDriver, CalibratesAtStartThenCorrects) {
  ImuCalibrationConfig cfg;
  cfg.window_samples = 500;
  ImuDriver drv(cfg);
  ImuRaw r;
  r.gyro = {30, -12, 4};   // bias only: 0.15, -0.06, 0.02 deg/s
  r.accel = {0, 0, 4000};  // level, 1 g
  int uncalibrated = 0, calibrated = 0;
  for (std::uint32_t i = 0; i < 800; ++i) {
    r.counter = i;
    const auto f = encode_imu_frame(r);
    drv.feed(f.data(), f.size(), 1000 + i);
    data::Imu s;
    while (drv.next(s)) {
      if (s.status & data::ImuStatus::kNotCalibrated) {
        ++uncalibrated;
      } else {
        ++calibrated;
        EXPECT_NEAR(s.angular_velocity_rad_s[0], 0.0, 1e-9);
        EXPECT_NEAR(s.angular_velocity_rad_s[1], 0.0, 1e-9);
        EXPECT_NEAR(s.linear_acceleration_m_s2[2], 9.80665, 1e-6);
      }
    }
  }
  // The sample that completes the 500-sample window is the first calibrated one.
  EXPECT_EQ(uncalibrated, 499);
  EXPECT_EQ(calibrated, 301);
  EXPECT_TRUE(drv.calibrated());
  EXPECT_EQ(drv.last_sample_ns(), 1000 + 799);
  drv.recalibrate();
  EXPECT_FALSE(drv.calibrated());
}

// A pseudo-terminal whose slave end the driver opens by name.
struct Pty {
  Pty() {
    char name[128];
    EXPECT_EQ(openpty(&master, &slave, name, nullptr, nullptr), 0);
    path = name;
    fcntl(master, F_SETFL, fcntl(master, F_GETFL) | O_NONBLOCK);
  }
  ~Pty() {
    close(master);
    close(slave);
  }
  int master = -1, slave = -1;
  std::string path;
};

// Writes `b` into the master while draining the port into `sink`, like a device streaming.
template <class Sink>
void stream(Pty& pty, SerialPort& port, const Bytes& b, Sink sink) {
  std::size_t off = 0;
  std::uint8_t buf[512];
  int idle = 0;
  while (idle < 20) {
    if (off < b.size()) {
      const ssize_t w =
          write(pty.master, b.data() + off, std::min<std::size_t>(256, b.size() - off));
      if (w > 0) off += static_cast<std::size_t>(w);
    }
    port.wait_readable(1'000'000);
    const long r = port.read_some(buf, sizeof(buf));
    ASSERT_GE(r, 0);
    if (r > 0) {
      sink(buf, static_cast<std::size_t>(r));
      idle = 0;
    } else if (off == b.size()) {
      ++idle;
    }
  }
}

TEST(SerialPort, RawModeAndSpeedOnAPty) {
  Pty pty;
  SerialPort port(pty.path, 1000000);
  termios t{};
  ASSERT_EQ(tcgetattr(port.fd(), &t), 0);
  EXPECT_EQ(cfgetispeed(&t), static_cast<speed_t>(B1000000));
  EXPECT_EQ(t.c_lflag & (ICANON | ECHO | ISIG), 0u);
  EXPECT_EQ(t.c_oflag & OPOST, 0u);
  EXPECT_EQ(t.c_cflag & CSIZE, static_cast<tcflag_t>(CS8));
  EXPECT_EQ(t.c_cflag & (PARENB | CSTOPB), 0u);
  // Bytes 0x0D, 0x11 (XON) and 0x03 (^C) pass untouched in raw mode.
  const std::uint8_t special[] = {0x0D, 0x11, 0x03, 0x0A, 0xFF};
  ASSERT_EQ(write(pty.master, special, 5), 5);
  ASSERT_TRUE(port.wait_readable(500'000'000));
  std::uint8_t got[8] = {};
  long n = 0;
  for (int i = 0; i < 50 && n < 5; ++i) {
    n += port.read_some(got + n, sizeof(got) - n);
    if (n < 5) port.wait_readable(10'000'000);
  }
  ASSERT_EQ(n, 5);
  EXPECT_EQ(std::memcmp(got, special, 5), 0);
  EXPECT_EQ(port.read_some(got, sizeof(got)), 0);  // non-blocking when empty
  EXPECT_THROW(SerialPort("/dev/does-not-exist", 115200), std::system_error);
  EXPECT_THROW(SerialPort(pty.path, 12345), std::invalid_argument);
  EXPECT_THROW(SerialPort("/dev/null", 115200), std::system_error);  // not a tty
}

TEST(SerialPort, ImuStreamThroughAPty) {
  Pty pty;
  SerialPort port(pty.path, 1000000);
  int valid = 0, corrupt = 0;
  const Bytes b = damaged_stream(1000, &valid, &corrupt);
  ImuParser p;
  int got = 0;
  std::uint32_t last = 0;
  bool ordered = true;
  stream(pty, port, b, [&](const std::uint8_t* d, std::size_t n) {
    p.feed(d, n, 0);
    data::Imu s;
    while (p.next(s)) {
      if (got > 0 && s.sample_counter <= last) ordered = false;
      last = s.sample_counter;
      ++got;
    }
  });
  EXPECT_EQ(got, valid);
  EXPECT_TRUE(ordered);
  EXPECT_EQ(p.counters().dropped_samples, 200u);
  EXPECT_EQ(p.counters().overflow_bytes, 0u);
}

TEST(Multiflex, FrameLayoutAndCrc) {
  const auto f = encode_multiflex_frame({1000, 2000, 0, 0, 0, 0, 0, 0xFFFF}, 0x83);
  const std::uint8_t head[] = {'M', 'F', 0x03, 0xE8, 0x07, 0xD0};
  EXPECT_EQ(std::memcmp(f.data(), head, 6), 0);
  EXPECT_EQ(f[16], 0xFF);
  EXPECT_EQ(f[17], 0xFF);
  EXPECT_EQ(f[18], 0x83);
  // CRC-8 computed bit by bit here, independent of the table.
  std::uint8_t c = 0;
  for (int i = 0; i < 19; ++i) {
    c ^= f[i];
    for (int k = 0; k < 8; ++k)
      c = static_cast<std::uint8_t>((c & 0x80) ? (c << 1) ^ 0x07 : c << 1);
  }
  EXPECT_EQ(f[19], c);
}

TEST(Multiflex, TwoSensorsMappedAndValidated) {
  TofConfig cfg;
  cfg.channel = {2, 5, -1, -1, -1, -1, -1, -1};
  MultiflexParser p(cfg);
  std::array<std::uint16_t, 8> mm{};
  mm[2] = 850;
  mm[5] = 3000;  // beyond 2 m: not valid
  auto f = encode_multiflex_frame(mm, 0x24);
  p.feed(f.data(), f.size(), 5);
  data::Tof s;
  ASSERT_TRUE(p.next(s));
  EXPECT_FLOAT_EQ(s.distance_m[0], 0.85f);
  EXPECT_EQ(s.valid_mask, 0x01);
  EXPECT_EQ(s.num_sensors, 2);
  mm[5] = 1200;
  f = encode_multiflex_frame(mm, 0x04);  // channel 5 not connected
  p.feed(f.data(), f.size(), 6);
  ASSERT_TRUE(p.next(s));
  EXPECT_EQ(s.valid_mask, 0x01);
  f = encode_multiflex_frame(mm, 0x24);
  p.feed(f.data(), f.size(), 7);
  ASSERT_TRUE(p.next(s));
  EXPECT_EQ(s.valid_mask, 0x03);
  EXPECT_FLOAT_EQ(s.distance_m[1], 1.2f);
  EXPECT_THROW(MultiflexParser(TofConfig{{3, 3, -1, -1, -1, -1, -1, -1}, 0.05, 2.0}),
               std::invalid_argument);
  EXPECT_THROW(MultiflexParser(TofConfig{{0, 1, 2, 3, 4, 5, 6, 0}, 0.05, 2.0}),
               std::invalid_argument);
  EXPECT_THROW(MultiflexParser(TofConfig{{0, -1, 2, 3, 4, 5, 6, 7}, 0.05, 2.0}),
               std::invalid_argument);
}

// The whole mount (config/planner.yaml's order) wired to the board in another order, with one
// position left empty: each position gets its own channel's reading, the empty one none.
TEST(Multiflex, EveryMountPositionFromItsBoardChannel) {
  TofConfig cfg;
  cfg.channel = {3, 6, 0, 7, -1, 1, 2, 5};
  MultiflexParser p(cfg);
  std::array<std::uint16_t, 8> mm{};
  for (int ch = 0; ch < 8; ++ch) mm[ch] = static_cast<std::uint16_t>(100 * (ch + 1));  // 0.1..0.8 m
  mm[4] = 500;                                  // the unused channel reports too: nobody reads it
  const std::uint8_t mask = 0xFF & ~(1u << 2);  // channel 2 (position 6) not reporting
  auto f = encode_multiflex_frame(mm, mask);
  p.feed(f.data(), f.size(), 9);
  data::Tof s;
  ASSERT_TRUE(p.next(s));
  EXPECT_EQ(s.num_sensors, 8);
  for (int k = 0; k < 8; ++k) {
    const int ch = cfg.channel[static_cast<std::size_t>(k)];
    const bool valid = (s.valid_mask >> k & 1) != 0;
    if (ch < 0) {
      EXPECT_FALSE(valid) << "position " << k << " has no sensor";
      EXPECT_FLOAT_EQ(s.distance_m[k], 0.0f) << "position " << k;
      continue;
    }
    EXPECT_FLOAT_EQ(s.distance_m[k], 0.1f * static_cast<float>(ch + 1)) << "position " << k;
    EXPECT_EQ(valid, ch != 2) << "position " << k;
  }
  // Fitted up to position 5 only: the count ends there.
  cfg.channel = {3, 6, 0, -1, -1, 1, -1, -1};
  MultiflexParser q(cfg);
  q.feed(f.data(), f.size(), 10);
  ASSERT_TRUE(q.next(s));
  EXPECT_EQ(s.num_sensors, 6);
  EXPECT_EQ(s.valid_mask, 0b100111);
}

TEST(Multiflex, StreamWithDamageThroughAPty) {
  Pty pty;
  SerialPort port(pty.path, 115200);
  Bytes b;
  int valid = 0;
  for (int i = 0; i < 300; ++i) {
    std::array<std::uint16_t, 8> mm{};
    mm[0] = static_cast<std::uint16_t>(100 + i);
    mm[1] = static_cast<std::uint16_t>(1900 - i);
    auto f = encode_multiflex_frame(mm, 0x03);
    if (i % 7 == 1) {
      const char junk[] = "MFMxF\r\n";  // text and false headers
      b.insert(b.end(), junk, junk + 7);
    }
    if (i % 11 == 4) {
      b.insert(b.end(), f.begin(), f.begin() + 12);  // truncated
      continue;
    }
    if (i % 13 == 6)
      f[9] ^= 0x01;  // bad CRC
    else
      ++valid;
    b.insert(b.end(), f.begin(), f.end());
  }
  MultiflexParser p;
  int got = 0;
  bool consistent = true;
  stream(pty, port, b, [&](const std::uint8_t* d, std::size_t n) {
    p.feed(d, n, 0);
    data::Tof s;
    while (p.next(s)) {
      ++got;
      // Each valid frame satisfies mm[0] + mm[1] == 2000: nothing corrupt got through.
      consistent = consistent && p.raw_mm()[0] + p.raw_mm()[1] == 2000;
    }
  });
  EXPECT_EQ(got, valid);
  EXPECT_TRUE(consistent);
  EXPECT_GT(p.counters().corrupt_frames, 0u);
  EXPECT_GT(p.counters().garbage_bytes, 0u);
}

TEST(SerialConfig, LoadsAndNamesErrors) {
  using ascento::params::ConfigError;
  using ascento::params::Tree;
  const auto t = Tree::from_string(
      "imu:\n  device: /dev/ttyACM0\n  calibration_reference_pitch_rad: 0.1\n"
      "tof:\n  channels: [0, 4, -1, -1, -1, -1, -1, -1]\n",
      "s.yaml");
  const auto imu = load_imu_config(t.section("imu"));
  EXPECT_EQ(imu.device, "/dev/ttyACM0");
  EXPECT_EQ(imu.baud, 1000000);
  EXPECT_DOUBLE_EQ(imu.calibration.reference_pitch_rad, 0.1);
  EXPECT_EQ(load_tof_config(t.section("tof")).tof.channel[1], 4);
  const auto bad = Tree::from_string(
      "imu:\n  baud: 1234\ntof:\n  channels: [2, 2, -1, -1, -1, -1, -1, -1]\n", "s.yaml");
  try {
    load_imu_config(bad.section("imu"));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("s.yaml:2: imu.baud"), std::string::npos) << e.what();
  }
  EXPECT_THROW(load_tof_config(bad.section("tof")), ConfigError);
}

TEST(SerialConfig, BadValuesAndKeysAcrossOthersAreNamedAtTheirLine) {
  using ascento::hardware::loader_test::expect_refusals;
  expect_refusals(
      load_tof_config, "s.yaml", "tof",
      {{"tof:\n  channels: [2, 1, 3, 4, 5, 6, 7, 2]\n",
        "s.yaml:2: tof.channels: board channel 2 is given to sensors 0 and 7"},
       {"tof:\n  channels: [0, -1, 2, 3, 4, 5, 6, 7]\n",
        "s.yaml:2: tof.channels: sensors 0 and 1 (the jump's forward pair) must be fitted (got -1 "
        "at [1])"},
       {"tof:\n  channels: [0, 8, 2, 3, 4, 5, 6, 7]\n",
        "s.yaml:2: tof.channels[1]: must be in [-1, 7] (got 8)"},
       {"tof:\n  channels: [0, 1]\n", "s.yaml:2: tof.channels: expected a sequence of 8 values"},
       {"tof:\n  channels: [0, 1, 2, 3, 4, 5, 6, 7]\n  min_range_m: 3\n",
        "s.yaml:2: tof.max_range_m: must exceed min_range_m"},
       {"tof:\n  channels: [0, 1, 2, 3, 4, 5, 6, 7]\n  device: tty0\n",
        "s.yaml:3: tof.device: expected an absolute device path, got 'tty0'"}});
  expect_refusals(load_imu_config, "s.yaml", "imu",
                  {{"imu:\n  calibration_max_tilt_rad: 2\n",
                    "s.yaml:2: imu.calibration_max_tilt_rad: must be in [0, 1.6] (got 2)"},
                   {"imu:\n  calibration_sample: 2000\n",
                    "s.yaml:2: imu.calibration_sample: unknown key (misspelt?)"}});
}

}  // namespace
