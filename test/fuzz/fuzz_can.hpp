// CAN frames read from a fuzz input, and the replies of emulated devices corrupted on the way,
// for the CAN drivers' targets (fuzz_epos4.cpp, fuzz_hips.cpp).
#pragma once

#include <cstdint>
#include <initializer_list>

#include "ascento/hardware/can/frame.hpp"
#include "fuzz_input.hpp"

namespace ascento::fuzz {

// A frame: mostly on one of the devices' own function codes (`bases` + a node id under
// `node_mask`), sometimes any standard id; any length code, RTR flag and data.
inline hardware::can::Frame take_frame(Input& in, std::initializer_list<std::uint32_t> bases,
                                       std::uint32_t node_mask) {
  hardware::can::Frame f;
  const std::uint8_t kind = in.byte();
  const std::uint16_t raw = in.take<std::uint16_t>();
  const std::size_t pick = kind % 8;
  if (pick < bases.size())
    f.id = *(bases.begin() + pick) + (raw & node_mask);
  else
    f.id = raw & 0x7FF;
  f.len = in.byte() % 9;
  f.rtr = (kind & 0x80) != 0;
  for (auto& b : f.data) b = in.byte();
  return f;
}

// Flips a byte in each of the next `count` device frames that carry data.
struct Corruption {
  int count = 0;
  std::uint8_t mask = 0;
  void arm(Input& in) {
    count = 1 + in.byte() % 4;
    mask = in.byte();
  }
  hardware::can::Frame apply(hardware::can::Frame f) {
    if (count > 0 && f.len > 0) {
      --count;
      f.data[mask % f.len] ^= static_cast<std::uint8_t>(mask | 1);
    }
    return f;
  }
};

}  // namespace ascento::fuzz
