#include <ascento/framework/params.hpp>

#include "ascento/hardware/hips/hip_driver.hpp"
#include "ascento/hardware/supply_params.hpp"

namespace ascento::hardware::hips {

HipConfig load_hip_config(const params::Node& n) {
  using params::in_range;
  using params::int_in_range;
  using params::positive;
  HipConfig c;
  load_device_pair(n, c.interface, "actuator_id", 31, "actuators", c.actuator_id, c.direction);
  c.vendor = static_cast<std::uint32_t>(n.get<long long>("vendor", c.vendor));
  c.product = static_cast<std::uint16_t>(n.get<int>("product", c.product, int_in_range(0, 65535)));
  c.min_angle_rad = n.get<double>("min_angle_rad", c.min_angle_rad, in_range(-3.2, 3.2));
  c.max_angle_rad = n.get<double>("max_angle_rad", c.max_angle_rad, in_range(-3.2, 3.2));
  if (!(c.min_angle_rad < c.max_angle_rad)) n.fail("max_angle_rad", "must exceed min_angle_rad");
  c.max_torque_nm = n.get<double>("max_torque_nm", c.max_torque_nm, in_range(0.1, 300));
  c.max_kp_nm_rad = n.get<double>("max_kp_nm_rad", c.max_kp_nm_rad, in_range(0.1, 655));
  c.max_kd_nm_s_rad = n.get<double>("max_kd_nm_s_rad", c.max_kd_nm_s_rad, in_range(0.01, 65));
  c.position_kp_nm_rad =
      n.get<double>("position_kp_nm_rad", c.position_kp_nm_rad, in_range(0, c.max_kp_nm_rad));
  c.position_kd_nm_s_rad =
      n.get<double>("position_kd_nm_s_rad", c.position_kd_nm_s_rad, in_range(0, c.max_kd_nm_s_rad));
  c.safe_damping_nm_s_rad = n.get<double>("safe_damping_nm_s_rad", c.safe_damping_nm_s_rad,
                                          in_range(0.01, c.max_kd_nm_s_rad));
  const std::string method = n.get<std::string>("zeroing", "endstop");
  if (method == "endstop") {
    c.zeroing = ZeroingMethod::kEndStop;
  } else if (method == "offset") {
    c.zeroing = ZeroingMethod::kOffset;
  } else {
    n.fail("zeroing", "expected 'endstop' or 'offset', got '" + method + "'");
  }
  c.endstop_angle_rad =
      n.get<double>("endstop_angle_rad", c.endstop_angle_rad, in_range(-3.2, 3.2));
  c.search_velocity_rad_s =
      n.get<double>("search_velocity_rad_s", c.search_velocity_rad_s, in_range(-2, 2));
  c.search_torque_nm =
      n.get<double>("search_torque_nm", c.search_torque_nm, in_range(0.1, c.max_torque_nm));
  c.stall_velocity_rad_s =
      n.get<double>("stall_velocity_rad_s", c.stall_velocity_rad_s, positive());
  c.stall_time_ns = ms_to_ns(n.get<double>("stall_time_ms", 100, in_range(1, 5000)));
  c.zeroing_timeout_ns =
      ms_to_ns(n.get<double>("zeroing_timeout_ms", 10000, in_range(100, 120000)));
  if (c.zeroing == ZeroingMethod::kOffset) {
    c.zero_offset_rad = n.require_array<double, 2>("zero_offset_rad", in_range(-6.3, 6.3));
  }
  c.supply = load_supply_limits(n);
  c.command_timeout_ns = ms_to_ns(n.get<double>("command_timeout_ms", 20, in_range(1, 1000)));
  c.feedback_timeout_ns = ms_to_ns(n.get<double>("feedback_timeout_ms", 10, in_range(1, 1000)));
  c.identify_timeout_ns = ms_to_ns(n.get<double>("identify_timeout_ms", 500, in_range(10, 10000)));
  c.gains_refresh_cycles =
      n.get<int>("gains_refresh_cycles", c.gains_refresh_cycles, int_in_range(1, 10000));
  finish_config(n, c, "zeroing");
  return c;
}

}  // namespace ascento::hardware::hips
