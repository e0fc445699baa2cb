// What the generated message layer (ascento/data/*.hpp, from idl/*.idl by ascento_msggen) builds
// on: a bounded string that never allocates, field descriptions for visitors, and the traits every
// generated struct and constant group specialises. No DDS, no Fast CDR: cores include this.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <type_traits>

namespace ascento::data {

// IDL `string<N>`: at most N characters, stored inline; assigning a longer text keeps its first N.
template <std::size_t N>
class BoundedString {
 public:
  static constexpr std::size_t kCapacity = N;

  constexpr BoundedString() = default;
  constexpr BoundedString(std::string_view s) { assign(s); }  // NOLINT: implicit like std::string
  constexpr BoundedString& operator=(std::string_view s) {
    assign(s);
    return *this;
  }
  constexpr void assign(std::string_view s) {
    size_ = std::min(s.size(), N);
    std::copy_n(s.data(), size_, chars_.data());
    chars_[size_] = '\0';
  }
  constexpr void clear() { assign({}); }
  constexpr std::string_view view() const { return {chars_.data(), size_}; }
  constexpr const char* c_str() const { return chars_.data(); }
  constexpr std::size_t size() const { return size_; }
  constexpr bool empty() const { return size_ == 0; }
  constexpr operator std::string_view() const { return view(); }  // NOLINT: reads like a string
  constexpr bool operator==(const BoundedString& o) const { return view() == o.view(); }
  constexpr bool operator==(std::string_view o) const { return view() == o; }

 private:
  std::array<char, N + 1> chars_{};
  std::size_t size_ = 0;
};

// What a member's type is, for code that walks messages with for_each_field (JSON, the interop
// and message-layer tests): a fixed array, a bounded string.
template <class T>
inline constexpr bool is_std_array_v = false;
template <class T, std::size_t N>
inline constexpr bool is_std_array_v<std::array<T, N>> = true;
template <class T>
inline constexpr bool is_bounded_string_v = false;
template <std::size_t N>
inline constexpr bool is_bounded_string_v<BoundedString<N>> = true;

// One member of a generated struct, as the IDL declares it.
struct FieldInfo {
  std::string_view name;      // member name, e.g. "angular_velocity_rad_s"
  std::string_view idl_type;  // as written in the IDL, with array bounds: "double[3]", "Header"
  std::string_view comment;   // the IDL's comment on the member's line: unit, frame, constants
};

// Specialised for every generated struct:
//   kIdlName (qualified IDL name), kIdlFile (file defining it), kFields (FieldInfo per member, in
//   declaration order) and for_each(m, v), which calls v(const FieldInfo&, member&) per member.
template <class T>
struct MessageTraits;

template <class T>
concept Message = requires {
  MessageTraits<std::remove_cvref_t<T>>::kIdlName;
};

// Calls v(const FieldInfo&, member) for every member of `m` in IDL order; `m` may be const.
// Nested structs arrive as themselves: a visitor recurses with for_each_field when it wants to.
template <class M, class V>
requires Message<M>
constexpr void for_each_field(M& m, V&& v) { MessageTraits<std::remove_cv_t<M>>::for_each(m, v); }

// Specialised for every constant group the generator made an `enum class` of (a group that some
// member declares as its type, e.g. `uint8 mode; // MODE_*`):
//   kIdlPrefix ("MODE_"), kValues (every named value, in IDL order), and the functions
//   to_string(E) (lower-case name after the prefix, "" for a value the IDL does not name) and
//   from_string(std::string_view, E&) beside the enum.
template <class E>
struct EnumTraits;

template <class E>
concept IdlEnum = std::is_enum_v<E> && requires {
  EnumTraits<E>::kIdlPrefix;
};

// True if `e` is a value the IDL names. Conversions from the wire keep any value, so a reader
// can refuse an unknown one instead of misreading it.
template <IdlEnum E>
constexpr bool is_known(E e) {
  for (E k : EnumTraits<E>::kValues) {
    if (k == e) return true;
  }
  return false;
}

template <IdlEnum E>
constexpr std::underlying_type_t<E> to_underlying(E e) {
  return static_cast<std::underlying_type_t<E>>(e);
}

// A topic of the manifest (config/topics.yaml) with its message type: the generated constants in
// ascento/topics.hpp are the only way code names a topic, so a name and its type are checked by
// the compiler (like PX4's ORB_ID).
template <class T>
struct Topic {
  using Type = T;
  std::string_view name;                // manifest name, e.g. "ctrl/lqr"
  std::string_view dds_name;            // on the wire and in recordings, e.g. "rt/ctrl/lqr"
                                        // (generated from literals: NUL-terminated)
  std::string_view telemetry_dds_name;  // the telemetry copy, e.g. "tm/imu"; "" if none
  static constexpr std::string_view idl_type() { return MessageTraits<T>::kIdlName; }
};

// A manifest topic without its type, for walking the whole list.
struct TopicEntry {
  std::string_view name;
  std::string_view idl_type;
};

}  // namespace ascento::data
