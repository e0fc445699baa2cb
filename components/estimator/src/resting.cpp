#include "ascento/estimator/resting.hpp"

#include <cmath>

namespace ascento::estimator {

void RestingClassifier::reset() noexcept {
  still_time_s_ = 0;
  resting_ = data::Resting::kNone;
}

bool RestingClassifier::in_region(data::Resting r, double theta, double roll,
                                  double h) const noexcept {
  const auto& q = p_;
  const double m = q.hysteresis_rad;
  const bool upright_roll = std::abs(roll) < q.sideways_roll_rad + m;
  // On the back, laying and sitting differ by what touches the floor: far back with the legs
  // retracted the wheels are in the air (laying); with the legs extended they reach the floor
  // (sitting), at nearly the same tilt in this linkage (sim/README.md, "Resting positions").
  const bool legs_short = h < q.laying_max_height_m + q.hysteresis_m;
  const bool legs_long = h > q.laying_max_height_m - q.hysteresis_m;
  switch (r) {
    case data::Resting::kSideways:
      return std::abs(roll) > q.sideways_roll_rad - m;
    case data::Resting::kPlanking:
      return upright_roll && theta > q.planking_theta_rad - m;
    case data::Resting::kLaying:
      return upright_roll && theta < q.laying_theta_rad + m && legs_short;
    case data::Resting::kSitting:
      return upright_roll && theta < q.sitting_theta_rad + m &&
             (theta > q.laying_theta_rad - m || legs_long);
    case data::Resting::kNone:
      return true;
  }
  return false;
}

data::Resting RestingClassifier::update(double theta, double roll, double h, double rate,
                                        double dt) noexcept {
  const auto& q = p_;
  still_time_s_ = rate < q.still_rate_rad_s ? still_time_s_ + dt : 0.0;
  if (resting_ != data::Resting::kNone) {
    if (rate > q.leave_rate_rad_s || !in_region(resting_, theta, roll, h)) {
      resting_ = data::Resting::kNone;
    }
    return resting_;
  }
  data::Resting candidate = data::Resting::kNone;
  if (std::abs(roll) > q.sideways_roll_rad) {
    candidate = data::Resting::kSideways;
  } else if (theta > q.planking_theta_rad) {
    candidate = data::Resting::kPlanking;
  } else if (theta < q.laying_theta_rad && h < q.laying_max_height_m) {
    candidate = data::Resting::kLaying;
  } else if (theta < q.sitting_theta_rad) {
    candidate = data::Resting::kSitting;
  }
  if (candidate != data::Resting::kNone && still_time_s_ >= q.dwell_s) resting_ = candidate;
  return resting_;
}

}  // namespace ascento::estimator
