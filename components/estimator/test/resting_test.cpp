// The resting classifier on its own: the dwell while still, the order of the regions, the
// hysteresis on the tilt and on the leg height, and the body rate that ends a resting position.
#include <gtest/gtest.h>

#include "ascento/estimator/resting.hpp"

namespace ascento::estimator {
namespace {

constexpr double kDt = 0.1;  // s per estimate: the dwell (0.5 s) is a handful of steps

// Feeds the same pose `n` times while still; returns the last position.
data::Resting hold(RestingClassifier& c, int n, double theta, double roll, double h,
                   double rate = 0.0) {
  data::Resting r = data::Resting::kNone;
  for (int i = 0; i < n; ++i) r = c.update(theta, roll, h, rate, kDt);
  return r;
}

TEST(RestingClassifier, EntersOnlyAfterTheDwellWhileStill) {
  const RestingParams p;
  RestingClassifier c(p);
  const double theta = p.sitting_theta_rad - 0.1;
  EXPECT_EQ(hold(c, 4, theta, 0.0, 0.4), data::Resting::kNone) << "0.4 s of a 0.5 s dwell";
  EXPECT_EQ(hold(c, 2, theta, 0.0, 0.4), data::Resting::kSitting);

  // A rate at or above still_rate_rad_s restarts the dwell.
  RestingClassifier moving(p);
  hold(moving, 4, theta, 0.0, 0.4);
  EXPECT_EQ(moving.update(theta, 0.0, 0.4, p.still_rate_rad_s + 0.01, kDt), data::Resting::kNone);
  EXPECT_EQ(moving.still_time_s(), 0.0);
  EXPECT_EQ(hold(moving, 4, theta, 0.0, 0.4), data::Resting::kNone);
  EXPECT_EQ(hold(moving, 2, theta, 0.0, 0.4), data::Resting::kSitting);

  // Upright and leaning (between the sitting and planking bounds) never rest.
  RestingClassifier upright(p);
  EXPECT_EQ(hold(upright, 50, 0.0, 0.0, 0.4), data::Resting::kNone);
  EXPECT_EQ(hold(upright, 50, p.sitting_theta_rad + 0.05, 0.0, 0.4), data::Resting::kNone);
  EXPECT_EQ(hold(upright, 50, p.planking_theta_rad - 0.05, 0.0, 0.4), data::Resting::kNone);
}

TEST(RestingClassifier, RegionsInOrderSidewaysFirstAndLayingBySittingByTheLegs) {
  const RestingParams p;
  const auto settle = [&](double theta, double roll, double h) {
    RestingClassifier c(p);
    return hold(c, 10, theta, roll, h);
  };
  EXPECT_EQ(settle(p.planking_theta_rad + 0.1, 0.0, 0.4), data::Resting::kPlanking);
  EXPECT_EQ(settle(p.planking_theta_rad + 0.1, p.sideways_roll_rad + 0.1, 0.4),
            data::Resting::kSideways);
  EXPECT_EQ(settle(0.0, -(p.sideways_roll_rad + 0.1), 0.4), data::Resting::kSideways);
  EXPECT_EQ(settle(p.laying_theta_rad - 0.1, 0.0, p.laying_max_height_m - 0.05),
            data::Resting::kLaying);
  EXPECT_EQ(settle(p.laying_theta_rad - 0.1, 0.0, p.laying_max_height_m + 0.05),
            data::Resting::kSitting)
      << "far back on extended legs the wheels reach the floor";
}

TEST(RestingClassifier, LeavesOnlyBeyondTheHysteresis) {
  const RestingParams p;
  RestingClassifier c(p);
  ASSERT_EQ(hold(c, 10, p.sitting_theta_rad - 0.1, 0.0, 0.4), data::Resting::kSitting);
  // Back over the entry bound, inside the band: still sitting.
  EXPECT_EQ(c.update(p.sitting_theta_rad + 0.5 * p.hysteresis_rad, 0.0, 0.4, 0.0, kDt),
            data::Resting::kSitting);
  EXPECT_EQ(c.update(p.sitting_theta_rad + 1.5 * p.hysteresis_rad, 0.0, 0.4, 0.0, kDt),
            data::Resting::kNone);

  // The leg height bound of laying has its own band.
  RestingClassifier laying(p);
  const double theta = p.laying_theta_rad - 0.1;
  ASSERT_EQ(hold(laying, 10, theta, 0.0, p.laying_max_height_m - 0.01), data::Resting::kLaying);
  EXPECT_EQ(laying.update(theta, 0.0, p.laying_max_height_m + 0.5 * p.hysteresis_m, 0.0, kDt),
            data::Resting::kLaying);
  EXPECT_EQ(laying.update(theta, 0.0, p.laying_max_height_m + 2.0 * p.hysteresis_m, 0.0, kDt),
            data::Resting::kNone);
}

TEST(RestingClassifier, EndsAtOnceAboveTheLeaveRateAndNotBelowIt) {
  const RestingParams p;
  RestingClassifier c(p);
  const double theta = p.planking_theta_rad + 0.2;
  ASSERT_EQ(hold(c, 10, theta, 0.0, 0.4), data::Resting::kPlanking);
  // Moving, but slower than leave_rate_rad_s: still planking (a wobble on the floor).
  EXPECT_EQ(c.update(theta, 0.0, 0.4, 0.5 * (p.still_rate_rad_s + p.leave_rate_rad_s), kDt),
            data::Resting::kPlanking);
  EXPECT_EQ(c.update(theta, 0.0, 0.4, p.leave_rate_rad_s + 0.1, kDt), data::Resting::kNone);
  // And it takes a new dwell to rest again.
  EXPECT_EQ(hold(c, 4, theta, 0.0, 0.4), data::Resting::kNone);
  EXPECT_EQ(hold(c, 2, theta, 0.0, 0.4), data::Resting::kPlanking);
  c.reset();
  EXPECT_EQ(c.position(), data::Resting::kNone);
  EXPECT_EQ(c.still_time_s(), 0.0);
}

}  // namespace
}  // namespace ascento::estimator
