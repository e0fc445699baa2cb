// The two-wheeled inverted pendulum at a fixed leg configuration (paper III-C).
//
// Generalised coordinates q = [theta, s, gamma]:
//   theta  body pitch (rad), rotation of the body about its +y axis from upright, + leaning forward
//   s      distance travelled by the axle midpoint along the heading (m), + forward
//   gamma  heading (rad), rotation about world +z, + turning left
// Velocities qd = [theta_dot, v, omega] (rad/s, m/s, rad/s). Full state X = [q; qd].
// Inputs u = [left, right] wheel motor torques (Nm), acting between body and wheel; positive
// drives the wheel forward (and pitches the body backward by reaction).
//
// Bodies: two wheels (mass at the axle, spin inertia, tilt inertia) and one substitute pendulum
// (body + both legs frozen at the leg height h): mass M, CoM at distance l from the axle
// midpoint, at angle phi0 from the body z axis (+ forward), inertia tensor about its CoM in the
// body frame. The pendulum's tilt from vertical is theta + phi0, so the upright equilibrium is
// theta_eq = -phi0 (a fraction of a degree here; the linkage keeps the CoM over the axle).
//
// No-slip rolling on flat ground; the wheels' vertical motion and the legs' dynamics are
// neglected (paper III-B). M(q) qdd = f(q, qd, u) includes the non-holonomic (yaw-forward)
// coupling terms, which do no work: with zero torque and damping, energy() is conserved.
// Every function here is noexcept and does not allocate.
#pragma once

#include <Eigen/Core>

#include "ascento/model/leg_kinematics.hpp"
#include "ascento/model/robot_params.hpp"

namespace ascento::model {

using Vector2 = Eigen::Vector2d;
using Vector3 = Eigen::Vector3d;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix3 = Eigen::Matrix3d;

struct PendulumParams {
  double height_m = 0;                      // leg height it was built for
  double hip_angle_rad = 0;                 // hip angle of that height
  double mass_kg = 0;                       // M: body and both legs (wheels excluded)
  double com_distance_m = 0;                // l: axle midpoint to the substitute CoM
  double com_angle_rad = 0;                 // phi0: axle->CoM line from the body z axis, + forward
  Matrix3 inertia_kg_m2 = Matrix3::Zero();  // about the substitute CoM, body frame axes
  double wheel_mass_kg = 0;                 // each
  double wheel_radius_m = 0;
  double wheel_spin_inertia_kg_m2 = 0;
  double wheel_tilt_inertia_kg_m2 = 0;
  double track_width_m = 0;
  double wheel_damping_nm_s_rad = 0;  // viscous, on the wheel's speed relative to the body
  double gravity_m_s2 = 9.81;

  double theta_eq() const noexcept { return -com_angle_rad; }
};

// The substitute pendulum at leg height h (both legs at the same height), from the robot's
// masses and inertias and the leg kinematics. h is clamped to the kinematics' reach.
PendulumParams make_pendulum(const RobotParams& robot, const LegKinematics& legs, double height_m);

// M(q) (3x3, symmetric positive definite) and f(q, qd, u) with M qdd = f.
Matrix3 mass_matrix(const PendulumParams& p, const Vector3& q) noexcept;
Vector3 forcing(const PendulumParams& p, const Vector3& q, const Vector3& qd,
                const Vector2& u) noexcept;
// dX/dt for X = [q; qd].
Vector6 dynamics(const PendulumParams& p, const Vector6& x, const Vector2& u) noexcept;
// Kinetic plus potential energy (J), potential zero with the CoM at the axle's height.
double energy(const PendulumParams& p, const Vector6& x) noexcept;
// One classical Runge-Kutta 4 step of length dt (s) with u held constant.
Vector6 rk4_step(const PendulumParams& p, const Vector6& x, const Vector2& u, double dt) noexcept;

}  // namespace ascento::model
