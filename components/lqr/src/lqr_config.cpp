#include "ascento/lqr/lqr_config.hpp"

#include <string>

namespace ascento::lqr {

using ascento::params::Node;

namespace {

// The six weights of `w`, and q_position with `integral`.
LqrWeights load_weights(const Node& w, bool integral) {
  LqrWeights out;
  const auto q_weight = ascento::params::non_negative();
  const ascento::params::Check<double> r_weight =
      [](const double& v) -> std::optional<std::string> {
    if (v > 0) return std::nullopt;
    return "must be > 0: R must be positive definite (got " + std::to_string(v) + ")";
  };
  out.q_theta = w.require<double>("q_theta", q_weight);
  out.q_theta_dot = w.require<double>("q_theta_dot", q_weight);
  out.q_v = w.require<double>("q_v", q_weight);
  out.q_omega = w.require<double>("q_omega", q_weight);
  out.r_left = w.require<double>("r_left", r_weight);
  out.r_right = w.require<double>("r_right", r_weight);
  if (integral) {
    // Unweighted, the integral state's mode at 1 would be left undamped: no stabilising design.
    out.q_position = w.require<double>("q_position", q_weight);
    if (!(out.q_position > 0)) {
      w.fail("q_position",
             "must be > 0 (the integral state must be weighted; leave out the section `integral` "
             "for no integral action)");
    }
  }
  w.reject_unknown_keys();
  // Without a weight on the tilt the design would not be asked to stay upright.
  if (!(out.q_theta > 0)) w.fail("q_theta", "must be > 0 (the tilt must be weighted)");
  return out;
}

}  // namespace

LqrConfig load_lqr_config(const Node& n, const model::RobotParams& robot) {
  LqrConfig c;
  c.period_s = n.get<double>("period_s", c.period_s, ascento::params::in_range(1e-5, 0.05));
  c.heights = n.get<int>("heights", c.heights, ascento::params::int_in_range(2, 64));
  c.weights = load_weights(n.require_child("weights"), false);
  c.torque_limit_nm = n.get<double>("torque_limit_nm", robot.wheel_motor.peak_torque_nm,
                                    ascento::params::positive());
  if (c.torque_limit_nm > robot.wheel_motor.peak_torque_nm) {
    n.fail("torque_limit_nm", "must be <= robot.wheel_motor.peak_torque_nm (" +
                                  std::to_string(robot.wheel_motor.peak_torque_nm) + ")");
  }
  if (n.has("integral")) {
    const Node in = n.require_child("integral");
    c.integral.enabled = true;
    c.integral.weights = load_weights(in.require_child("weights"), true);
    c.integral.limit_m =
        in.get<double>("limit_m", c.integral.limit_m, ascento::params::in_range(1e-3, 5.0));
    c.integral.hold_above_accel_m_s2 =
        in.get<double>("hold_above_accel_m_s2", c.integral.hold_above_accel_m_s2,
                       ascento::params::in_range(0.0, 10.0));
    in.reject_unknown_keys();
  }
  const Node ref = n.child("reference");
  c.reference.smoothing_s =
      ref.get<double>("smoothing_s", c.reference.smoothing_s, ascento::params::in_range(0.05, 2.0));
  c.reference.accel_max_m_s2 = ref.get<double>("accel_max_m_s2", c.reference.accel_max_m_s2,
                                               ascento::params::in_range(0.1, 10.0));
  ref.reject_unknown_keys();
  const Node h = n.child("height");
  c.height.height_rate_m_s = h.get<double>("height_rate_m_s", c.height.height_rate_m_s,
                                           ascento::params::in_range(1e-3, 2.0));
  c.height.hip_rate_rad_s =
      h.get<double>("hip_rate_rad_s", c.height.hip_rate_rad_s, ascento::params::positive());
  if (c.height.hip_rate_rad_s > robot.hip_motor.max_speed_rad_s) {
    h.fail("hip_rate_rad_s", "must be <= robot.hip_motor.max_speed_rad_s (" +
                                 std::to_string(robot.hip_motor.max_speed_rad_s) + ")");
  }
  h.reject_unknown_keys();
  n.reject_unknown_keys();
  return c;
}

}  // namespace ascento::lqr
