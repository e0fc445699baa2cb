// The operator script's format (`operator_script:` of a node's parameters or a scenario file),
// read once for the node and for the scenario checker. No DDS.
//
//   operator_script:
//     rate_hz: 50                     # 1..1000
//     initial_h_m: 0.45               # > 0, leg height sent before the first h
//     end_s: 0                        # after this sim time, stop publishing (0: never)
//     control: take_over              # OperatorCommand.control sent (data::Control name:
//                                     # take_over, the default, insists on control in every
//                                     # command; keep, release); an entry may change it
//     timeline:                       # sorted by t [s]; each entry changes what is sent from t on
//       - {t: 0.0, enable: true}
//       - {t: 1.0, v: 0.5}            # v, omega in -5..5 (m/s, rad/s), h in 0.1..1.0 m,
//       - {t: 4.0, v: 0.0, omega: 0.8}  # beta in -1..1 rad
//       - {t: 6.0, request: jump}     # a data::Request name: sent once, with a new id
//       - {t: 6.5, on_mode: balancing, v: 0.0}  # from t on, once robot_mode changes into it
//       - {t: 9.0, control: release}  # from t on
//       - {t: 9.5, goal: {id: 1, waypoints: [{x: 6, y: 1.5}], heading: 0}}  # a `goal` sample
//                                     # for the planner, once: command go (the default),
//                                     # cancel or explore; heading optional; max_speed m/s
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ascento/data/control.hpp"
#include "ascento/data/navigation.hpp"
#include "ascento/data/operator.hpp"
#include "ascento/framework/params.hpp"

namespace ascento::operator_script {

struct Entry {
  double t_s = 0;
  std::optional<bool> enable;
  std::optional<double> v, omega, h, beta;  // OperatorCommand v_m_s, omega_rad_s, h_m, beta_rad
  data::Request request = data::Request::kNone;
  std::optional<data::Mode> on_mode;  // waits for robot_mode to change into it at or after t
  std::optional<data::Control> control;
  std::optional<data::Goal> goal;  // published once at t
};

struct Script {
  double rate_hz = 50;
  double end_s = 0;
  double initial_h_m = 0.45;
  data::Control control = data::Control::kTakeOver;
  std::vector<Entry> timeline;
};

// A goal for the planner from its mapping ({id, command, waypoints: [{x, y}...], heading,
// max_speed}); throws params::ConfigError for a bad or missing value.
data::Goal load_goal(const params::Node& node);

// Reads a script from its mapping; a bad value or an unknown key throws params::ConfigError
// (file:line: key: reason).
Script load_script(const params::Node& node);

// An IDL constant group's value named at `key` by its lower-case IDL suffix (data::to_string,
// e.g. "balancing", "stand_up"); `fallback` when the key is absent (none: the key is required).
// Any other text throws params::ConfigError naming every accepted name, e.g.
// "unknown robot mode 'flying' (robot modes: startup, resting, ...)".
template <data::IdlEnum E>
E require_name(const params::Node& node, std::string_view key, std::string_view what,
               std::optional<E> fallback = std::nullopt) {
  if (fallback && !node.has(key)) return *fallback;
  const auto text = node.require<std::string>(key);
  E value{};
  if (data::from_string(text, value)) return value;
  std::string names;
  for (E k : data::EnumTraits<E>::kValues) {
    names += (names.empty() ? "" : ", ") + std::string(data::to_string(k));
  }
  node.fail(key, "unknown " + std::string(what) + " '" + text + "' (" + std::string(what) +
                     "s: " + names + ")");
}

}  // namespace ascento::operator_script
