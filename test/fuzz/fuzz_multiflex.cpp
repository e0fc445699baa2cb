// The TeraRanger Multiflex serial stream (hardware/serial/multiflex.hpp): arbitrary bytes in
// reads of arbitrary sizes, through a board wiring read from the input too.
// Input: a wiring byte, then reads (a length byte 0..63 and its bytes).
// Invariants: every valid distance is finite and inside the configured range; invalid ones are
// not flagged valid; no more frames than the bytes allow.
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "ascento/hardware/serial/multiflex.hpp"
#include "fuzz_input.hpp"

using namespace ascento::hardware::serial;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ascento::fuzz::Input in(data, size);
  TofConfig config;
  // Some inputs drop the fitting of mount positions 2..7 (the jump's pair stays fitted).
  const std::uint8_t fitted = in.byte();
  for (int k = 2; k < 8; ++k)
    if (!(fitted & (1 << k))) config.channel[k] = kTofNotFitted;
  MultiflexParser parser(config);
  std::int64_t t = 0;
  ascento::data::Tof s;
  while (!in.empty()) {
    const std::string chunk = in.bytes(in.byte() % 64);
    t += 1'736'000;  // 20 bytes at 115200 baud
    parser.feed(reinterpret_cast<const std::uint8_t*>(chunk.data()), chunk.size(), t);
    while (parser.next(s)) {
      for (int k = 0; k < 8; ++k) {
        if (!(s.valid_mask & (1 << k))) continue;
        const float d = s.distance_m[k];
        ASCENTO_FUZZ_CHECK(std::isfinite(d) && d >= config.min_range_m && d <= config.max_range_m,
                           "mount %d valid at %g m", k, static_cast<double>(d));
        ASCENTO_FUZZ_CHECK(config.channel[k] != kTofNotFitted, "unfitted mount %d valid", k);
      }
    }
  }
  ASCENTO_FUZZ_CHECK(parser.counters().frames * kMultiflexFrameSize <= size,
                     "%llu frames from %zu bytes",
                     static_cast<unsigned long long>(parser.counters().frames), size);
  return 0;
}
