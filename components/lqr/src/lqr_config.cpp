#include "ascento/lqr/lqr_config.hpp"

#include <string>

namespace ascento::lqr {

using ascento::params::Node;

LqrConfig load_lqr_config(const Node& n, const model::RobotParams& robot) {
  LqrConfig c;
  c.period_s = n.get<double>("period_s", c.period_s, ascento::params::in_range(1e-5, 0.05));
  c.heights = n.get<int>("heights", c.heights, ascento::params::int_in_range(2, 64));
  const Node w = n.require_child("weights");
  const auto q_weight = ascento::params::non_negative();
  const ascento::params::Check<double> r_weight =
      [](const double& v) -> std::optional<std::string> {
    if (v > 0) return std::nullopt;
    return "must be > 0: R must be positive definite (got " + std::to_string(v) + ")";
  };
  c.weights.q_theta = w.require<double>("q_theta", q_weight);
  c.weights.q_theta_dot = w.require<double>("q_theta_dot", q_weight);
  c.weights.q_v = w.require<double>("q_v", q_weight);
  c.weights.q_omega = w.require<double>("q_omega", q_weight);
  c.weights.r_left = w.require<double>("r_left", r_weight);
  c.weights.r_right = w.require<double>("r_right", r_weight);
  w.reject_unknown_keys();
  // Without a weight on the tilt the design would not be asked to stay upright.
  if (!(c.weights.q_theta > 0)) w.fail("q_theta", "must be > 0 (the tilt must be weighted)");
  c.torque_limit_nm = n.get<double>("torque_limit_nm", robot.wheel_motor.peak_torque_nm,
                                    ascento::params::positive());
  if (c.torque_limit_nm > robot.wheel_motor.peak_torque_nm) {
    n.fail("torque_limit_nm", "must be <= robot.wheel_motor.peak_torque_nm (" +
                                  std::to_string(robot.wheel_motor.peak_torque_nm) + ")");
  }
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
