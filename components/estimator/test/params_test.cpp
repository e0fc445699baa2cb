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

// Each file's error contains its text: "file:line: key: reason".
struct BadFile {
  const char* yaml;
  const char* error;
};

void expect_errors(std::initializer_list<BadFile> cases) {
  for (const BadFile& c : cases) {
    const std::string e = error_of(c.yaml);
    EXPECT_NE(e.find(c.error), std::string::npos) << c.yaml << "gave: " << e;
  }
}

TEST(EstimatorParams, BadValuesNameFileLineAndKey) {
  expect_errors({
      {"estimator:\n  period_s: -1\n", "test.yaml:2: estimator.period_s: must be in"},
      {"estimator:\n  sync:\n    match: sometimes\n",
       "test.yaml:3: estimator.sync.match: must be exact or latest (got 'sometimes')"},
      {"estimator:\n  noise:\n    gyro_rad_ss: 0.1\n", "estimator.noise.gyro_rad_ss: unknown key"},
      {"estimator:\n  contact:\n    enter: 0.3\n    leave: 0.5\n",
       "estimator.contact.enter: must be > leave"},
      {"estimator:\n  imu_position_m: [0, 0]\n",
       "estimator.imu_position_m: expected a sequence of 3"},
      {"estimator:\n  resting:\n    laying_theta_rad: -0.5\n",
       "laying_theta_rad: must be < sitting_theta_rad"},
  });
}

TEST(EstimatorParams, SaturationMatchesTheSimulatedImuAndBadValuesAreErrors) {
  // The committed ranges are the ADIS16460's, as the simulator clips (config/sim.yaml).
  const auto c = testing::load_config();
  EXPECT_DOUBLE_EQ(c.estimator.saturation.gyro_range_rad_s, 1.745);
  EXPECT_DOUBLE_EQ(c.estimator.saturation.accel_range_m_s2, 49.0);
  expect_errors({
      {"estimator:\n  saturation:\n    gyro_range_rad_s: 0\n",
       "test.yaml:3: estimator.saturation.gyro_range_rad_s: must be in"},
      {"estimator:\n  saturation:\n    held_tilt_walk_rad_sqrt_s: -0.1\n",
       "test.yaml:3: estimator.saturation.held_tilt_walk_rad_sqrt_s: must be in"},
      {"estimator:\n  saturation:\n    tilt_resume_s: 2\n",
       "estimator.saturation.tilt_resume_s: must be in"},
      // A full scale above the malformed-sample limit: every clipped sample would be rejected.
      {"estimator:\n  saturation:\n    gyro_range_rad_s: 50\n",
       "estimator.saturation.gyro_range_rad_s: must be <= limits.gyro_max_rad_s"},
      {"estimator:\n  saturation:\n    accel_range_m_s2: 400\n",
       "estimator.saturation.accel_range_m_s2: must be <= limits.accel_max_m_s2"},
      {"estimator:\n  saturation:\n    range_margin_rad_s: 0.4\n    gyro_range_rad_s: 0.5\n",
       "estimator.saturation.range_margin_rad_s: must be < gyro_range_rad_s / 2"},
      {"estimator:\n  saturation:\n    gyro_range: 1.7\n",
       "estimator.saturation.gyro_range: unknown key"},
  });
}

}  // namespace
}  // namespace ascento::estimator
