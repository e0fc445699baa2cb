#include "ascento/jump/takeoff_model.hpp"

#include <algorithm>
#include <cmath>

namespace ascento::jump {

TakeoffModel::TakeoffModel(const model::RobotParams& robot, const model::LegKinematics& legs,
                           double h0, double h1, double hf, double dt,
                           const TakeoffCalibration& calibration)
    : robot_(robot), legs_(legs), h0_(h0), h1_(h1), hf_(hf), dt_(dt), cal_(calibration) {
  for (int i = 0; i < kTableSize; ++i) {
    apex_[i] = predict(static_cast<double>(i) / (kTableSize - 1)).wheel_apex_m;
  }
  // The apex must not fall with more torque; integration noise could make it wiggle by a hair.
  for (int i = 1; i < kTableSize; ++i) apex_[i] = std::max(apex_[i], apex_[i - 1]);
}

TakeoffPrediction predict_extension(const model::RobotParams& robot,
                                    const model::LegKinematics& legs, double h0, double h1,
                                    double dt, const TakeoffCalibration& cal,
                                    double scale) noexcept {
  TakeoffPrediction p;
  const double g = robot.gravity_m_s2;
  const double m = robot.total_mass_kg - 2 * robot.wheel_mass_kg;
  const double damping = robot.hip_motor.viscous_damping_nm_s_rad;
  scale = std::clamp(scale, 0.0, 1.0);
  double h = h0, hd = 0, t = 0;
  double q = legs.hip_angle_for_height(h);
  // Semi-implicit Euler in h, as model::jump_budget: the hip speed follows through dh/dq.
  while (h < h1 && t < 2.0) {
    const double ratio = legs.jacobian(q).dh_dq;
    const double qd = hd / ratio;
    const double tau =
        cal.torque_efficiency * scale * robot.hip_motor.available_torque(qd) + cal.torque_offset_nm;
    const double force = 2 * (tau + legs.spring_hip_torque(q) - damping * qd) / ratio;
    // The floor can only push: a profile too weak to lift the robot leaves it standing.
    hd = std::max(0.0, hd + (force / m - g) * dt);
    h += hd * dt;
    q = legs.hip_angle_for_height(std::min(h, h1));
    t += dt;
  }
  p.extension_time_s = t;
  if (h < h1) return p;  // never reached the take-off height
  p.takeoff_speed_m_s = hd;
  // The pick-up: momentum kept between the moving mass and the wheels, unless calibrated.
  p.liftoff_speed_m_s = (cal.liftoff_ratio > 0 ? cal.liftoff_ratio : m / robot.total_mass_kg) * hd;
  p.com_rise_m = p.liftoff_speed_m_s * p.liftoff_speed_m_s / (2 * g);
  return p;
}

TakeoffPrediction TakeoffModel::predict_extension(double scale) const noexcept {
  return jump::predict_extension(robot_, legs_, h0_, h1_, dt_, cal_, scale);
}

double TakeoffModel::tuck_lift_m(double liftoff_speed_m_s) const noexcept {
  const double m = robot_.total_mass_kg - 2 * robot_.wheel_mass_kg;
  const double time_to_apex = liftoff_speed_m_s / robot_.gravity_m_s2;
  const double tuck_time =
      cal_.tuck_time_s > 0
          ? cal_.tuck_time_s
          : std::abs(legs_.hip_angle_for_height(h1_) - legs_.hip_angle_for_height(hf_)) /
                (0.5 * (robot_.hip_motor.corner_speed_rad_s + robot_.hip_motor.max_speed_rad_s));
  const double share = tuck_time <= time_to_apex ? 1.0 : time_to_apex / tuck_time;
  return cal_.tuck_share * (h1_ - hf_) * share * m / robot_.total_mass_kg;
}

TakeoffPrediction TakeoffModel::predict(double scale) const noexcept {
  TakeoffPrediction p = predict_extension(scale);
  if (p.takeoff_speed_m_s <= 0) return p;
  p.tuck_lift_m = tuck_lift_m(p.liftoff_speed_m_s);
  p.wheel_apex_m = p.com_rise_m + p.tuck_lift_m;
  return p;
}

double TakeoffModel::apex_for_scale(double scale) const noexcept {
  const double x = std::clamp(scale, 0.0, 1.0) * (kTableSize - 1);
  const int i = std::min(static_cast<int>(x), kTableSize - 2);
  const double f = x - i;
  return apex_[i] + f * (apex_[i + 1] - apex_[i]);
}

double TakeoffModel::scale_for_apex(double apex_m) const noexcept {
  if (!(apex_m > apex_[0])) return 0.0;
  for (int i = 1; i < kTableSize; ++i) {
    if (apex_[i] >= apex_m) {
      // Below the first scale that lifts the robot at all there is nothing to interpolate.
      if (apex_[i - 1] <= 0) return static_cast<double>(i) / (kTableSize - 1);
      const double span = apex_[i] - apex_[i - 1];
      const double f = span > 0 ? (apex_m - apex_[i - 1]) / span : 1.0;
      return std::min(1.0, (i - 1 + f) / (kTableSize - 1));
    }
  }
  return 1.0;
}

}  // namespace ascento::jump
