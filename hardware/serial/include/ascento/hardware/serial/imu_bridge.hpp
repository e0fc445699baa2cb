// The IMU serial protocol: the microcontroller bridge reads the ADIS16460 over SPI at 1 kHz and
// sends each sample as one frame (little-endian):
//
//   offset size  field
//   0      2     sync 0xA5 0x5A
//   2      1     payload length, 22
//   3      4     sample counter (uint32, +1 per sample, wraps)
//   7      6     gyro x, y, z        int16, 0.005 deg/s per LSB (ADIS16460 X/Y/Z_GYRO_OUT)
//   13     6     accel x, y, z       int16, 0.25 mg per LSB    (X/Y/Z_ACCL_OUT)
//   19     2     temperature         int16, 0.05 degC per LSB, 0 = 25 degC (TEMP_OUT)
//   21     2     DIAG_STAT           uint16, the sensor's diagnostic register
//   23     2     bridge flags        uint16: bit0 gyro saturated, bit1 accel saturated,
//                                    bit2 self-test failed (bridge's own checks)
//   25     2     CRC-16/CCITT-FALSE over bytes 2..24 (length and payload)
//
// 27 bytes per sample: 270 kbit/s at 1 kHz with 8N1, so the line runs at 1 Mbaud (exact on the
// 16 MHz AVR of the bridge). The parser resynchronises on the sync bytes after garbage, a bad
// checksum or a truncated frame, and counts what it dropped.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "ascento/data/sensors.hpp"
#include "ascento/hardware/serial/byte_buffer.hpp"

namespace ascento::hardware::serial {

inline constexpr std::size_t kImuFrameSize = 27;
inline constexpr std::uint8_t kImuPayloadSize = 22;

// Raw register values of one sample, as the bridge sends them.
struct ImuRaw {
  std::uint32_t counter = 0;
  std::array<std::int16_t, 3> gyro{};
  std::array<std::int16_t, 3> accel{};
  std::int16_t temperature = 0;
  std::uint16_t diag_stat = 0;
  std::uint16_t flags = 0;
};

// Encodes one frame (bridge side; emulator and tests).
std::array<std::uint8_t, kImuFrameSize> encode_imu_frame(const ImuRaw& r) noexcept;

struct ImuParserCounters {
  std::uint64_t frames = 0;           // valid frames
  std::uint64_t corrupt_frames = 0;   // bad checksum or impossible length (includes truncated)
  std::uint64_t garbage_bytes = 0;    // bytes skipped while looking for a sync
  std::uint64_t dropped_samples = 0;  // gaps in the bridge's sample counter
  std::uint64_t overflow_bytes = 0;   // bytes that did not fit the buffer
  std::uint64_t bridge_restarts = 0;  // the counter went backwards (bridge reset)
};

// A decoded sample in SI units, sensor frame (calibration not applied), header.stamp_ns =
// `stamp_ns`; status carries data::ImuStatus bits.
data::Imu decode_imu(const ImuRaw& r, std::int64_t stamp_ns) noexcept;

class ImuParser {
 public:
  // Appends received bytes, read at `stamp_ns`.
  void feed(const std::uint8_t* data, std::size_t n, std::int64_t stamp_ns) noexcept;
  // Takes the next valid sample, if a complete one is buffered: header.stamp_ns is the time the
  // frame's last byte was read; a gap in the bridge's counter sets data::ImuStatus::kSampleMissed.
  bool next(data::Imu& out) noexcept;
  const ImuParserCounters& counters() const noexcept { return counters_; }

 private:
  ByteBuffer<4096> buf_;
  std::int64_t stamp_ns_ = 0;
  bool have_counter_ = false;
  std::uint32_t last_counter_ = 0;
  ImuParserCounters counters_;
};

}  // namespace ascento::hardware::serial
