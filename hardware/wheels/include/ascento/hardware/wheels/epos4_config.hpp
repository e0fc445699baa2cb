// The `wheels:` section of hardware.yaml: the keys of Epos4Config (epos4_driver.hpp), declared
// once. The loader and the table in hardware/README.md both come from describe(); ranges are the
// loader's (the driver's own validate() is looser: it also takes configs built in code).
#pragma once

#include <ascento/framework/params.hpp>

#include <optional>

#include "ascento/hardware/can_driver_params.hpp"
#include "ascento/hardware/param_items.hpp"
#include "ascento/hardware/wheels/epos4_driver.hpp"

namespace ascento::hardware::wheels {

inline auto describe(params::Tag<Epos4Config>) {
  using C = Epos4Config;
  return can_driver_fields(
      &C::node_id, "node_id", 127, "CANopen node ids [left, right], distinct",
      "motor sign to robot forward",
      hex_field("vendor_id", &C::vendor_id, "0x1018:01 expected (Maxon Motor)"),
      hex_field("product_code", &C::product_code, "0x1018:02 expected, compared under the mask")
          .required(),
      hex_field("product_code_mask", &C::product_code_mask, "mask of the product code compare"),
      field("increments_per_rev", &C::increments_per_rev, positive(), "1/rev",
            "0x6064 increments per wheel revolution"),
      field("velocity_unit_rad_s", &C::velocity_unit_rad_s, positive(), "rad/s",
            "one 0x606C unit (default: 1 rpm)"),
      field("max_torque_nm", &C::max_torque_nm, in_range(0.01, 20.0), "Nm",
            "commands clamped to +- this"),
      flat(&C::supply),
      ms_field("cycle_ms", &C::cycle_ns, int_in_range(1, 100), "SYNC period (0x1006, 0x60C2)"),
      ms_field("command_timeout_ms", &C::command_timeout_ns, in_range(1.0, 1000.0),
               "watchdog: no valid command for this long, zero torque; >= cycle_ms"),
      ms_field("sdo_timeout_ms", &C::sdo_timeout_ns, in_range(1.0, 5000.0), "wait per SDO answer"),
      field("sdo_retries", &C::sdo_retries, int_in_range(0, 10), "", "SDO tries after the first"),
      field("heartbeat_period_ms", &C::heartbeat_period_ms, within<std::uint16_t>(1, 10000), "ms",
            "heartbeat producer time (0x1017)"),
      ms_field("heartbeat_timeout_ms", &C::heartbeat_timeout_ns, in_range(1.0, 60000.0),
               "no heartbeat for this long: node offline; > heartbeat_period_ms"),
      ms_field("pdo_timeout_ms", &C::pdo_timeout_ns, in_range(0.2, 1000.0),
               "no TPDO for this long while operational: offline; >= 2 cycles"),
      ms_field("enable_timeout_ms", &C::enable_timeout_ns, in_range(1.0, 60000.0),
               "the CiA 402 state machine must finish within this"),
      field("slow_pdo_divider", &C::slow_pdo_divider, int_in_range(1, 240), "cycles",
            "TPDO3 (supply, error code) every this many SYNCs"),
      field("max_fault_resets", &C::max_fault_resets, int_in_range(0, 100), "",
            "automatic fault resets during bring-up"));
}

// The checks across keys (each key's range is in describe): distinct node ids, the supply
// hysteresis, timeouts of at least the cycles they watch.
std::optional<params::Invalid> cross_check(const Epos4Config& c);

// Reads section `node` as describe() declares; throws params::ConfigError
// ("file:line: key: reason").
Epos4Config load_epos4_config(const params::Node& node);

}  // namespace ascento::hardware::wheels
