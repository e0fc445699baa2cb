// Resting positions (paper IV-C) from the estimated attitude and leg height while the body is
// still: one stage of the estimator, pure and allocation-free.
//
// Entering: the body rate stays below still_rate_rad_s for dwell_s while theta, roll and h lie
// in a position's region (RestingParams: sideways beyond sideways_roll_rad, else planking beyond
// planking_theta_rad, else laying below laying_theta_rad with the legs below
// laying_max_height_m, else sitting below sitting_theta_rad). Leaving: a body rate above
// leave_rate_rad_s, or the attitude or height beyond the position's region widened by
// hysteresis_rad / hysteresis_m. Sideways is decided first: it is not recoverable.
#pragma once

#include "ascento/data/estimate.hpp"
#include "ascento/estimator/estimator_params.hpp"

namespace ascento::estimator {

class RestingClassifier {
 public:
  explicit RestingClassifier(const RestingParams& params) noexcept : p_(params) {}

  // One estimate: theta and roll (rad, the estimate's convention), mean leg height h (m), the
  // magnitude of the body rate (rad/s) and the time since the previous estimate dt (s).
  // Returns the resting position after this estimate.
  data::Resting update(double theta_rad, double roll_rad, double h_m, double rate_rad_s,
                       double dt_s) noexcept;

  void reset() noexcept;
  data::Resting position() const noexcept { return resting_; }
  double still_time_s() const noexcept { return still_time_s_; }

  // Whether (theta, roll, h) lies in the region of `r` widened by the hysteresis (kNone: always).
  bool in_region(data::Resting r, double theta_rad, double roll_rad, double h_m) const noexcept;

 private:
  RestingParams p_;
  double still_time_s_ = 0;
  data::Resting resting_ = data::Resting::kNone;
};

}  // namespace ascento::estimator
