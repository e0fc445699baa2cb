// TeraRanger Multiflex serial stream (115200 baud 8N1, binary output mode). Each frame is 20
// bytes: 'M' 'F', eight distances as uint16 big-endian [mm] (channel 0 first), a mask byte
// (bit i set: sensor i connected and reporting), and a CRC-8 (polynomial 0x07, initial 0) over
// the 19 bytes before it. `tof` carries the sensors in the order of the robot's mount
// (config/planner.yaml and config/sim.yaml `tof.sensors`): [0] and [1] the forward pair beside
// the wheels that the jump reads, [2] to [7] the level ones the planner maps with. Which board
// channel feeds which mount position is the wiring's (hardware.yaml `tof.channels`).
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

inline constexpr int kTofNotFitted = -1;

struct TofConfig {
  // The board channel (0..7) of each mount position, kTofNotFitted where none is fitted; [0] and
  // [1] (the jump's pair) must be fitted; fitted channels distinct.
  std::array<int, 8> channel{0, 1, 2, 3, 4, 5, 6, 7};
  double min_range_m = 0.05;  // readings outside [min, max] are not valid
  double max_range_m = 2.0;
};

struct TofParserCounters {
  std::uint64_t frames = 0, corrupt_frames = 0, garbage_bytes = 0, overflow_bytes = 0;
};

class MultiflexParser {
 public:
  explicit MultiflexParser(const TofConfig& c = {});  // throws std::invalid_argument
  void feed(const std::uint8_t* data, std::size_t n, std::int64_t stamp_ns) noexcept;
  // Takes the next valid frame: header.stamp_ns = the read's stamp, distance_m[k] of mount
  // position k from its configured channel, num_sensors = the last fitted position + 1,
  // valid_mask bit k for a fitted sensor reporting a reading in range.
  bool next(data::Tof& out) noexcept;
  const TofParserCounters& counters() const noexcept { return counters_; }
  // The raw distances [mm] and mask of the last valid frame (all eight channels).
  const std::array<std::uint16_t, 8>& raw_mm() const noexcept { return raw_; }
  std::uint8_t raw_mask() const noexcept { return raw_mask_; }

 private:
  TofConfig c_;
  int sensors_ = 0;  // the last fitted mount position + 1
  ByteBuffer<1024> buf_;
  std::int64_t stamp_ns_ = 0;
  std::array<std::uint16_t, 8> raw_{};
  std::uint8_t raw_mask_ = 0;
  TofParserCounters counters_;
};

}  // namespace ascento::hardware::serial
