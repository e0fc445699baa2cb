#include "ascento/model/budget.hpp"

#include <cmath>
#include <stdexcept>

#include "ascento/model/pendulum.hpp"

namespace ascento::model {

JumpBudget jump_budget(const RobotParams& r, const LegKinematics& legs, double dt) {
  JumpBudget b;
  const double g = r.gravity_m_s2;
  const double m = r.total_mass_kg - 2 * r.wheel_mass_kg;  // body and legs
  b.moving_mass_kg = m;
  b.start_height_m = r.height_min_m;
  b.takeoff_height_m = r.height_max_m;
  double h = r.height_min_m, hd = 0, t = 0;
  double q = legs.hip_angle_for_height(h);
  const double q_end = legs.hip_angle_for_height(r.height_max_m);
  b.spring_energy_j = 2 * (legs.spring_energy(q) - legs.spring_energy(q_end));
  auto leg_force = [&](double qq, double qd, double& hip_tau, double& damp_tau) {
    const double ratio = legs.jacobian(qq).dh_dq;
    hip_tau = r.hip_motor.available_torque(qd);
    damp_tau = r.hip_motor.viscous_damping_nm_s_rad * qd;
    return 2 * (hip_tau + legs.spring_hip_torque(qq) - damp_tau) / ratio;
  };
  double tau0, d0;
  if (leg_force(q, 0, tau0, d0) <= m * g) {
    throw std::invalid_argument(
        "jump_budget: the legs cannot lift the robot from the lowest height");
  }
  // Semi-implicit Euler in h: the hip speed follows from hd through the linkage ratio.
  while (q < q_end && t < 2.0) {
    const double ratio = legs.jacobian(q).dh_dq;
    const double qd = hd / ratio;
    double tau, damp;
    const double f = leg_force(q, qd, tau, damp);
    hd += (f / m - g) * dt;
    const double dh = hd * dt;
    const double dq = dh / ratio;
    b.hip_work_j += 2 * tau * dq;
    b.damping_loss_j += 2 * damp * dq;
    h += dh;
    q = legs.hip_angle_for_height(std::min(h, r.height_max_m));
    t += dt;
    b.peak_hip_speed_rad_s = std::max(b.peak_hip_speed_rad_s, qd);
    if (qd > r.hip_motor.corner_speed_rad_s) b.time_speed_limited_s += dt;
    if (h >= r.height_max_m) break;
  }
  b.extension_time_s = t;
  b.potential_gain_j = m * g * (r.height_max_m - r.height_min_m);
  b.takeoff_speed_m_s = hd;
  b.takeoff_kinetic_j = 0.5 * m * hd * hd;
  b.liftoff_speed_m_s = m * hd / r.total_mass_kg;
  b.com_apex_rise_m = b.liftoff_speed_m_s * b.liftoff_speed_m_s / (2 * g);
  b.flight_time_to_apex_s = b.liftoff_speed_m_s / g;
  b.retraction_time_s = (q_end - legs.hip_angle_for_height(r.height_min_m)) /
                        (0.5 * (r.hip_motor.corner_speed_rad_s + r.hip_motor.max_speed_rad_s));
  // Retracting in flight moves the wheels toward the CoM: they rise by the retraction times the
  // moving mass's share (the body drops by the rest).
  const double retract =
      (b.retraction_time_s <= b.flight_time_to_apex_s)
          ? (r.height_max_m - r.height_min_m)
          : (r.height_max_m - r.height_min_m) * b.flight_time_to_apex_s / b.retraction_time_s;
  b.wheel_clearance_m = b.com_apex_rise_m + retract * m / r.total_mass_kg;
  return b;
}

TorqueBudget torque_budget(const RobotParams& r, const LegKinematics& legs, double h) {
  TorqueBudget b;
  const PendulumParams p = make_pendulum(r, legs, h);
  b.height_m = p.height_m;
  b.com_height_m = p.com_distance_m;
  const double g = r.gravity_m_s2, M = p.mass_kg, l = p.com_distance_m;
  const double u = 2 * r.wheel_motor.peak_torque_nm;
  b.static_tilt_limit_rad = std::asin(std::min(1.0, u / (M * g * l)));
  // Steady acceleration a at constant tilt: forward u = r m_ss a; pitch u = M l (g sin - a cos).
  const double m_ss = M + 2 * (r.wheel_mass_kg +
                               r.wheel_spin_inertia_kg_m2 / (r.wheel_radius_m * r.wheel_radius_m));
  b.max_acceleration_m_s2 = u / (r.wheel_radius_m * m_ss);
  const double a = b.max_acceleration_m_s2;
  // g sin(x) - a cos(x) = u / (M l): solve for x.
  const double k = u / (M * l), amp = std::hypot(g, a);
  b.tilt_at_max_acceleration_rad = std::asin(std::min(1.0, k / amp)) + std::atan2(a, g);
  const double q = legs.hip_angle_for_height(p.height_m);
  const double per_leg = 0.5 * M * g;
  b.hold_torque_per_hip_nm = legs.hip_torque_for_vertical_force(q, per_leg);
  b.spring_hip_torque_nm = legs.spring_hip_torque(q);
  b.top_speed_m_s = r.wheel_motor.max_speed_rad_s * r.wheel_radius_m;
  return b;
}

}  // namespace ascento::model
