// Loading the estimator's parameters: the committed file, defaults, and errors with file:line.
#include <gtest/gtest.h>

#include "ascento/estimator/estimator_params.hpp"
#include "synthetic.hpp"

namespace ascento::estimator {
namespace {

EstimatorParams load(const std::string& yaml) {
  const auto tree = params::Tree::from_string(yaml, "test.yaml");
  return load_estimator_params(tree.section("estimator"));
}

std::string error_of(const std::string& yaml) {
  try {
    load(yaml);
  } catch (const params::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(EstimatorParams, CommittedConfigLoads) {
  const auto c = testing::load_config();
  EXPECT_EQ(c.estimator.sync.match, MatchMode::kExact);
  EXPECT_DOUBLE_EQ(c.estimator.period_s, 0.001);
  EXPECT_GT(c.estimator.resting.sitting_theta_rad, c.estimator.resting.laying_theta_rad);
}

TEST(EstimatorParams, DefaultsAndOverrides) {
  const auto p = load(
      "estimator:\n  sync: {match: latest, max_age_s: 0.002}\n  imu_position_m: [0.1, 0, 0.05]\n");
  EXPECT_EQ(p.sync.match, MatchMode::kLatest);
  EXPECT_DOUBLE_EQ(p.sync.max_age_s, 0.002);
  EXPECT_DOUBLE_EQ(p.imu_position_m[0], 0.1);
  EXPECT_DOUBLE_EQ(p.noise.gyro_rad_s, NoiseParams{}.gyro_rad_s);
}

TEST(EstimatorParams, BadValuesNameFileLineAndKey) {
  EXPECT_NE(
      error_of("estimator:\n  period_s: -1\n").find("test.yaml:2: estimator.period_s: must be in"),
      std::string::npos);
  EXPECT_NE(
      error_of("estimator:\n  sync:\n    match: sometimes\n")
          .find("test.yaml:3: estimator.sync.match: must be exact or latest (got 'sometimes')"),
      std::string::npos);
  EXPECT_NE(error_of("estimator:\n  noise:\n    gyro_rad_ss: 0.1\n")
                .find("estimator.noise.gyro_rad_ss: unknown key"),
            std::string::npos);
  EXPECT_NE(error_of("estimator:\n  contact:\n    enter: 0.3\n    leave: 0.5\n")
                .find("estimator.contact.enter: must be > leave"),
            std::string::npos);
  EXPECT_NE(error_of("estimator:\n  imu_position_m: [0, 0]\n")
                .find("estimator.imu_position_m: expected a sequence of 3"),
            std::string::npos);
  EXPECT_NE(error_of("estimator:\n  resting:\n    laying_theta_rad: -0.5\n")
                .find("laying_theta_rad: must be < sitting_theta_rad"),
            std::string::npos);
}

TEST(EstimatorParams, SaturationMatchesTheSimulatedImuAndBadValuesAreErrors) {
  // The committed ranges are the ADIS16460's, as the simulator clips (config/sim.yaml).
  const auto c = testing::load_config();
  EXPECT_DOUBLE_EQ(c.estimator.saturation.gyro_range_rad_s, 1.745);
  EXPECT_DOUBLE_EQ(c.estimator.saturation.accel_range_m_s2, 49.0);
  EXPECT_NE(error_of("estimator:\n  saturation:\n    gyro_range_rad_s: 0\n")
                .find("test.yaml:3: estimator.saturation.gyro_range_rad_s: must be in"),
            std::string::npos);
  EXPECT_NE(error_of("estimator:\n  saturation:\n    held_tilt_walk_rad_sqrt_s: -0.1\n")
                .find("test.yaml:3: estimator.saturation.held_tilt_walk_rad_sqrt_s: must be in"),
            std::string::npos);
  EXPECT_NE(error_of("estimator:\n  saturation:\n    tilt_resume_s: 2\n")
                .find("estimator.saturation.tilt_resume_s: must be in"),
            std::string::npos);
  // A full scale above the malformed-sample limit: every clipped sample would be rejected.
  EXPECT_NE(error_of("estimator:\n  saturation:\n    gyro_range_rad_s: 50\n")
                .find("estimator.saturation.gyro_range_rad_s: must be <= limits.gyro_max_rad_s"),
            std::string::npos);
  EXPECT_NE(error_of("estimator:\n  saturation:\n    accel_range_m_s2: 400\n")
                .find("estimator.saturation.accel_range_m_s2: must be <= limits.accel_max_m_s2"),
            std::string::npos);
  EXPECT_NE(error_of("estimator:\n  saturation:\n    range_margin_rad_s: 0.4\n"
                     "    gyro_range_rad_s: 0.5\n")
                .find("estimator.saturation.range_margin_rad_s: must be < gyro_range_rad_s / 2"),
            std::string::npos);
  EXPECT_NE(error_of("estimator:\n  saturation:\n    gyro_range: 1.7\n")
                .find("estimator.saturation.gyro_range: unknown key"),
            std::string::npos);
}

}  // namespace
}  // namespace ascento::estimator
