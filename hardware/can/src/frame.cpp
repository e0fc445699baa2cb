#include "ascento/hardware/can/frame.hpp"

#include <iterator>

#include "ascento/hardware/can/bus.hpp"

namespace ascento::hardware::can {

Frame make_frame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) noexcept {
  Frame f;
  f.id = id;
  for (std::uint8_t b : bytes) {
    if (f.len == 8) break;
    f.data[f.len++] = b;
  }
  return f;
}

namespace {
int data_bits(const Frame& f) noexcept { return f.rtr ? 0 : 8 * (f.len > 8 ? 8 : f.len); }
// SOF..end of CRC sequence: the part of the frame subject to bit stuffing.
int stuffed_region_bits(const Frame& f) noexcept { return (f.extended ? 54 : 34) + data_bits(f); }
}  // namespace

int nominal_bits(const Frame& f) noexcept {
  // CRC delimiter, ACK slot and delimiter, 7-bit EOF and 3-bit intermission follow the CRC.
  return stuffed_region_bits(f) + 13;
}

int worst_case_bits(const Frame& f) noexcept {
  // After the first bit, every run of 4 equal bits can be followed by a stuff bit whose value
  // starts the next run: at most (n - 1) / 4 stuff bits over n stuffed bits.
  const int n = stuffed_region_bits(f);
  return nominal_bits(f) + (n - 1) / 4;
}

// What to_string returns, indexed by the enumerator (BusState::kErrorActive = 0).
constexpr const char* kBusStateNames[] = {"error-active", "error-warning", "error-passive",
                                          "bus-off", "down"};
static_assert(std::size(kBusStateNames) == static_cast<std::size_t>(BusState::kDown) + 1);

const char* to_string(BusState s) noexcept {
  const auto i = static_cast<std::size_t>(s);
  return i < std::size(kBusStateNames) ? kBusStateNames[i] : "?";
}

}  // namespace ascento::hardware::can
