#include "ascento/hardware/serial/crc.hpp"

#include <array>

namespace ascento::hardware::serial {

namespace {
// Tables built at compile time: the streams run at 27 kB/s, a bitwise CRC would do too, but the
// table keeps the per-frame cost flat.
constexpr std::array<std::uint16_t, 256> make16() {
  std::array<std::uint16_t, 256> t{};
  for (int i = 0; i < 256; ++i) {
    std::uint16_t c = static_cast<std::uint16_t>(i << 8);
    for (int b = 0; b < 8; ++b)
      c = static_cast<std::uint16_t>((c & 0x8000) ? (c << 1) ^ 0x1021 : (c << 1));
    t[i] = c;
  }
  return t;
}
constexpr std::array<std::uint8_t, 256> make8() {
  std::array<std::uint8_t, 256> t{};
  for (int i = 0; i < 256; ++i) {
    std::uint8_t c = static_cast<std::uint8_t>(i);
    for (int b = 0; b < 8; ++b)
      c = static_cast<std::uint8_t>((c & 0x80) ? (c << 1) ^ 0x07 : (c << 1));
    t[i] = c;
  }
  return t;
}
constexpr auto kTable16 = make16();
constexpr auto kTable8 = make8();
}  // namespace

std::uint16_t crc16_ccitt(const std::uint8_t* data, std::size_t n) noexcept {
  std::uint16_t c = 0xFFFF;
  for (std::size_t i = 0; i < n; ++i)
    c = static_cast<std::uint16_t>((c << 8) ^ kTable16[((c >> 8) ^ data[i]) & 0xFF]);
  return c;
}

std::uint8_t crc8(const std::uint8_t* data, std::size_t n) noexcept {
  std::uint8_t c = 0;
  for (std::size_t i = 0; i < n; ++i) c = kTable8[c ^ data[i]];
  return c;
}

}  // namespace ascento::hardware::serial
