// Checksums of the serial protocols.
#pragma once

#include <cstddef>
#include <cstdint>

namespace ascento::hardware::serial {

// CRC-16/CCITT-FALSE: polynomial 0x1021, initial value 0xFFFF, no reflection, no final xor.
// Check value: crc16_ccitt("123456789") == 0x29B1.
std::uint16_t crc16_ccitt(const std::uint8_t* data, std::size_t n) noexcept;

// CRC-8 with polynomial 0x07, initial value 0x00, no reflection (the TeraRanger frames' CRC).
// Check value: crc8("123456789") == 0xF4.
std::uint8_t crc8(const std::uint8_t* data, std::size_t n) noexcept;

}  // namespace ascento::hardware::serial
