// A timeline of disturbances from a parameter section: the simulator node's
// `simulator.disturbances` and a scenario's `scenario.disturbances` are read by this one loader.
//
//   disturbances:
//     - {kind: impulse, start_s: 2.0, vector: [0, 3, 0], point_body_m: [0.1, 0, 0.1]}
//     - {kind: sensor_noise, sensor: imu, start_s: 1, duration_s: 2, magnitude: 0.05}
//
// Keys of an entry (sim.idl's Disturbance): `kind` (required; the IDL's DISTURBANCE_* names in
// lower case), `sensor` (SENSOR_* in lower case, default imu; for the sensor faults),
// `start_s` (required, >= 0, sim time), `duration_s` (>= 0, default 0: an impulse, a permanent
// payload or fault), `vector` and `point_body_m` (three numbers, default zeros), `magnitude`
// (default 0). What each kind does with them: sim/README.md.
#pragma once

#include <vector>

#include "ascento/data/sim.hpp"
#include "ascento/framework/params.hpp"

namespace ascento::sim {

// Limits a caller sets beyond what the simulator accepts.
struct DisturbanceRules {
  // A SENSOR_DROPOUT must end (duration_s > 0): lockstep runs stall on a sensor that never
  // returns, so scenarios refuse a permanent one.
  bool dropouts_end = false;
};

// The entries of `parent`'s list `disturbances` (none if the key is absent), in file order,
// with ids 1, 2, ... Throws params::ConfigError (`file:line: key: reason`) for an unknown kind,
// sensor or key, a negative time, a FORCE without a duration, a PAYLOAD without a mass (> 0), a
// non-finite value, more entries than the simulator queues (64), or a broken `rules` limit:
// every entry it returns is one SimCore::apply_disturbance accepts.
std::vector<data::Disturbance> load_disturbances(const params::Node& parent,
                                                 const DisturbanceRules& rules = {});

}  // namespace ascento::sim
