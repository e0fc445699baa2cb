#include "ascento/hardware/hips/hip_config.hpp"

#include <cmath>
#include <string>

namespace ascento::hardware::hips {

std::optional<params::Invalid> cross_check(const HipConfig& c) {
  if (auto bad = distinct_ids(c.actuator_id, "actuator_id", "actuators")) return bad;
  if (!(c.min_angle_rad < c.max_angle_rad)) {
    return params::Invalid{"max_angle_rad", "must exceed min_angle_rad"};
  }
  // A limit the file lowers bounds the defaults below it too (describe checks given keys only).
  const bool endstop = c.zeroing == ZeroingMethod::kEndStop;
  struct Limited {
    bool applies;
    double value, limit;
    const char *key, *limit_key;
  };
  const Limited limited[] = {
      {true, c.safe_damping_nm_s_rad, c.max_kd_nm_s_rad, "safe_damping_nm_s_rad",
       "max_kd_nm_s_rad"},
      {true, c.position_kp_nm_rad, c.max_kp_nm_rad, "position_kp_nm_rad", "max_kp_nm_rad"},
      {true, c.position_kd_nm_s_rad, c.max_kd_nm_s_rad, "position_kd_nm_s_rad", "max_kd_nm_s_rad"},
      {endstop, c.search_torque_nm, c.max_torque_nm, "search_torque_nm", "max_torque_nm"}};
  for (const Limited& l : limited) {
    if (l.applies && l.value > l.limit) {
      return params::Invalid{l.key, std::string("must not exceed ") + l.limit_key + " (" +
                                        params::detail::number_text(l.limit) + ")"};
    }
  }
  if (endstop) {
    // A search slower than this never tells a stall from the search itself.
    if (!(std::fabs(c.search_velocity_rad_s) > 0.01)) {
      return params::Invalid{"search_velocity_rad_s",
                             "must exceed 0.01 rad/s in magnitude (zeroing: endstop)"};
    }
    if (!(c.endstop_angle_rad >= c.min_angle_rad - 0.5 &&
          c.endstop_angle_rad <= c.max_angle_rad + 0.5)) {
      return params::Invalid{"endstop_angle_rad",
                             "must lie within 0.5 rad of [min_angle_rad, max_angle_rad]"};
    }
  }
  return supply_problem(c.supply);
}

HipConfig load_hip_config(const params::Node& n) { return load_can_driver_config<HipConfig>(n); }

}  // namespace ascento::hardware::hips
