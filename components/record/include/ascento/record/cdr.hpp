// CDR (XCDR version 1, plain CDR as Fast DDS 2.9 writes FINAL types) decoding and encoding driven
// by an IDL schema (idl.hpp), to and from YAML. Pure: no DDS.
//
// Wire format: a 4-byte encapsulation header (0x00 0x01 = CDR little endian, 0x00 0x00 = CDR big
// endian, then two option bytes), then the members in declaration order, each primitive aligned
// to its size (1, 2, 4, 8) counted from the first byte after the header; booleans are one byte;
// strings are a uint32 length including the terminating NUL, the characters and the NUL; fixed
// arrays are their elements back to back; nested structs add no padding of their own.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "ascento/idl/parser.hpp"

namespace ascento::cdr {

// Decoding or encoding failed; the message names the field path ("header.stamp_ns",
// "wheels[1].torque_nm") and the byte offset or YAML value at fault.
class CdrError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr std::uint8_t kCdrBe = 0x00;  // encapsulation kind byte [1] (byte [0] is 0)
inline constexpr std::uint8_t kCdrLe = 0x01;

// Decodes one serialized sample (encapsulation header included) of type `s` into a YAML map
// (members in declaration order; arrays as sequences; integers as integers, uint8/int8 as
// numbers, booleans as true/false, char as a one-character string). Trailing bytes are allowed
// (DDS pads payloads to 4 bytes). Throws CdrError on an unknown encapsulation, a payload shorter
// than the type needs, a string without its NUL or over its bound.
YAML::Node decode(const idl::Struct& s, std::span<const std::byte> payload);

// Encodes `value` (a YAML map) as a sample of type `s`, little endian, with its encapsulation
// header. Members missing from `value` are zero (empty strings). Throws CdrError naming the path
// of an unknown member, a value of the wrong kind or out of the member type's range, an array of
// the wrong length, a string over its bound.
std::vector<std::byte> encode(const idl::Struct& s, const YAML::Node& value);

// YAML text of a decoded sample: block mappings, flow-style arrays of scalars.
std::string to_yaml_text(const YAML::Node& decoded);

// The Header every message starts with (idl/header.idl: int64 stamp_ns, uint32 seq, uint32
// source_id), read straight from a payload without decoding the rest. nullopt if the payload is
// shorter than 20 bytes or its encapsulation is neither CDR_LE nor CDR_BE.
struct HeaderFields {
  std::int64_t stamp_ns = 0;
  std::uint32_t seq = 0;
  std::uint32_t source_id = 0;
};
std::optional<HeaderFields> read_header(std::span<const std::byte> payload);

}  // namespace ascento::cdr
