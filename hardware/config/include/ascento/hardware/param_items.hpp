// Declaration items the driver sections of hardware.yaml need beyond params.hpp's, used in the
// drivers' describe() functions like params::field. Each reads its key, checks it and renders its
// table row the params way ("file:line: key: reason", `| key | type | default | range | unit |
// meaning |`):
//   ns_field(key, member_ns, rule, unit, meaning)  a duration in `unit` (s, ms, us) in the file
//                                            (number, or integer for an integer rule),
//                                            nanoseconds in the struct
//   ms_field(key, member_ns, rule, meaning)  the same in milliseconds
//   hex_field(key, member, meaning)          an unsigned code, its default shown in hex
//   flat(member)                             a member struct whose keys sit in the owner's own
//                                            mapping (its own describe)
//   only_if(predicate, item)                 an item read only when `predicate(owner)` holds
//                                            (otherwise its key is unknown)
// and rules for integer members of other widths (`within<std::uint8_t>(1, 127)`).
#pragma once

#include <ascento/framework/params.hpp>

#include <cstdint>
#include <cstdio>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

namespace ascento::hardware {

// The declaration vocabulary of the drivers' describe()s, by the short names they use.
using params::field;
using params::in_range;
using params::int_in_range;
using params::positive;

// lo <= x <= hi for an integer member of any width: int_in_range's check and text.
template <class T>
params::Rule<T> within(T lo, T hi) {
  const auto text = [](T v) { return std::to_string(v); };
  return {[lo, hi, text](const T& x) -> std::optional<std::string> {
            if (x >= lo && x <= hi) return std::nullopt;
            return "must be in [" + text(lo) + ", " + text(hi) + "] (got " + text(x) + ")";
          },
          "[" + text(lo) + ", " + text(hi) + "]"};
}

// A duration: `File` (double or int) in the file's `unit` ("s", "ms" or "us"), std::int64_t ns in
// the struct (value x ns per unit, truncated).
template <class Owner, class File>
struct NsField : params::Requirable<NsField<Owner, File>> {
  using OwnerType = Owner;
  std::string_view key;
  std::int64_t Owner::*member;
  params::Rule<File> rule;
  std::string_view unit, meaning;
  double ns_per_unit;

  template <class... Ctx>
  void load(const params::Node& n, Owner& o, const Ctx&...) const {
    if (this->mandatory || n.has(key)) {
      o.*member =
          static_cast<std::int64_t>(static_cast<double>(n.require<File>(key, rule)) * ns_per_unit);
    } else {
      (void)n.get<File>(key, File{});  // absent: the struct's default stays; the key is known
    }
  }
  template <class... Ctx>
  void rows(std::vector<params::Row>& out, const std::string& prefix, const Owner& d,
            const Ctx&...) const {
    out.push_back(
        {prefix + std::string(key), std::is_integral_v<File> ? "integer" : "number",
         this->mandatory ? "required" : params::detail::number_text(d.*member / ns_per_unit),
         rule.text, std::string(unit), std::string(meaning)});
  }
};
// Throws std::invalid_argument for a unit other than s, ms, us (a mistake in a declaration).
template <class Owner, class File>
auto ns_field(std::string_view key, std::int64_t Owner::*member, params::Rule<File> rule,
              std::string_view unit, std::string_view meaning) {
  const double ns_per_unit = unit == "s" ? 1e9 : unit == "ms" ? 1e6 : unit == "us" ? 1e3 : 0.0;
  if (ns_per_unit == 0.0)
    throw std::invalid_argument("ns_field: unknown unit " + std::string(unit));
  return NsField<Owner, File>{{}, key, member, std::move(rule), unit, meaning, ns_per_unit};
}
// The drivers' durations: milliseconds in the file.
template <class Owner, class File>
auto ms_field(std::string_view key, std::int64_t Owner::*member, params::Rule<File> rule,
              std::string_view meaning) {
  return ns_field(key, member, std::move(rule), "ms", meaning);
}

// An unsigned identity code or mask: read as the member's type (a value it cannot hold is
// refused), its default rendered as 0x%08X.
template <class Owner, class M>
struct HexField : params::Requirable<HexField<Owner, M>> {
  static_assert(std::is_unsigned_v<M>);
  using OwnerType = Owner;
  std::string_view key;
  M Owner::*member;
  std::string_view meaning;

  template <class... Ctx>
  void load(const params::Node& n, Owner& o, const Ctx&...) const {
    o.*member = this->mandatory ? n.require<M>(key) : n.get<M>(key, o.*member);
  }
  template <class... Ctx>
  void rows(std::vector<params::Row>& out, const std::string& prefix, const Owner& d,
            const Ctx&...) const {
    char text[16];
    std::snprintf(text, sizeof text, "0x%0*llX", static_cast<int>(2 * sizeof(M)),
                  static_cast<unsigned long long>(d.*member));
    const std::string range = "[0, " + std::to_string(std::numeric_limits<M>::max()) + "]";
    out.push_back({prefix + std::string(key), "integer", this->mandatory ? "required" : text, range,
                   "", std::string(meaning)});
  }
};
template <class Owner, class M>
auto hex_field(std::string_view key, M Owner::*member, std::string_view meaning) {
  return HexField<Owner, M>{{}, key, member, meaning};
}

// A member struct read with its own declaration from the owner's mapping: its keys are the
// owner's keys (no nested mapping, no prefix).
template <class Owner, class Sub>
struct Flat {
  using OwnerType = Owner;
  Sub Owner::*member;

  template <class... Ctx>
  void load(const params::Node& n, Owner& o, const Ctx&... ctx) const {
    Sub& sub = o.*member;
    std::apply([&](const auto&... item) { (item.load(n, sub, ctx...), ...); },
               params::declaration(sub, ctx...));
  }
  template <class... Ctx>
  void rows(std::vector<params::Row>& out, const std::string& prefix, const Owner& d,
            const Ctx&... ctx) const {
    const Sub& sub = d.*member;
    params::rows_of(out, prefix, sub, params::declaration(sub, ctx...), ctx...);
  }
};
template <class Owner, class Sub>
Flat<Owner, Sub> flat(Sub Owner::*member) {
  return {member};
}

// `item`, read only if `when(owner)` holds for the keys read before it; otherwise its key is
// left unread, so a file that gives it is refused as having an unknown key.
template <class Item>
struct OnlyIf : Item {
  bool (*when)(const typename Item::OwnerType&) = nullptr;

  template <class... Ctx>
  void load(const params::Node& n, typename Item::OwnerType& o, const Ctx&... ctx) const {
    if (when(o)) Item::load(n, o, ctx...);
  }
};
template <class Item>
OnlyIf<Item> only_if(bool (*when)(const typename Item::OwnerType&), Item item) {
  return {std::move(item), when};
}

}  // namespace ascento::hardware
