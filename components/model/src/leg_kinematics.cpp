#include "ascento/model/leg_kinematics.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace ascento::model {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

double wrap(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a <= -kPi) a += 2 * kPi;
  return a;
}

}  // namespace

LegKinematics::LegKinematics(const LinkageParams& linkage, double wheel_radius_m,
                             double hip_angle_min_rad, double hip_angle_max_rad,
                             double height_min_m, double height_max_m, const KneeSpring& spring)
    : linkage_(linkage),
      spring_(spring),
      wheel_radius_(wheel_radius_m),
      q_min_(hip_angle_min_rad),
      q_max_(hip_angle_max_rad),
      h_min_(height_min_m),
      h_max_(height_max_m) {
  auto fail = [](const std::string& why) { throw std::invalid_argument(why); };
  const auto& l = linkage_;
  for (double v : {l.thigh_length_m, l.shank_length_m, l.shank_extension_m, l.coupler_length_m}) {
    if (!(v > 0) || !std::isfinite(v)) fail("linkage lengths must be finite and > 0");
  }
  if (l.branch != 1 && l.branch != -1) fail("linkage branch must be +1 or -1");
  if (!(wheel_radius_m > 0)) fail("wheel radius must be > 0");
  if (!(q_max_ > q_min_)) fail("hip angle range is empty (hip_angle_max <= hip_angle_min)");
  if (!(h_max_ > h_min_)) fail("height range is empty (height_max <= height_min)");
  if (!(spring_.stiffness_nm_rad >= 0) || !(spring_.preload_nm >= 0)) {
    fail("knee spring stiffness and preload must be >= 0");
  }
  // Sample the whole range densely: a closed chain with a monotonic h is what the height
  // controller's inverse and the jump's energy budget rely on; a linkage that passes through a
  // singular or folded configuration inside the range is a design error, not a runtime case.
  constexpr int kSamples = 2000;
  double prev_h = -std::numeric_limits<double>::infinity();
  for (int i = 0; i <= kSamples; ++i) {
    const double q = q_min_ + (q_max_ - q_min_) * i / kSamples;
    const LegPose p = pose(q);
    if (!p.valid) {
      std::ostringstream os;
      os << "linkage does not close at hip angle " << q << " rad (inside [" << q_min_ << ", "
         << q_max_ << "])";
      fail(os.str());
    }
    if (!(p.height_m > prev_h)) {
      std::ostringstream os;
      os << "leg height is not strictly increasing with the hip angle near q = " << q
         << " rad (h = " << p.height_m << " m)";
      fail(os.str());
    }
    prev_h = p.height_m;
  }
  reach_min_ = height(q_min_);
  reach_max_ = height(q_max_);
  if (h_min_ < reach_min_ - 1e-9 || h_max_ > reach_max_ + 1e-9) {
    std::ostringstream os;
    os << "height range [" << h_min_ << ", " << h_max_ << "] m is outside the linkage's reach ["
       << reach_min_ << ", " << reach_max_ << "] m over the hip range";
    fail(os.str());
  }
  psi_ext_ = pose(q_max_).knee_angle_rad;
  psi_sign_ = (wrap(pose(q_min_).knee_angle_rad - psi_ext_) >= 0) ? 1.0 : -1.0;
}

LegPose LegKinematics::pose(double q) const noexcept {
  return linkage_pose(linkage_, wheel_radius_, q);
}

LegPose linkage_pose(const LinkageParams& l, double wheel_radius, double q) noexcept {
  LegPose p;
  p.pivot_d = Eigen::Vector2d(l.coupler_pivot_x_m, l.coupler_pivot_z_m);
  p.knee_b = l.thigh_length_m * Eigen::Vector2d(std::cos(q), -std::sin(q));
  // C: intersection of the circles |C - B| = e and |C - D| = c, closed form.
  const Eigen::Vector2d bd = p.knee_b - p.pivot_d;
  const double d = bd.norm();
  const double e = l.shank_extension_m, c = l.coupler_length_m;
  if (!(d > 1e-12) || d > e + c || d < std::abs(e - c) || !std::isfinite(q)) {
    p.valid = false;
    p.knee_angle_rad = p.height_m = kNaN;
    p.coupler_c = p.wheel_w = Eigen::Vector2d::Constant(kNaN);
    return p;
  }
  const double a = (c * c - e * e + d * d) / (2 * d);  // along D->B from D
  const double hh = std::sqrt(std::max(0.0, c * c - a * a));
  const Eigen::Vector2d u = bd / d;
  const Eigen::Vector2d n(-u.y(), u.x());
  // cross(C - D, B - D) = hh * cross(n, u) * side = -hh * side: choose side for the branch sign.
  const double side = -static_cast<double>(l.branch);
  p.coupler_c = p.pivot_d + a * u + side * hh * n;
  const Eigen::Vector2d shank_dir = (p.knee_b - p.coupler_c) / e;
  p.wheel_w = p.knee_b + l.shank_length_m * shank_dir;
  const Eigen::Vector2d thigh_dir = p.knee_b / l.thigh_length_m;
  // Angle about +y from thigh to shank in the x-z plane: rotation about +y maps x to -z, so the
  // signed angle is atan2(-cross_xz, dot) with cross_xz = t.x*s.z - t.z*s.x.
  p.knee_angle_rad = std::atan2(-cross2(thigh_dir, shank_dir), thigh_dir.dot(shank_dir));
  p.height_m = wheel_radius - p.wheel_w.y();
  p.valid = true;
  return p;
}

LegJacobian LegKinematics::jacobian(double q) const noexcept {
  constexpr double kStep = 1e-6;
  LegJacobian j;
  const LegPose a = pose(q - kStep), b = pose(q + kStep);
  if (!a.valid || !b.valid) {
    j.valid = false;
    j.dwheel_dq = Eigen::Vector2d::Constant(kNaN);
    j.dh_dq = j.dknee_dq = kNaN;
    return j;
  }
  j.valid = true;
  j.dwheel_dq = (b.wheel_w - a.wheel_w) / (2 * kStep);
  j.dh_dq = (b.height_m - a.height_m) / (2 * kStep);
  j.dknee_dq = wrap(b.knee_angle_rad - a.knee_angle_rad) / (2 * kStep);
  return j;
}

double LegKinematics::height(double q) const noexcept { return pose(q).height_m; }

double LegKinematics::hip_angle_for_height(double h) const noexcept {
  if (std::isnan(h)) return kNaN;
  if (h <= reach_min_) return q_min_;
  if (h >= reach_max_) return q_max_;
  // h(q) is strictly increasing on [q_min, q_max] (checked at construction): keep a bracket and
  // take Newton steps only while they stay inside it.
  double lo = q_min_, hi = q_max_;
  double q = q_min_ + (q_max_ - q_min_) * (h - reach_min_) / (reach_max_ - reach_min_);
  for (int it = 0; it < 60; ++it) {
    const double f = height(q) - h;
    if (std::abs(f) < 1e-12) break;
    if (f > 0)
      hi = q;
    else
      lo = q;
    const double slope = jacobian(q).dh_dq;
    double next = (slope > 0) ? q - f / slope : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (hi - lo < 1e-13) break;
    q = next;
  }
  return q;
}

double LegKinematics::vertical_force_from_hip_torque(double q, double tau) const noexcept {
  const double r = jacobian(q).dh_dq;
  if (!(std::abs(r) > 1e-9)) return kNaN;
  return tau / r;
}

double LegKinematics::hip_torque_for_vertical_force(double q, double force) const noexcept {
  return force * jacobian(q).dh_dq;
}

double LegKinematics::spring_knee_torque(double q) const noexcept {
  const double flex = psi_sign_ * wrap(pose(q).knee_angle_rad - psi_ext_);
  return spring_.preload_nm + spring_.stiffness_nm_rad * flex;
}

double LegKinematics::spring_hip_torque(double q) const noexcept {
  // U(flex) = preload*flex + k flex^2/2; hip torque = -dU/dq = -tau_knee * dflex/dq.
  const double dflex_dq = psi_sign_ * jacobian(q).dknee_dq;
  return -spring_knee_torque(q) * dflex_dq;
}

double LegKinematics::spring_energy(double q) const noexcept {
  const double flex = psi_sign_ * wrap(pose(q).knee_angle_rad - psi_ext_);
  return spring_.preload_nm * flex + 0.5 * spring_.stiffness_nm_rad * flex * flex;
}

}  // namespace ascento::model
