// The take-off calibration's fit recovers the constants that made the jumps it is given, and
// its measurement reads a take-off speed and an apex off sampled signals.
#include "ascento/jump/calibration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "jump_test_util.hpp"

namespace ascento::jump {
namespace {

// Jumps made by a model with `truth`: their take-off speeds and apexes as a measurement gives
// them.
std::vector<JumpMeasurement> jumps_of(const testing::Configs& c, const TakeoffCalibration& truth) {
  const TakeoffModel model = make_takeoff_model(c.robot, c.config, truth);
  std::vector<JumpMeasurement> runs;
  for (const double scale : {0.07, 0.15, 0.25, 0.35, 0.5, 0.65, 0.85}) {
    const TakeoffPrediction p = model.predict(scale);
    runs.push_back(
        {.scale = scale, .takeoff_speed_m_s = p.takeoff_speed_m_s, .apex_m = p.wheel_apex_m});
  }
  return runs;
}

TEST(JumpCalibration, FitRecoversTheConstantsOfTheJumps) {
  const auto c = testing::load_configs();
  const TakeoffCalibration truth{.torque_efficiency = 0.92,
                                 .torque_offset_nm = 0.5,
                                 .liftoff_ratio = 0.80,
                                 .tuck_share = 0.70,
                                 .tuck_time_s = 0.12};
  const CalibrationFit fit = fit_calibration(c.robot, c.config, jumps_of(c, truth));
  EXPECT_NEAR(fit.calibration.torque_efficiency, truth.torque_efficiency, 0.01);
  EXPECT_NEAR(fit.calibration.torque_offset_nm, truth.torque_offset_nm, 0.1);
  EXPECT_NEAR(fit.calibration.liftoff_ratio, truth.liftoff_ratio, 0.005);
  EXPECT_NEAR(fit.calibration.tuck_share, truth.tuck_share, 0.02);
  EXPECT_NEAR(fit.calibration.tuck_time_s, truth.tuck_time_s, 0.005);
  EXPECT_LT(fit.speed_rms_m_s, 0.01);
  EXPECT_LT(fit.apex_rms_m, 0.003);
}

TEST(JumpCalibration, UncalibratedModelIsFarFromTheJumps) {
  // The point of calibrating: the rigid model misses these jumps by far more than the fit does.
  const auto c = testing::load_configs();
  const auto runs = jumps_of(c, {0.92, 0.5, 0.80, 0.70, 0.12});
  const TakeoffModel rigid = make_takeoff_model(c.robot, c.config, {});
  double worst = 0;
  for (const auto& r : runs)
    worst = std::max(worst, std::abs(rigid.apex_for_scale(r.scale) - r.apex_m));
  EXPECT_GT(worst, 0.05);
}

TEST(JumpCalibration, MeasuresTakeoffSpeedAndApex) {
  // Standing until 1 s, the body rising at 2 m/s from 0.9 s, the wheels off the floor from 1 s
  // to 1.4 s with the lowest point 0.25 m at its highest, then down again.
  JumpSeries s;
  for (int k = 0; k <= 2000; ++k) {
    const double t = k * 1e-3;
    const bool flying = t >= 1.0 - 1e-9 && t < 1.4 - 1e-9;
    s.t.push_back(t);
    s.wheels_on_ground.push_back(flying ? 0 : 2);
    s.z.push_back(0.5 + (t > 0.9 ? 2.0 * (t - 0.9) : 0.0));
    s.lowest_z.push_back(flying ? 0.25 * std::sin(M_PI * (t - 1.0) / 0.4) : 0.0);
  }
  const JumpMeasurement m = measure_jump(0.4, s);
  EXPECT_DOUBLE_EQ(m.scale, 0.4);
  EXPECT_NEAR(m.takeoff_time_s, 1.0, 1e-9);
  EXPECT_NEAR(m.takeoff_speed_m_s, 2.0, 1e-6);
  EXPECT_NEAR(m.flight_time_s, 0.4, 1e-9);
  EXPECT_NEAR(m.apex_m, 0.25, 1e-4);
  // A skip of the wheels shorter than 20 ms is not a flight; none at all is an error.
  EXPECT_THROW(measure_jump(0.4, s, 1.5), std::runtime_error);
}

TEST(JumpCalibration, RefusesTooFewJumpsOrABadScale) {
  const auto c = testing::load_configs();
  auto runs = jumps_of(c, {});
  runs.resize(2);
  EXPECT_THROW(fit_calibration(c.robot, c.config, runs), std::invalid_argument);
  runs = jumps_of(c, {});
  runs[0].scale = 1.5;
  EXPECT_THROW(fit_calibration(c.robot, c.config, runs), std::invalid_argument);
}

}  // namespace
}  // namespace ascento::jump
