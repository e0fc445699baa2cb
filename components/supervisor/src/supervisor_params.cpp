#include "ascento/supervisor/supervisor_params.hpp"

#include <cmath>
#include <sstream>

#include "ascento/model/robot_params.hpp"

namespace ascento::supervisor {
namespace {

// `x` in (0, hi].
params::Check<double> positive_up_to(double hi) {
  return [hi](const double& x) -> std::optional<std::string> {
    if (std::isfinite(x) && x > 0 && x <= hi) return std::nullopt;
    std::ostringstream s;
    s << "must be > 0 and <= " << hi << " (got " << x << ")";
    return s.str();
  };
}

}  // namespace

SupervisorParams load_supervisor_params(const params::Tree& tree, const std::string& section) {
  // The robot's limits first: the supervisor's defaults are the robot's, and it may only tighten.
  const model::RobotParams robot = model::load_robot_params(tree.section("robot"));
  SupervisorParams p;
  p.wheel_torque_limit_nm = robot.wheel_motor.peak_torque_nm;
  p.hip_torque_limit_nm = robot.hip_motor.peak_torque_nm;
  p.hip_speed_limit_rad_s = robot.hip_motor.max_speed_rad_s;
  p.hip_angle_min_rad = robot.hip_angle_min_rad;
  p.hip_angle_max_rad = robot.hip_angle_max_rad;
  p.height_min_m = robot.height_min_m;
  p.height_max_m = robot.height_max_m;

  const params::Node n = tree.section(section);
  p.period_s = n.get<double>("period_s", p.period_s, positive_up_to(0.1));

  const params::Node fusion = n.child("fusion");
  p.wait_for[0] = fusion.get<bool>("wait_for_lqr", p.wait_for[0]);
  p.wait_for[1] = fusion.get<bool>("wait_for_jump", p.wait_for[1]);
  p.wait_for[2] = fusion.get<bool>("wait_for_recovery", p.wait_for[2]);
  p.estimate_stale_steps =
      fusion.get<int>("estimate_stale_steps", p.estimate_stale_steps, params::int_in_range(1, 9));
  p.realtime_timeout_s =
      fusion.get<double>("realtime_timeout_s", p.realtime_timeout_s, positive_up_to(10));
  p.lockstep_timeout_s =
      fusion.get<double>("lockstep_timeout_s", p.lockstep_timeout_s, positive_up_to(60));
  fusion.reject_unknown_keys();

  const params::Node sp = n.child("setpoint");
  p.enable_on_start = sp.get<bool>("enable_on_start", p.enable_on_start);
  p.operator_stale_steps =
      sp.get<int>("operator_stale_steps", p.operator_stale_steps, params::int_in_range(1, 100000));
  p.v_max_m_s = sp.get<double>("v_max_m_s", p.v_max_m_s, positive_up_to(5));
  p.omega_max_rad_s = sp.get<double>("omega_max_rad_s", p.omega_max_rad_s, positive_up_to(5));
  p.accel_max_m_s2 = sp.get<double>("accel_max_m_s2", p.accel_max_m_s2, positive_up_to(20));
  p.yaw_accel_max_rad_s2 =
      sp.get<double>("yaw_accel_max_rad_s2", p.yaw_accel_max_rad_s2, positive_up_to(50));
  p.height_rate_m_s = sp.get<double>("height_rate_m_s", p.height_rate_m_s, positive_up_to(5));
  p.height_default_m = sp.get<double>("height_default_m", p.height_default_m,
                                      params::in_range(robot.height_min_m, robot.height_max_m));
  p.beta_max_rad = sp.get<double>("beta_max_rad", p.beta_max_rad, params::in_range(0, 0.5));
  p.beta_rate_rad_s = sp.get<double>("beta_rate_rad_s", p.beta_rate_rad_s, positive_up_to(10));
  sp.reject_unknown_keys();

  const params::Node safety = n.child("safety");
  p.tilt_limit_rad = safety.get<double>("tilt_limit_rad", p.tilt_limit_rad, positive_up_to(1.5));
  p.roll_limit_rad = safety.get<double>("roll_limit_rad", p.roll_limit_rad, positive_up_to(1.5));
  p.upright_tilt_rad =
      safety.get<double>("upright_tilt_rad", p.upright_tilt_rad, positive_up_to(1.5));
  if (p.upright_tilt_rad > p.tilt_limit_rad) {
    safety.fail("upright_tilt_rad", "must not exceed tilt_limit_rad");
  }
  p.maneuver_start_timeout_steps =
      safety.get<int>("maneuver_start_timeout_steps", p.maneuver_start_timeout_steps,
                      params::int_in_range(1, 100000));
  p.mode_publish_period_steps = safety.get<int>(
      "mode_publish_period_steps", p.mode_publish_period_steps, params::int_in_range(1, 100000));
  // Limits on proposals: at most the robot's (robot.yaml), tighter if the section says so.
  p.wheel_torque_limit_nm = safety.get<double>("wheel_torque_limit_nm", p.wheel_torque_limit_nm,
                                               positive_up_to(p.wheel_torque_limit_nm));
  p.hip_torque_limit_nm = safety.get<double>("hip_torque_limit_nm", p.hip_torque_limit_nm,
                                             positive_up_to(p.hip_torque_limit_nm));
  p.hip_speed_limit_rad_s = safety.get<double>("hip_speed_limit_rad_s", p.hip_speed_limit_rad_s,
                                               positive_up_to(p.hip_speed_limit_rad_s));
  p.wheel_damping_max_nm_s_rad = safety.get<double>(
      "wheel_damping_max_nm_s_rad", p.wheel_damping_max_nm_s_rad, positive_up_to(50));
  p.hip_kp_max_nm_rad =
      safety.get<double>("hip_kp_max_nm_rad", p.hip_kp_max_nm_rad, positive_up_to(5000));
  p.hip_kd_max_nm_s_rad =
      safety.get<double>("hip_kd_max_nm_s_rad", p.hip_kd_max_nm_s_rad, positive_up_to(200));
  safety.reject_unknown_keys();

  const params::Node safe = n.child("safe_state");
  const std::string wheels = safe.get<std::string>(
      "wheels", "damping", [](const std::string& s) -> std::optional<std::string> {
        if (s == "damping" || s == "zero_torque") return std::nullopt;
        return "must be damping or zero_torque (got '" + s + "')";
      });
  p.safe_wheel_damping = wheels == "damping";
  p.safe_wheel_damping_nm_s_rad =
      safe.get<double>("wheel_damping_nm_s_rad", p.safe_wheel_damping_nm_s_rad,
                       params::in_range(0, p.wheel_damping_max_nm_s_rad));
  p.safe_hip_damping_nm_s_rad =
      safe.get<double>("hip_damping_nm_s_rad", p.safe_hip_damping_nm_s_rad,
                       params::in_range(0, p.hip_kd_max_nm_s_rad));
  p.hold_hip_kp_nm_rad = safe.get<double>("hold_hip_kp_nm_rad", p.hold_hip_kp_nm_rad,
                                          params::in_range(0, p.hip_kp_max_nm_rad));
  p.hold_hip_kd_nm_s_rad = safe.get<double>("hold_hip_kd_nm_s_rad", p.hold_hip_kd_nm_s_rad,
                                            params::in_range(0, p.hip_kd_max_nm_s_rad));
  safe.reject_unknown_keys();

  n.reject_unknown_keys();
  return p;
}

}  // namespace ascento::supervisor
