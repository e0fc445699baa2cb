#include "ascento/hardware/serial/multiflex.hpp"

#include <stdexcept>

#include "ascento/hardware/serial/crc.hpp"

namespace ascento::hardware::serial {

std::array<std::uint8_t, kMultiflexFrameSize> encode_multiflex_frame(
    const std::array<std::uint16_t, 8>& mm, std::uint8_t mask) noexcept {
  std::array<std::uint8_t, kMultiflexFrameSize> f{};
  f[0] = 'M';
  f[1] = 'F';
  for (int i = 0; i < 8; ++i) {
    f[2 + 2 * i] = static_cast<std::uint8_t>(mm[i] >> 8);
    f[3 + 2 * i] = static_cast<std::uint8_t>(mm[i]);
  }
  f[18] = mask;
  f[19] = crc8(f.data(), 19);
  return f;
}

MultiflexParser::MultiflexParser(const TofConfig& c) : c_(c) {
  std::uint8_t used = 0;
  for (std::size_t k = 0; k < c.channel.size(); ++k) {
    const int ch = c.channel[k];
    if (ch == kTofNotFitted) {
      if (k < 2) throw std::invalid_argument("tof: sensors 0 and 1 (the jump's) must be fitted");
      continue;
    }
    if (ch < 0 || ch > 7) throw std::invalid_argument("tof: channel must be 0..7 or -1");
    if (used >> ch & 1) throw std::invalid_argument("tof: a board channel is listed twice");
    used = static_cast<std::uint8_t>(used | 1u << ch);
    sensors_ = static_cast<int>(k) + 1;
  }
  if (!(c.min_range_m >= 0 && c.min_range_m < c.max_range_m && c.max_range_m <= 65.0))
    throw std::invalid_argument("tof: need 0 <= min_range_m < max_range_m <= 65");
}

void MultiflexParser::feed(const std::uint8_t* data, std::size_t n,
                           std::int64_t stamp_ns) noexcept {
  counters_.overflow_bytes += n - buf_.append(data, n);
  stamp_ns_ = stamp_ns;
}

bool MultiflexParser::next(data::Tof& out) noexcept {
  for (;;) {
    if (const std::size_t skipped = buf_.skip_to_sync('M', 'F')) {
      counters_.garbage_bytes += skipped;
      continue;
    }
    const std::uint8_t* p = buf_.data();
    const std::size_t n = buf_.size();
    if (n < kMultiflexFrameSize) return false;
    if (crc8(p, 19) != p[19]) {
      ++counters_.corrupt_frames;
      buf_.consume(1);  // resume the search inside the bad frame
      continue;
    }
    for (int i = 0; i < 8; ++i)
      raw_[i] = static_cast<std::uint16_t>((p[2 + 2 * i] << 8) | p[3 + 2 * i]);
    raw_mask_ = p[18];
    buf_.consume(kMultiflexFrameSize);
    ++counters_.frames;
    out = data::Tof{};
    out.header.stamp_ns = stamp_ns_;
    out.num_sensors = static_cast<std::uint8_t>(sensors_);
    for (int k = 0; k < sensors_; ++k) {
      const int ch = c_.channel[k];
      if (ch == kTofNotFitted) continue;
      const double d = raw_[ch] * 1e-3;
      out.distance_m[k] = static_cast<float>(d);
      if ((raw_mask_ >> ch & 1) && d >= c_.min_range_m && d <= c_.max_range_m) {
        out.valid_mask |= static_cast<std::uint8_t>(1u << k);
      }
    }
    return true;
  }
}

}  // namespace ascento::hardware::serial
