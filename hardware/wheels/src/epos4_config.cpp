#include "ascento/hardware/wheels/epos4_config.hpp"

#include <string>

namespace ascento::hardware::wheels {

std::optional<params::Invalid> cross_check(const Epos4Config& c) {
  if (auto bad = distinct_ids(c.node_id, "node_id", "nodes")) return bad;
  if (auto bad = supply_problem(c.supply)) return bad;
  const auto ms = [](std::int64_t ns) { return params::detail::number_text(ns / 1e6) + " ms"; };
  // The driver counts cycles: a watchdog or PDO timeout shorter than the cycle would trip on
  // every SYNC, a heartbeat timeout within one period on every heartbeat.
  if (c.command_timeout_ns < c.cycle_ns) {
    return params::Invalid{"command_timeout_ms", "must be >= cycle_ms (" + ms(c.cycle_ns) + ")"};
  }
  if (c.heartbeat_timeout_ns <= static_cast<std::int64_t>(c.heartbeat_period_ms) * 1'000'000) {
    return params::Invalid{
        "heartbeat_timeout_ms",
        "must exceed heartbeat_period_ms (" + std::to_string(c.heartbeat_period_ms) + " ms)"};
  }
  if (c.pdo_timeout_ns < 2 * c.cycle_ns) {
    return params::Invalid{"pdo_timeout_ms",
                           "must be >= two cycles (2 x cycle_ms = " + ms(2 * c.cycle_ns) + ")"};
  }
  return std::nullopt;
}

Epos4Config load_epos4_config(const params::Node& n) {
  return load_can_driver_config<Epos4Config>(n);
}

}  // namespace ascento::hardware::wheels
