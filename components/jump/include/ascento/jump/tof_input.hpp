// The jump's view of the ToF sensors (the `tof` topic): the nearest valid, finite, non-negative
// distance of the latest sample's first `sensors` sensors (the forward pair that looks down at
// the floor ahead: trigger.tof_sensors; the others serve the planner's map), used for a step while
// that sample is no older than trigger.tof_max_age_s against the step's estimate (and not from its
// future). The node and the replay feed it alike, so both hand the core the same reading.
#pragma once

#include <cstdint>

#include "ascento/data/sensors.hpp"
#include "ascento/jump/types.hpp"

namespace ascento::jump {

class TofInput {
 public:
  // `sensors`: how many of the first sensors are read (1..data::kTofMaxSensors).
  TofInput(double max_age_s, int sensors) noexcept;

  // A `tof` sample as received: keeps its nearest valid distance (0 and invalid if none) and its
  // stamp. Sensors beyond `sensors` or data::kTofMaxSensors, masked out, non-finite or negative are
  // ignored.
  void take(const data::Tof& t) noexcept;
  // Sets in.tof_valid and in.tof_distance_m for the step stamped `stamp_ns`.
  void apply(std::int64_t stamp_ns, JumpInput& in) const noexcept;

 private:
  std::int64_t max_age_ns_;
  int sensors_;
  bool valid_ = false;
  float distance_m_ = 0;
  std::int64_t stamp_ns_ = 0;
};

}  // namespace ascento::jump
