// CAN frames as the protocol cores see them, a fixed-capacity frame queue (the cyclic path does
// not allocate), and the bit-level frame length used for bus-load budgets.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <initializer_list>

namespace ascento::hardware::can {

// One classic CAN 2.0 data frame. `id` is 11 bits (0..0x7FF) unless `extended` (29 bits).
struct Frame {
  std::uint32_t id = 0;
  std::uint8_t len = 0;  // data length code, 0..8
  bool extended = false;
  bool rtr = false;
  std::array<std::uint8_t, 8> data{};

  friend bool operator==(const Frame&, const Frame&) = default;
};

// A received frame with its receive stamp [ns, CLOCK_MONOTONIC on hardware, test time in fakes].
struct StampedFrame {
  Frame frame;
  std::int64_t stamp_ns = 0;
};

// Builds a standard frame from an id and up to 8 bytes (extra bytes are ignored).
Frame make_frame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) noexcept;

// A bounded queue of outgoing frames. push() returns false (and counts an overflow) when full;
// nothing allocates after construction.
template <std::size_t N>
class FrameQueue {
 public:
  bool push(const Frame& f) noexcept {
    if (size_ == N) {
      ++overflows_;
      return false;
    }
    frames_[size_++] = f;
    return true;
  }
  void clear() noexcept { size_ = 0; }
  std::size_t size() const noexcept { return size_; }
  bool empty() const noexcept { return size_ == 0; }
  const Frame& operator[](std::size_t i) const noexcept { return frames_[i]; }
  const Frame* begin() const noexcept { return frames_.data(); }
  const Frame* end() const noexcept { return frames_.data() + size_; }
  std::uint64_t overflows() const noexcept { return overflows_; }

 private:
  std::array<Frame, N> frames_{};
  std::size_t size_ = 0;
  std::uint64_t overflows_ = 0;
};

// Capacity of the queue the drivers fill per call; a bring-up step or a cycle needs far fewer.
inline constexpr std::size_t kOutCapacity = 32;
using OutQueue = FrameQueue<kOutCapacity>;

// Bits a frame occupies on the wire including the 3-bit interframe space. `worst_case_bits`
// adds the maximum number of stuff bits (one per 4 bits after the first, over SOF..CRC);
// `nominal_bits` adds none. Standard frame: 47 + 8n nominal, extended: 67 + 8n.
int nominal_bits(const Frame& f) noexcept;
int worst_case_bits(const Frame& f) noexcept;

}  // namespace ascento::hardware::can
