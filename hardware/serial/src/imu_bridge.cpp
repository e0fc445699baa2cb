#include "ascento/hardware/serial/imu_bridge.hpp"

#include <cmath>

#include "ascento/hardware/serial/crc.hpp"

namespace ascento::hardware::serial {

namespace {
constexpr double kGyroLsbRadS = 0.005 * M_PI / 180.0;
constexpr double kAccelLsbMs2 = 0.25e-3 * 9.80665;
constexpr double kTempLsbC = 0.05;

void put16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
std::uint16_t get16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
}  // namespace

std::array<std::uint8_t, kImuFrameSize> encode_imu_frame(const ImuRaw& r) noexcept {
  std::array<std::uint8_t, kImuFrameSize> f{};
  f[0] = 0xA5;
  f[1] = 0x5A;
  f[2] = kImuPayloadSize;
  for (int i = 0; i < 4; ++i) f[3 + i] = static_cast<std::uint8_t>(r.counter >> (8 * i));
  for (int i = 0; i < 3; ++i) put16(&f[7 + 2 * i], static_cast<std::uint16_t>(r.gyro[i]));
  for (int i = 0; i < 3; ++i) put16(&f[13 + 2 * i], static_cast<std::uint16_t>(r.accel[i]));
  put16(&f[19], static_cast<std::uint16_t>(r.temperature));
  put16(&f[21], r.diag_stat);
  put16(&f[23], r.flags);
  put16(&f[25], crc16_ccitt(&f[2], 23));
  return f;
}

data::Imu decode_imu(const ImuRaw& r, std::int64_t stamp_ns) noexcept {
  data::Imu s;
  s.header.stamp_ns = stamp_ns;
  for (int i = 0; i < 3; ++i) {
    s.angular_velocity_rad_s[i] = r.gyro[i] * kGyroLsbRadS;
    s.linear_acceleration_m_s2[i] = r.accel[i] * kAccelLsbMs2;
  }
  s.temperature_c = 25.0 + r.temperature * kTempLsbC;
  s.sample_counter = r.counter;
  if (r.flags & 1) s.status |= data::ImuStatus::kGyroSaturated;
  if (r.flags & 2) s.status |= data::ImuStatus::kAccelSaturated;
  if (r.flags & 4) s.status |= data::ImuStatus::kSelfTestFailed;
  // Saturated raw values mean the same, whatever the bridge says.
  for (int i = 0; i < 3; ++i) {
    if (r.gyro[i] == 32767 || r.gyro[i] == -32768) s.status |= data::ImuStatus::kGyroSaturated;
    if (r.accel[i] == 32767 || r.accel[i] == -32768) s.status |= data::ImuStatus::kAccelSaturated;
  }
  return s;
}

void ImuParser::feed(const std::uint8_t* data, std::size_t n, std::int64_t stamp_ns) noexcept {
  const std::size_t taken = buf_.append(data, n);
  counters_.overflow_bytes += n - taken;
  stamp_ns_ = stamp_ns;
}

bool ImuParser::next(data::Imu& out) noexcept {
  for (;;) {
    if (const std::size_t skipped = buf_.skip_to_sync(0xA5, 0x5A)) {
      counters_.garbage_bytes += skipped;
      continue;
    }
    const std::uint8_t* p = buf_.data();
    const std::size_t n = buf_.size();
    if (n < 3) return false;
    if (p[2] != kImuPayloadSize) {
      ++counters_.corrupt_frames;
      buf_.consume(1);  // not a frame start after all: search from the next byte
      continue;
    }
    if (n < kImuFrameSize) return false;
    if (crc16_ccitt(p + 2, 23) != get16(p + 25)) {
      // A corrupt or truncated frame: the next frame's sync may lie inside it, so resume the
      // search one byte on rather than skipping the whole length.
      ++counters_.corrupt_frames;
      buf_.consume(1);
      continue;
    }
    ImuRaw r;
    r.counter = static_cast<std::uint32_t>(p[3] | (p[4] << 8) | (p[5] << 16) |
                                           (static_cast<std::uint32_t>(p[6]) << 24));
    for (int i = 0; i < 3; ++i) r.gyro[i] = static_cast<std::int16_t>(get16(p + 7 + 2 * i));
    for (int i = 0; i < 3; ++i) r.accel[i] = static_cast<std::int16_t>(get16(p + 13 + 2 * i));
    r.temperature = static_cast<std::int16_t>(get16(p + 19));
    r.diag_stat = get16(p + 21);
    r.flags = get16(p + 23);
    buf_.consume(kImuFrameSize);
    ++counters_.frames;
    out = decode_imu(r, stamp_ns_);
    if (have_counter_ && r.counter != last_counter_ + 1) {
      const std::uint32_t gap = r.counter - last_counter_ - 1;
      // A counter that went backwards (or leapt by more than a minute of samples) means the
      // bridge restarted, not that millions of samples were lost.
      if (gap > 60000) {
        ++counters_.bridge_restarts;
      } else {
        counters_.dropped_samples += gap;
      }
      out.status |= data::ImuStatus::kSampleMissed;
    }
    have_counter_ = true;
    last_counter_ = r.counter;
    return true;
  }
}

}  // namespace ascento::hardware::serial
