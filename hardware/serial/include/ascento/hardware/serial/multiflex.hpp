// TeraRanger Multiflex serial stream (115200 baud 8N1, binary output mode). Each frame is 20
// bytes: 'M' 'F', eight distances as uint16 big-endian [mm] (channel 0 first), a mask byte
// (bit i set: sensor i connected and reporting), and a CRC-8 (polynomial 0x07, initial 0) over
// the 19 bytes before it. The robot uses two of the eight channels: the two forward-looking
// sensors beside the wheels, published as [0] left and [1] right.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "ascento/data/sensors.hpp"
#include "ascento/hardware/serial/byte_buffer.hpp"

namespace ascento::hardware::serial {

inline constexpr std::size_t kMultiflexFrameSize = 20;

std::array<std::uint8_t, kMultiflexFrameSize> encode_multiflex_frame(
    const std::array<std::uint16_t, 8>& mm, std::uint8_t mask) noexcept;

struct TofConfig {
  std::array<int, 2> channel{0, 1};  // board channels of the [left, right] sensors, 0..7, distinct
  double min_range_m = 0.05;         // readings outside [min, max] are not valid
  double max_range_m = 2.0;
};

struct TofParserCounters {
  std::uint64_t frames = 0, corrupt_frames = 0, garbage_bytes = 0, overflow_bytes = 0;
};

class MultiflexParser {
 public:
  explicit MultiflexParser(const TofConfig& c = {});  // throws std::invalid_argument
  void feed(const std::uint8_t* data, std::size_t n, std::int64_t stamp_ns) noexcept;
  // Takes the next valid frame: header.stamp_ns = the read's stamp, [0] left and [1] right of the
  // configured channels, num_sensors = 2, valid_mask bit i for a valid reading in range.
  bool next(data::Tof& out) noexcept;
  const TofParserCounters& counters() const noexcept { return counters_; }
  // The raw distances [mm] and mask of the last valid frame (all eight channels).
  const std::array<std::uint16_t, 8>& raw_mm() const noexcept { return raw_; }
  std::uint8_t raw_mask() const noexcept { return raw_mask_; }

 private:
  TofConfig c_;
  ByteBuffer<1024> buf_;
  std::int64_t stamp_ns_ = 0;
  std::array<std::uint16_t, 8> raw_{};
  std::uint8_t raw_mask_ = 0;
  TofParserCounters counters_;
};

}  // namespace ascento::hardware::serial
