#include "ascento/jump/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "ascento/model/leg_kinematics.hpp"

namespace ascento::jump {

namespace {

double sq(double x) { return x * x; }

}  // namespace

JumpMeasurement measure_jump(double scale, const JumpSeries& s, double after_s) {
  JumpMeasurement m;
  m.scale = scale;
  const std::size_t n = s.t.size();
  for (std::size_t i = 1; i < n; ++i) {
    if (s.t[i] < after_s || s.wheels_on_ground[i] > 0 || s.wheels_on_ground[i - 1] == 0) continue;
    std::size_t end = i;
    while (end < n && s.wheels_on_ground[end] == 0) ++end;
    if (end >= n || s.t[end] - s.t[i] < 0.02) continue;  // a skip, or no touchdown in the run
    // The body's vertical speed: the least-squares slope of z over the 5 ms before lift-off.
    double st = 0, sz = 0, stt = 0, stz = 0;
    int k = 0;
    for (std::size_t j = i; j-- > 0 && s.t[i] - s.t[j] <= 0.005 + 1e-9;) {
      if (!std::isfinite(s.z[j])) continue;
      st += s.t[j];
      sz += s.z[j];
      stt += s.t[j] * s.t[j];
      stz += s.t[j] * s.z[j];
      ++k;
    }
    if (k < 3) throw std::runtime_error("measure_jump: fewer than 3 samples of z before lift-off");
    m.takeoff_time_s = s.t[i];
    m.takeoff_speed_m_s = (k * stz - st * sz) / (k * stt - st * st);
    m.flight_time_s = s.t[end] - s.t[i];
    m.apex_m = -std::numeric_limits<double>::infinity();
    for (std::size_t j = i; j < end; ++j)
      if (std::isfinite(s.lowest_z[j])) m.apex_m = std::max(m.apex_m, s.lowest_z[j]);
    return m;
  }
  throw std::runtime_error(
      "measure_jump: no flight of at least 20 ms after t = " + std::to_string(after_s) + " s");
}

TakeoffModel make_takeoff_model(const model::RobotParams& robot, const JumpConfig& config,
                                const TakeoffCalibration& calibration) {
  return TakeoffModel(robot, model::make_leg_kinematics(robot), config.retract_height_m,
                      config.takeoff_height_m, config.flight_height_m, config.predict_dt_s,
                      calibration);
}

CalibrationFit fit_calibration(const model::RobotParams& robot, const JumpConfig& config,
                               const std::vector<JumpMeasurement>& runs) {
  if (runs.size() < 3)
    throw std::invalid_argument("fit_calibration: at least 3 jumps are needed (got " +
                                std::to_string(runs.size()) + ")");
  for (const auto& r : runs)
    if (!(r.scale > 0 && r.scale <= 1))
      throw std::invalid_argument("fit_calibration: scale " + std::to_string(r.scale) +
                                  " outside (0, 1]");
  const auto legs = model::make_leg_kinematics(robot);
  auto residuals = [&](double eff, double off, double dt) {
    const TakeoffCalibration cal{eff, off, 0.0, 1.0, 0.0};
    std::vector<double> r;
    for (const auto& run : runs) {
      const auto p = predict_extension(robot, legs, config.retract_height_m,
                                       config.takeoff_height_m, dt, cal, run.scale);
      r.push_back(p.takeoff_speed_m_s - run.takeoff_speed_m_s);
    }
    return r;
  };
  auto cost = [](const std::vector<double>& r) {
    double c = 0;
    for (const double x : r) c += x * x;
    return c;
  };
  // The extension: efficiency and offset from a coarse grid, then Gauss-Newton on the speeds
  // (finite-difference Jacobian), each step halved until it lowers the cost.
  double best_eff = 1, best_off = 0, best = std::numeric_limits<double>::infinity();
  const double coarse_dt = std::max(config.predict_dt_s, 5e-4);
  for (double eff = 0.5; eff <= 1.3 + 1e-9; eff += 0.05) {
    for (double off = -3.0; off <= 3.0 + 1e-9; off += 0.5) {
      const double c = cost(residuals(eff, off, coarse_dt));
      if (c < best) best = c, best_eff = eff, best_off = off;
    }
  }
  const double dt = config.predict_dt_s;
  std::vector<double> r = residuals(best_eff, best_off, dt);
  best = cost(r);
  for (int iter = 0; iter < 30; ++iter) {
    const auto re = residuals(best_eff + 1e-3, best_off, dt);
    const auto ro = residuals(best_eff, best_off + 1e-2, dt);
    double a11 = 0, a12 = 0, a22 = 0, b1 = 0, b2 = 0;
    for (std::size_t i = 0; i < r.size(); ++i) {
      const double je = (re[i] - r[i]) / 1e-3, jo = (ro[i] - r[i]) / 1e-2;
      a11 += je * je, a12 += je * jo, a22 += jo * jo;
      b1 += je * r[i], b2 += jo * r[i];
    }
    const double det = a11 * a22 - a12 * a12;
    if (!(std::abs(det) > 1e-12)) break;
    double de = -(a22 * b1 - a12 * b2) / det, d_off = -(a11 * b2 - a12 * b1) / det;
    bool lowered = false;
    for (int half = 0; half < 8 && !lowered; ++half, de /= 2, d_off /= 2) {
      const auto rn = residuals(best_eff + de, best_off + d_off, dt);
      if (cost(rn) < best) {
        best_eff += de, best_off += d_off, r = rn, best = cost(rn), lowered = true;
      }
    }
    if (!lowered || (std::abs(de) < 1e-5 && std::abs(d_off) < 1e-4)) break;
  }
  CalibrationFit fit;
  fit.calibration.torque_efficiency = std::clamp(best_eff, 0.3, 1.5);
  fit.calibration.torque_offset_nm = std::clamp(best_off, -5.0, 5.0);
  fit.speed_rms_m_s = std::sqrt(best / static_cast<double>(runs.size()));

  // The flight from the measured take-off speeds v: apex = (r v)^2 / 2g + share x geometric
  // lift x min(1, time to apex / tuck time), r the lift-off ratio. For each r and tuck time the
  // share is linear (closed form); r and the time on a grid.
  const double g = robot.gravity_m_s2;
  const double geometric = (config.takeoff_height_m - config.flight_height_m) *
                           (robot.total_mass_kg - 2 * robot.wheel_mass_kg) / robot.total_mass_kg;
  best = std::numeric_limits<double>::infinity();
  for (double ratio = 0.5; ratio <= 1.0 + 1e-9; ratio += 0.002) {
    for (double tt = 0.01; tt <= 0.6 + 1e-9; tt += 0.002) {
      double sxy = 0, sxx = 0;
      for (const auto& r : runs) {
        const double v = ratio * r.takeoff_speed_m_s;
        const double x = geometric * std::min(1.0, v / g / tt);
        sxy += x * (r.apex_m - v * v / (2 * g));
        sxx += x * x;
      }
      const double share = std::clamp(sxx > 0 ? sxy / sxx : 0.0, 0.0, 1.0);
      double c = 0;
      for (const auto& r : runs) {
        const double v = ratio * r.takeoff_speed_m_s;
        c += sq(v * v / (2 * g) + share * geometric * std::min(1.0, v / g / tt) - r.apex_m);
      }
      if (c < best) {
        best = c;
        fit.calibration.liftoff_ratio = ratio;
        fit.calibration.tuck_share = share;
        fit.calibration.tuck_time_s = tt;
      }
    }
  }

  const TakeoffModel model = make_takeoff_model(robot, config, fit.calibration);
  double s2 = 0;
  for (const auto& r : runs) {
    const double e = model.apex_for_scale(r.scale) - r.apex_m;
    s2 += e * e;
    fit.apex_max_m = std::max(fit.apex_max_m, std::abs(e));
  }
  fit.apex_rms_m = std::sqrt(s2 / static_cast<double>(runs.size()));
  return fit;
}

}  // namespace ascento::jump
