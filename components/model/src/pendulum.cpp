#include "ascento/model/pendulum.hpp"

#include <algorithm>
#include <cmath>

namespace ascento::model {
namespace {

// Inertia of a point-mass offset r (body frame): m (|r|^2 I - r r^T).
Matrix3 parallel_axis(double m, const Vector3& r) {
  return m * (r.squaredNorm() * Matrix3::Identity() - r * r.transpose());
}

// Inertia of a slender rod of mass m from a to b about its own centre.
Matrix3 rod_inertia(double m, const Vector3& a, const Vector3& b) {
  const Vector3 d = b - a;
  const double len = d.norm();
  if (len <= 0) return Matrix3::Zero();
  const Vector3 u = d / len;
  return m * len * len / 12.0 * (Matrix3::Identity() - u * u.transpose());
}

// Yaw inertia of the pendulum (about world z through its CoM) at pitch theta, and d/dtheta.
// The body's z axis is tilted by theta about y: world z in body axes is e = (-sin, 0, cos).
void yaw_inertia(const Matrix3& I, double theta, double& value, double& derivative) {
  const double s = std::sin(theta), c = std::cos(theta);
  value = I(0, 0) * s * s + I(2, 2) * c * c - 2 * I(0, 2) * s * c;
  derivative = 2 * (I(0, 0) - I(2, 2)) * s * c - 2 * I(0, 2) * (c * c - s * s);
}

}  // namespace

PendulumParams make_pendulum(const RobotParams& r, const LegKinematics& legs, double height_m) {
  PendulumParams p;
  const double h = std::clamp(height_m, legs.reach_min(), legs.reach_max());
  const double q = legs.hip_angle_for_height(h);
  const LegPose pose = legs.pose(q);
  p.height_m = h;
  p.hip_angle_rad = q;

  // Parts in the body frame (x, y, z); legs lie in the wheels' planes y = +-track/2.
  struct Part {
    double m;
    Vector3 c;
    Matrix3 i_own;
  };
  Part parts[7];
  int n = 0;
  parts[n++] = {r.body_mass_kg, r.body_com_m, r.body_inertia_kg_m2.asDiagonal()};
  auto v3 = [](const Eigen::Vector2d& xz, double y) { return Vector3(xz.x(), y, xz.y()); };
  for (double y : {0.5 * r.track_width_m, -0.5 * r.track_width_m}) {
    const Vector3 a(0, y, 0), b = v3(pose.knee_b, y), c = v3(pose.coupler_c, y),
                              d = v3(pose.pivot_d, y), w = v3(pose.wheel_w, y);
    parts[n++] = {r.thigh_mass_kg, 0.5 * (a + b), rod_inertia(r.thigh_mass_kg, a, b)};
    parts[n++] = {r.shank_mass_kg, 0.5 * (c + w), rod_inertia(r.shank_mass_kg, c, w)};
    parts[n++] = {r.coupler_mass_kg, 0.5 * (d + c), rod_inertia(r.coupler_mass_kg, d, c)};
  }
  double m = 0;
  Vector3 mc = Vector3::Zero();
  for (int i = 0; i < n; ++i) {
    m += parts[i].m;
    mc += parts[i].m * parts[i].c;
  }
  const Vector3 com = mc / m;
  Matrix3 inertia = Matrix3::Zero();
  for (int i = 0; i < n; ++i) {
    inertia += parts[i].i_own + parallel_axis(parts[i].m, parts[i].c - com);
  }
  const Vector3 axle(pose.wheel_w.x(), 0, pose.wheel_w.y());
  const Vector3 rel = com - axle;
  p.mass_kg = m;
  p.com_distance_m = std::hypot(rel.x(), rel.z());
  p.com_angle_rad = std::atan2(rel.x(), rel.z());
  // Symmetric left/right: the products of inertia with y vanish exactly.
  inertia(0, 1) = inertia(1, 0) = inertia(1, 2) = inertia(2, 1) = 0;
  p.inertia_kg_m2 = inertia;
  p.wheel_mass_kg = r.wheel_mass_kg;
  p.wheel_radius_m = r.wheel_radius_m;
  p.wheel_spin_inertia_kg_m2 = r.wheel_spin_inertia_kg_m2;
  p.wheel_tilt_inertia_kg_m2 = r.wheel_tilt_inertia_kg_m2;
  p.track_width_m = r.track_width_m;
  p.wheel_damping_nm_s_rad = r.wheel_motor.viscous_damping_nm_s_rad;
  p.gravity_m_s2 = r.gravity_m_s2;
  return p;
}

Matrix3 mass_matrix(const PendulumParams& p, const Vector3& q) noexcept {
  const double M = p.mass_kg, l = p.com_distance_m, r = p.wheel_radius_m;
  const double b = p.track_width_m;
  const double vt = q(0) + p.com_angle_rad;  // pendulum tilt from vertical
  double iyaw, diyaw;
  yaw_inertia(p.inertia_kg_m2, q(0), iyaw, diyaw);
  const double wheel_eq = p.wheel_mass_kg + p.wheel_spin_inertia_kg_m2 / (r * r);
  Matrix3 m = Matrix3::Zero();
  m(0, 0) = M * l * l + p.inertia_kg_m2(1, 1);
  m(0, 1) = m(1, 0) = M * l * std::cos(vt);
  m(1, 1) = M + 2 * wheel_eq;
  m(2, 2) = wheel_eq * b * b / 2 + 2 * p.wheel_tilt_inertia_kg_m2 +
            M * l * l * std::sin(vt) * std::sin(vt) + iyaw;
  return m;
}

Vector3 forcing(const PendulumParams& p, const Vector3& q, const Vector3& qd,
                const Vector2& u) noexcept {
  const double M = p.mass_kg, l = p.com_distance_m, r = p.wheel_radius_m, g = p.gravity_m_s2;
  const double b = p.track_width_m;
  const double vt = q(0) + p.com_angle_rad;
  const double s = std::sin(vt), c = std::cos(vt);
  double iyaw, diyaw;
  yaw_inertia(p.inertia_kg_m2, q(0), iyaw, diyaw);
  const double dmyy = 2 * M * l * l * s * c + diyaw;  // dM_gamma_gamma / dtheta
  const double td = qd(0), v = qd(1), w = qd(2);
  // Wheel speeds relative to the body (motor shaft speeds), for the viscous damping.
  const double rel_l = (v - 0.5 * b * w) / r - td;
  const double rel_r = (v + 0.5 * b * w) / r - td;
  const double tl = u(0) - p.wheel_damping_nm_s_rad * rel_l;
  const double tr = u(1) - p.wheel_damping_nm_s_rad * rel_r;
  // Generalised forces of the motor torques (virtual work on the relative wheel angles).
  const double q_theta = -(tl + tr);
  const double q_s = (tl + tr) / r;
  const double q_gamma = 0.5 * b / r * (tr - tl);
  Vector3 f;
  f(0) = q_theta + M * g * l * s + 0.5 * dmyy * w * w;
  // Forward: centripetal terms of the pitching and of the CoM's sideways velocity when yawing.
  f(1) = q_s + M * l * s * (td * td + w * w);
  // Yaw: change of yaw inertia with pitch, and the moment of the forward momentum of the
  // CoM offset about the moving axle (non-holonomic coupling).
  f(2) = q_gamma - dmyy * td * w - M * l * s * v * w;
  return f;
}

Vector6 dynamics(const PendulumParams& p, const Vector6& x, const Vector2& u) noexcept {
  const Vector3 q = x.head<3>(), qd = x.tail<3>();
  const Matrix3 m = mass_matrix(p, q);
  const Vector3 f = forcing(p, q, qd, u);
  // M is block diagonal: a 2x2 (theta, s) block and the yaw entry.
  const double det = m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0);
  Vector6 dx;
  dx.head<3>() = qd;
  dx(3) = (m(1, 1) * f(0) - m(0, 1) * f(1)) / det;
  dx(4) = (m(0, 0) * f(1) - m(1, 0) * f(0)) / det;
  dx(5) = f(2) / m(2, 2);
  return dx;
}

double energy(const PendulumParams& p, const Vector6& x) noexcept {
  const Vector3 q = x.head<3>(), qd = x.tail<3>();
  const double kinetic = 0.5 * qd.dot(mass_matrix(p, q) * qd);
  const double potential =
      p.mass_kg * p.gravity_m_s2 * p.com_distance_m * std::cos(q(0) + p.com_angle_rad);
  return kinetic + potential;
}

Vector6 rk4_step(const PendulumParams& p, const Vector6& x, const Vector2& u, double dt) noexcept {
  const Vector6 k1 = dynamics(p, x, u);
  const Vector6 k2 = dynamics(p, x + 0.5 * dt * k1, u);
  const Vector6 k3 = dynamics(p, x + 0.5 * dt * k2, u);
  const Vector6 k4 = dynamics(p, x + dt * k3, u);
  return x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
}

}  // namespace ascento::model
