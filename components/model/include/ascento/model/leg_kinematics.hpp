// Planar kinematics of one Ascento leg: a closed four-bar chain (the paper's "three-bar linkage":
// three moving bars and the body) that moves the wheel axle along an approximately straight
// vertical line through the centre of mass (paper II-A, Fig. 2).
//
// Frame: the body's sagittal plane, origin at the hip axis A, x forward, z up (body frame B of
// idl/sensors.idl without y). All lengths in m, angles in rad, torques in Nm, forces in N.
//
// Chain (both legs identical; the right leg is the mirror image in y, same numbers):
//   A  hip axis (origin), driven by the hip motor.
//   B  knee: B = A + thigh_length * (cos q, -sin q). The hip angle q is the thigh's rotation about
//      the body's +y axis, measured from the body's +x axis; q grows as the thigh swings down.
//      Increasing q extends the leg (lowers the wheel) over the working range; this is the
//      leg-model convention of HipState.position_rad.
//   D  coupler pivot on the body, fixed at (coupler_pivot_x, coupler_pivot_z).
//   C  coupler joint on the shank's extension beyond the knee: |BC| = shank_extension,
//      |DC| = coupler_length. Of the two closures the one with the given assembly branch is kept.
//   W  wheel axle on the shank: W = B + shank_length * (B - C) / |B - C| (C, B, W collinear,
//      B between C and W).
//   Knee angle psi: angle from the thigh direction (B - A) to the shank direction (W - B), about
//   +y, in (-pi, pi]. The knee torsion spring acts on psi.
//
// Leg height h: the height of the hip axis above flat ground with the body upright,
//   h = wheel_radius - W.z  (W.z < 0).
// The robot's height range (paper: 0.31 to 0.66 m) is taken as this h range.
//
// Everything here is pure, allocation-free and noexcept on the evaluation path; configuration
// checks (does the chain close, is h monotonic in q over the range) are done once by
// LegKinematics' constructor, which throws std::invalid_argument with the reason.
#pragma once

#include <Eigen/Core>

#include <string>

namespace ascento::model {

// The six geometric design parameters of the linkage (paper II-A) plus the assembly branch.
struct LinkageParams {
  double thigh_length_m = 0.0;     // |AB|
  double shank_length_m = 0.0;     // |BW|, knee to wheel axle
  double shank_extension_m = 0.0;  // |BC|, knee to coupler joint (beyond the knee)
  double coupler_length_m = 0.0;   // |DC|
  double coupler_pivot_x_m = 0.0;  // D.x in the sagittal body frame
  double coupler_pivot_z_m = 0.0;  // D.z
  int branch = 1;                  // +1 or -1: sign of cross(C - D, B - D) (y component, x-z plane)
};

// Knee torsion spring: torque that pushes the leg to extend. Its knee torque is linear in psi,
// equal to `preload_nm` at full extension (q = hip_angle_max) and growing by `stiffness_nm_rad`
// per rad of knee flexion from there.
struct KneeSpring {
  double stiffness_nm_rad = 0.0;  // >= 0
  double preload_nm = 0.0;        // >= 0, knee torque at full extension
};

// All joint and point positions of one leg at a hip angle, sagittal body frame.
struct LegPose {
  bool valid = false;         // false: the chain does not close at this hip angle
  Eigen::Vector2d knee_b;     // (x, z) of B
  Eigen::Vector2d coupler_c;  // C
  Eigen::Vector2d pivot_d;    // D
  Eigen::Vector2d wheel_w;    // W, the wheel axle
  double knee_angle_rad = 0;  // psi
  double height_m = 0;        // h = wheel_radius - W.z
};

// First-order kinematics at a hip angle.
struct LegJacobian {
  bool valid = false;
  Eigen::Vector2d dwheel_dq;  // d(W.x, W.z)/dq in m/rad
  double dh_dq = 0;           // dh/dq = -dW.z/dq in m/rad (> 0 over the working range)
  double dknee_dq = 0;        // dpsi/dq, rad/rad
};

// The pose of an unchecked linkage (design tools, the validator): same as LegKinematics::pose.
LegPose linkage_pose(const LinkageParams& linkage, double wheel_radius_m,
                     double hip_angle_rad) noexcept;

class LegKinematics {
 public:
  // Checks the linkage over [hip_angle_min, hip_angle_max] (rad): the chain closes everywhere, h
  // grows strictly with q, and the height range [height_min, height_max] is inside the reach.
  // Throws std::invalid_argument naming the failing check and values.
  LegKinematics(const LinkageParams& linkage, double wheel_radius_m, double hip_angle_min_rad,
                double hip_angle_max_rad, double height_min_m, double height_max_m,
                const KneeSpring& spring = {});

  // Positions of every joint at hip angle q. valid == false if the chain cannot close.
  LegPose pose(double hip_angle_rad) const noexcept;
  // Derivatives at q (central finite differences of the closed-form pose, step 1e-6 rad;
  // accurate to ~1e-9).
  LegJacobian jacobian(double hip_angle_rad) const noexcept;

  // h(q) in m; NaN where the chain does not close.
  double height(double hip_angle_rad) const noexcept;
  // The hip angle giving height h, clamped to the hip range [hip_angle_min, hip_angle_max] when
  // h is outside the reach. Monotonic safeguarded Newton/bisection; no allocation. NaN in, NaN out.
  double hip_angle_for_height(double height_m) const noexcept;

  // Vertical ground reaction force on the wheel (N, up positive) that a hip torque tau
  // (Nm, positive extends) holds in static equilibrium: F = tau / (dh/dq). NaN if singular.
  double vertical_force_from_hip_torque(double hip_angle_rad, double hip_torque_nm) const noexcept;
  // The hip torque (Nm) that balances a vertical wheel force F (N): tau = F * dh/dq.
  double hip_torque_for_vertical_force(double hip_angle_rad, double force_n) const noexcept;

  // The knee spring's knee torque (Nm, positive extends) and its equivalent torque at the hip
  // (Nm, positive extends, = -dU/dq), and the energy U (J) the spring releases between q and
  // full extension (U = preload * flex + stiffness * flex^2 / 2, flex = knee flexion from full
  // extension).
  double spring_knee_torque(double hip_angle_rad) const noexcept;
  double spring_hip_torque(double hip_angle_rad) const noexcept;
  double spring_energy(double hip_angle_rad) const noexcept;

  const LinkageParams& linkage() const noexcept { return linkage_; }
  const KneeSpring& spring() const noexcept { return spring_; }
  double wheel_radius() const noexcept { return wheel_radius_; }
  double hip_angle_min() const noexcept { return q_min_; }
  double hip_angle_max() const noexcept { return q_max_; }
  double height_min() const noexcept { return h_min_; }  // configured working range
  double height_max() const noexcept { return h_max_; }
  double reach_min() const noexcept { return reach_min_; }  // h at hip_angle_min
  double reach_max() const noexcept { return reach_max_; }  // h at hip_angle_max

 private:
  LinkageParams linkage_;
  KneeSpring spring_;
  double wheel_radius_, q_min_, q_max_, h_min_, h_max_;
  double reach_min_ = 0, reach_max_ = 0;
  double psi_ext_ = 0;   // knee angle at full extension
  double psi_sign_ = 1;  // +1 if psi grows as the leg retracts (flexion), else -1
};

}  // namespace ascento::model
