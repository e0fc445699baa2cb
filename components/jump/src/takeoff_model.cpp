#include "ascento/jump/takeoff_model.hpp"

#include <algorithm>
#include <cmath>

namespace ascento::jump {

TakeoffModel::TakeoffModel(const model::RobotParams& robot, const model::LegKinematics& legs,
                           double h0, double h1, double hf, double dt)
    : robot_(robot), legs_(legs), h0_(h0), h1_(h1), hf_(hf), dt_(dt) {
  for (int i = 0; i < kTableSize; ++i) {
    apex_[i] = predict(static_cast<double>(i) / (kTableSize - 1)).wheel_apex_m;
  }
  // The apex must not fall with more torque; integration noise could make it wiggle by a hair.
  for (int i = 1; i < kTableSize; ++i) apex_[i] = std::max(apex_[i], apex_[i - 1]);
}

TakeoffPrediction TakeoffModel::predict(double scale) const noexcept {
  TakeoffPrediction p;
  const double g = robot_.gravity_m_s2;
  const double m = robot_.total_mass_kg - 2 * robot_.wheel_mass_kg;
  const double damping = robot_.hip_motor.viscous_damping_nm_s_rad;
  scale = std::clamp(scale, 0.0, 1.0);
  double h = h0_, hd = 0, t = 0;
  double q = legs_.hip_angle_for_height(h);
  // Semi-implicit Euler in h, as model::jump_budget: the hip speed follows through dh/dq.
  while (h < h1_ && t < 2.0) {
    const double ratio = legs_.jacobian(q).dh_dq;
    const double qd = hd / ratio;
    const double tau = scale * robot_.hip_motor.available_torque(qd);
    const double force = 2 * (tau + legs_.spring_hip_torque(q) - damping * qd) / ratio;
    // The floor can only push: a profile too weak to lift the robot leaves it standing.
    hd = std::max(0.0, hd + (force / m - g) * dt_);
    h += hd * dt_;
    q = legs_.hip_angle_for_height(std::min(h, h1_));
    t += dt_;
  }
  p.extension_time_s = t;
  if (h < h1_) return p;  // never reached the take-off height
  p.takeoff_speed_m_s = hd;
  p.liftoff_speed_m_s = m * hd / robot_.total_mass_kg;
  p.com_rise_m = p.liftoff_speed_m_s * p.liftoff_speed_m_s / (2 * g);
  const double time_to_apex = p.liftoff_speed_m_s / g;
  const double retract_time =
      std::abs(legs_.hip_angle_for_height(h1_) - legs_.hip_angle_for_height(hf_)) /
      (0.5 * (robot_.hip_motor.corner_speed_rad_s + robot_.hip_motor.max_speed_rad_s));
  const double share = retract_time <= time_to_apex ? 1.0 : time_to_apex / retract_time;
  p.wheel_apex_m = p.com_rise_m + (h1_ - hf_) * share * m / robot_.total_mass_kg;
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
      const double span = apex_[i] - apex_[i - 1];
      const double f = span > 0 ? (apex_m - apex_[i - 1]) / span : 1.0;
      // Rounded up to the next table entry's side: linear interpolation of a convex curve would
      // otherwise fall a little short of the requested apex.
      return std::min(1.0, (i - 1 + f) / (kTableSize - 1) + 0.5 / (kTableSize - 1));
    }
  }
  return 1.0;
}

}  // namespace ascento::jump
