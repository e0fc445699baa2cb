// JSON of any generated message (ascento/data), through its field visitor: members in IDL order,
// nested structs as objects, arrays as arrays, enums as their integer values, booleans as
// true/false, doubles to 17 significant digits (floats widened to double first, so the text is the
// value exactly), 64-bit integers as strings (a JSON number cannot carry them exactly), strings
// with ", \ and control characters escaped. No DDS.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>

#include "ascento/data/support.hpp"

namespace ascento::data {

namespace json_detail {

inline void string(std::string& out, std::string_view s) {
  out += '"';
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
      out += b;
    } else {
      out += c;
    }
  }
  out += '"';
}

template <class V>
void value(std::string& out, const V& v, std::string_view where) {
  if constexpr (Message<V>) {
    out += '{';
    bool first = true;
    for_each_field(v, [&](const FieldInfo& f, const auto& member) {
      if (!first) out += ',';
      first = false;
      string(out, f.name);
      out += ':';
      value(out, member, f.name);
    });
    out += '}';
  } else if constexpr (is_std_array_v<V>) {
    out += '[';
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (i) out += ',';
      value(out, v[i], where);
    }
    out += ']';
  } else if constexpr (is_bounded_string_v<V> || std::is_same_v<V, std::string>) {
    string(out, std::string_view(v));
  } else if constexpr (std::is_same_v<V, bool>) {
    out += v ? "true" : "false";
  } else if constexpr (std::is_same_v<V, char>) {
    string(out, std::string_view(&v, 1));
  } else if constexpr (std::is_enum_v<V>) {
    value(out, static_cast<std::underlying_type_t<V>>(v), where);
  } else if constexpr (std::is_floating_point_v<V>) {
    const double d = static_cast<double>(v);
    if (!std::isfinite(d)) {
      throw std::domain_error("member " + std::string(where) +
                              " is not finite (JSON cannot carry it)");
    }
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", d);
    out += b;
  } else if constexpr (sizeof(V) == 8) {
    out += '"' + std::to_string(v) + '"';
  } else {
    out += std::to_string(static_cast<std::int64_t>(v));
  }
}

}  // namespace json_detail

// Appends the JSON of `m` to `out`. Throws std::domain_error naming the member for a non-finite
// floating-point value.
template <class M>
requires Message<M>
void append_json(std::string& out, const M& m) {
  json_detail::value(out, m, MessageTraits<M>::kIdlName);
}

template <class M>
requires Message<M> std::string to_json(const M& m) {
  std::string out;
  append_json(out, m);
  return out;
}

}  // namespace ascento::data
