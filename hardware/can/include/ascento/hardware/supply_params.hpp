// The low-battery keys of a CAN driver's hardware.yaml section (supply_monitor.hpp), shared by the
// wheel and hip configurations: thresholds in V, times in ms. Header-only; include it only where
// the params library is linked (the drivers' config loaders).
#pragma once

#include <ascento/framework/params.hpp>

#include <cstdint>
#include <cstdio>

#include "ascento/hardware/supply_monitor.hpp"

namespace ascento::hardware {

inline SupplyLimits load_supply_limits(const params::Node& n) {
  auto ms_to_ns = [](double ms) { return static_cast<std::int64_t>(ms * 1e6); };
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
