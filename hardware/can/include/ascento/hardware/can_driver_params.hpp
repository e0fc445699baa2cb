// What the two CAN drivers' hardware.yaml sections (wheels, hips) declare alike: the interface,
// the two device ids and directions, the low-battery keys (supply_monitor.hpp: thresholds in V,
// times in ms), and the loader both run. Header-only; include it only where the params library
// is linked (the drivers' config loaders).
#pragma once

#include <ascento/framework/params.hpp>

#include <array>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include "ascento/hardware/param_items.hpp"
#include "ascento/hardware/supply_monitor.hpp"

namespace ascento::hardware {

// A SocketCAN interface name: 1..15 characters (IFNAMSIZ less the terminator).
inline params::Rule<std::string> interface_name() {
  return {[](const std::string& s) -> std::optional<std::string> {
            if (!s.empty() && s.size() <= 15) return std::nullopt;
            return "expected an interface name of 1..15 characters";
          },
          "1..15 characters"};
}

// A motor sign: +1 or -1.
inline params::Rule<int> unit_sign() {
  return {[](const int& x) -> std::optional<std::string> {
            if (x == 1 || x == -1) return std::nullopt;
            return "must be +1 or -1 (got " + std::to_string(x) + ")";
          },
          "+1 or -1"};
}

// A CAN driver section's keys: `interface`, the two device ids under `id_key` ([left, right],
// 1..max_id) and their `direction`s, then the driver's own `items`. `C` has members interface and
// direction.
template <class C, class... Items>
auto can_driver_fields(std::array<std::uint8_t, 2> C::*ids, std::string_view id_key,
                       std::uint8_t max_id, std::string_view id_meaning,
                       std::string_view direction_meaning, Items... items) {
  return params::fields(
      field("interface", &C::interface, interface_name(), "", "SocketCAN interface"),
      field(id_key, ids, within<std::uint8_t>(1, max_id), "", id_meaning).required(),
      field("direction", &C::direction, unit_sign(), "", direction_meaning), std::move(items)...);
}

// The two devices of a bus ([left, right]) need two ids: `devices` names them in the reason.
inline std::optional<params::Invalid> distinct_ids(const std::array<std::uint8_t, 2>& ids,
                                                   const char* key, const char* devices) {
  if (ids[0] != ids[1]) return std::nullopt;
  return params::Invalid{key, std::string("the two ") + devices + " must have different ids"};
}

inline auto describe(params::Tag<SupplyLimits>) {
  using S = SupplyLimits;
  return params::fields(field("low_voltage_v", &S::low_v, in_range(0.0, 100.0), "V",
                              "sit-down request below this on one drive"),
                        ms_field("low_voltage_time_ms", &S::low_time_ns, in_range(0, 60000),
                                 "... continuously for this long"),
                        field("low_voltage_clear_v", &S::clear_v, in_range(0.0, 100.0), "V",
                              "request withdrawn at or above this on both drives, > low_voltage_v"),
                        ms_field("low_voltage_clear_time_ms", &S::clear_time_ns,
                                 in_range(0, 600000), "... continuously for this long"));
}

// The hysteresis: checked also when a key is absent (a default clear threshold below a raised
// request threshold).
inline std::optional<params::Invalid> supply_problem(const SupplyLimits& l) {
  if (l.clear_v > l.low_v) return std::nullopt;
  char why[96];
  std::snprintf(why, sizeof why, "must exceed low_voltage_v (%.2f V): the hysteresis", l.low_v);
  return params::Invalid{"low_voltage_clear_v", why};
}

// Reads a CAN driver's section as describe(params::Tag<Config>) declares (unknown keys refused),
// then the checks across keys, `cross_check(config)`, then, as a last net, the driver's own
// `validate(config)` (std::invalid_argument), named at the section: the loader never returns a
// config the driver refuses. Throws params::ConfigError "file:line: key: reason".
template <class Config>
Config load_can_driver_config(const params::Node& n) {
  Config c;
  params::load(n, c);
  if (const std::optional<params::Invalid> bad = cross_check(c)) {
    params::fail_path(n, bad->key, bad->reason);
  }
  try {
    validate(c);
  } catch (const std::invalid_argument& e) {
    throw params::ConfigError(n.location(), n.path(), e.what());
  }
  return c;
}

}  // namespace ascento::hardware
