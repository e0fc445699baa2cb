#include "ascento/jump/tof_input.hpp"

#include <algorithm>
#include <cmath>

namespace ascento::jump {

TofInput::TofInput(double max_age_s, int sensors) noexcept
    : max_age_ns_(static_cast<std::int64_t>(max_age_s * 1e9)),
      sensors_(std::clamp(sensors, 1, static_cast<int>(data::kTofMaxSensors))) {}

void TofInput::take(const data::Tof& t) noexcept {
  float nearest = 0;
  bool any = false;
  const int n = std::min<int>(t.num_sensors, sensors_);
  for (int i = 0; i < n; ++i) {
    const float d = t.distance_m[static_cast<std::size_t>(i)];
    if (((t.valid_mask >> i) & 1) != 0 && std::isfinite(d) && d >= 0 && (!any || d < nearest)) {
      nearest = d;
      any = true;
    }
  }
  valid_ = any;
  distance_m_ = nearest;
  stamp_ns_ = t.header.stamp_ns;
}

void TofInput::apply(std::int64_t stamp_ns, JumpInput& in) const noexcept {
  const std::int64_t age = stamp_ns - stamp_ns_;
  in.tof_valid = valid_ && age >= 0 && age <= max_age_ns_;
  in.tof_distance_m = distance_m_;
}

}  // namespace ascento::jump
