#include "ascento/sim/disturbances.hpp"

#include <cmath>
#include <cstdint>
#include <string>

#include "ascento/operator_script/script.hpp"
#include "disturbance_queue.hpp"

namespace ascento::sim {
namespace {

// Three numbers at `key`, zeros if it is absent.
std::array<double, 3> optional_vector(const params::Node& n, std::string_view key) {
  if (!n.has(key)) {
    n.get<int>(key, 0);  // known key
    return {};
  }
  const auto v = n.require_array<double, 3>(key);
  for (double x : v) {
    if (!std::isfinite(x)) n.fail(key, "must be finite");
  }
  return v;
}

data::Disturbance read_entry(const params::Node& d, const DisturbanceRules& rules) {
  using Kind = data::DisturbanceKind;
  using operator_script::require_name;  // the one reader of IDL constant names in parameters
  data::Disturbance x;
  x.kind = require_name<Kind>(d, "kind", "disturbance kind");
  x.sensor = require_name(d, "sensor", "sensor", std::optional(data::Sensor::kImu));
  x.start_ns =
      static_cast<std::int64_t>(d.require<double>("start_s", params::non_negative()) * 1e9);
  x.duration_ns =
      static_cast<std::int64_t>(d.get<double>("duration_s", 0, params::non_negative()) * 1e9);
  if (x.kind == Kind::kObstacle) {
    // A box that appears: its centre, size and yaw by name (carried in vector, point_body_m
    // and magnitude of the Disturbance).
    x.vector = d.require_array<double, 3>("center_m", params::in_range(-1e4, 1e4));
    x.point_body_m = d.require_array<double, 3>("size_m", params::in_range(0.01, 100));
    x.magnitude = d.get<double>("yaw_rad", 0.0, params::in_range(-7, 7));
    d.reject_unknown_keys();
    return x;
  }
  x.vector = optional_vector(d, "vector");
  x.point_body_m = optional_vector(d, "point_body_m");
  x.magnitude = d.get<double>("magnitude", 0.0);
  if (!std::isfinite(x.magnitude)) d.fail("magnitude", "must be finite");
  const std::string k(data::to_string(x.kind));
  const bool needs_duration =
      x.kind == Kind::kForce || (rules.dropouts_end && x.kind == Kind::kSensorDropout);
  if (needs_duration && x.duration_ns <= 0) {
    d.fail("duration_s", "a " + k + " needs a duration > 0");
  }
  if (x.kind == Kind::kPayload && !(x.magnitude > 0)) {
    d.fail("magnitude", "a payload needs a mass > 0 (kg)");
  }
  d.reject_unknown_keys();
  return x;
}

}  // namespace

std::vector<data::Disturbance> load_disturbances(const params::Node& parent,
                                                 const DisturbanceRules& rules) {
  std::vector<data::Disturbance> out;
  if (!parent.has("disturbances")) {
    parent.get<int>("disturbances", 0);  // known key
    return out;
  }
  const auto entries = parent.require_children("disturbances");
  if (entries.size() > static_cast<std::size_t>(detail::DisturbanceQueue::kCapacity)) {
    parent.fail("disturbances", "at most " + std::to_string(detail::DisturbanceQueue::kCapacity) +
                                    " entries (the simulator's queue)");
  }
  std::uint32_t id = 1;
  for (const auto& d : entries) {
    out.push_back(read_entry(d, rules));
    out.back().id = id++;
  }
  return out;
}

}  // namespace ascento::sim
