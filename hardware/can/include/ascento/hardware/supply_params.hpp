// The keys a CAN driver's hardware.yaml section shares with the other's (wheels and hips): the
// interface, the two device ids and directions, and the low-battery keys (supply_monitor.hpp):
// thresholds in V, times in ms. Header-only; include it only where the params library is linked
// (the drivers' config loaders).
#pragma once

#include <ascento/framework/params.hpp>

#include <array>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "ascento/hardware/supply_monitor.hpp"

namespace ascento::hardware {

inline std::int64_t ms_to_ns(double ms) { return static_cast<std::int64_t>(ms * 1e6); }

// `interface` (1..15 characters, default `interface`), two distinct ids under `id_key` in
// [1, max_id] ([left, right]; `devices` names them in the error), and `direction` (two values,
// each +1 or -1; default [1, -1]).
inline void load_device_pair(const params::Node& n, std::string& interface, const char* id_key,
                             int max_id, const std::string& devices,
                             std::array<std::uint8_t, 2>& ids, std::array<int, 2>& direction) {
  interface = n.get<std::string>("interface", interface);
  if (interface.empty() || interface.size() > 15)
    n.fail("interface", "expected an interface name of 1..15 characters");
  const auto id = n.require_array<int, 2>(id_key, params::int_in_range(1, max_id));
  if (id[0] == id[1]) n.fail(id_key, "the two " + devices + " must have different ids");
  const auto dir = n.get<std::vector<int>>("direction", {1, -1});
  if (dir.size() != 2 || (dir[0] != 1 && dir[0] != -1) || (dir[1] != 1 && dir[1] != -1)) {
    n.fail("direction", "expected two values, each +1 or -1");
  }
  for (int i = 0; i < 2; ++i) {
    ids[i] = static_cast<std::uint8_t>(id[i]);
    direction[i] = dir[i];
  }
}

// After every key is read: unknown keys refused, then the driver's own validate(config) (which
// throws std::invalid_argument) reported as a configuration error at `key`.
template <class Config>
void finish_config(const params::Node& n, const Config& config, const char* key) {
  n.reject_unknown_keys();
  try {
    validate(config);
  } catch (const std::invalid_argument& e) {
    n.fail(key, e.what());
  }
}

inline SupplyLimits load_supply_limits(const params::Node& n) {
  SupplyLimits l;
  l.low_v = n.get<double>("low_voltage_v", l.low_v, params::in_range(0.0, 100.0));
  l.low_time_ns =
      ms_to_ns(n.get<double>("low_voltage_time_ms", 2000.0, params::in_range(0, 60000)));
  l.clear_v = n.get<double>("low_voltage_clear_v", l.clear_v, params::in_range(0.0, 100.0));
  l.clear_time_ns =
      ms_to_ns(n.get<double>("low_voltage_clear_time_ms", 5000.0, params::in_range(0, 600000)));
  if (!(l.clear_v > l.low_v)) {
    char why[96];
    std::snprintf(why, sizeof why, "must exceed low_voltage_v (%.2f V): the hysteresis", l.low_v);
    n.fail("low_voltage_clear_v", why);
  }
  return l;
}

}  // namespace ascento::hardware
