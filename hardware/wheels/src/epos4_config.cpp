#include <ascento/framework/params.hpp>

#include "ascento/hardware/supply_params.hpp"
#include "ascento/hardware/wheels/epos4_driver.hpp"

namespace ascento::hardware::wheels {

Epos4Config load_epos4_config(const params::Node& n) {
  using params::in_range;
  using params::int_in_range;
  using params::positive;
  Epos4Config c;
  load_device_pair(n, c.interface, "node_id", 127, "nodes", c.node_id, c.direction);
  c.vendor_id = static_cast<std::uint32_t>(n.get<long long>("vendor_id", c.vendor_id));
  c.product_code = static_cast<std::uint32_t>(n.require<long long>("product_code"));
  c.product_code_mask =
      static_cast<std::uint32_t>(n.get<long long>("product_code_mask", c.product_code_mask));
  c.increments_per_rev = n.get<double>("increments_per_rev", c.increments_per_rev, positive());
  c.velocity_unit_rad_s = n.get<double>("velocity_unit_rad_s", c.velocity_unit_rad_s, positive());
  c.max_torque_nm = n.get<double>("max_torque_nm", c.max_torque_nm, in_range(0.01, 20.0));
  c.supply = load_supply_limits(n);
  c.cycle_ns = 1'000'000LL * n.get<int>("cycle_ms", 1, int_in_range(1, 100));
  c.command_timeout_ns = ms_to_ns(n.get<double>("command_timeout_ms", 20.0, in_range(1.0, 1000.0)));
  c.sdo_timeout_ns = ms_to_ns(n.get<double>("sdo_timeout_ms", 50.0, in_range(1.0, 5000.0)));
  c.sdo_retries = n.get<int>("sdo_retries", c.sdo_retries, int_in_range(0, 10));
  c.heartbeat_period_ms =
      static_cast<std::uint16_t>(n.get<int>("heartbeat_period_ms", 100, int_in_range(1, 10000)));
  c.heartbeat_timeout_ns =
      ms_to_ns(n.get<double>("heartbeat_timeout_ms", 350.0, in_range(1.0, 60000.0)));
  c.pdo_timeout_ns = ms_to_ns(n.get<double>("pdo_timeout_ms", 10.0, in_range(0.2, 1000.0)));
  c.enable_timeout_ns =
      ms_to_ns(n.get<double>("enable_timeout_ms", 2000.0, in_range(1.0, 60000.0)));
  c.slow_pdo_divider = n.get<int>("slow_pdo_divider", c.slow_pdo_divider, int_in_range(1, 240));
  c.max_fault_resets = n.get<int>("max_fault_resets", c.max_fault_resets, int_in_range(0, 100));
  finish_config(n, c, "");
  return c;
}

}  // namespace ascento::hardware::wheels
