// The `hips:` section of hardware.yaml: the keys of HipConfig (hip_driver.hpp), declared once.
// The loader and the table in hardware/README.md both come from describe(); ranges are the
// loader's (the driver's own validate() is looser: it also takes configs built in code).
#pragma once

#include <ascento/framework/params.hpp>

#include <optional>

#include "ascento/hardware/can_driver_params.hpp"
#include "ascento/hardware/hips/hip_driver.hpp"
#include "ascento/hardware/param_items.hpp"

namespace ascento::hardware::hips {

// Gains and the search torque are bounded by the limits read before them (`self`'s values as the
// file is read).
inline auto describe(params::Tag<HipConfig>, const HipConfig& self) {
  using C = HipConfig;
  using params::ref;
  return can_driver_fields(
      &C::actuator_id, "actuator_id", 31, "actuator ids [left, right], distinct",
      "actuator sign to the joint convention",
      hex_field("vendor", &C::vendor, "expected identity (\"ASEA\")"),
      hex_field("product", &C::product, "expected product"),
      field("min_angle_rad", &C::min_angle_rad, in_range(-3.2, 3.2), "rad",
            "joint limit (targets clamped)"),
      field("max_angle_rad", &C::max_angle_rad, in_range(-3.2, 3.2), "rad",
            "joint limit (targets clamped), > min_angle_rad"),
      field("max_torque_nm", &C::max_torque_nm, in_range(0.1, 300), "Nm",
            "\\|torque_ff\\| and zeroing limit"),
      field("max_kp_nm_rad", &C::max_kp_nm_rad, in_range(0.1, 655), "Nm/rad", "stiffness limit"),
      field("max_kd_nm_s_rad", &C::max_kd_nm_s_rad, in_range(0.01, 65), "Nm s/rad",
            "damping limit"),
      field("position_kp_nm_rad", &C::position_kp_nm_rad,
            in_range(0, ref(self.max_kp_nm_rad, "max_kp_nm_rad")), "Nm/rad",
            "stiffness of HIP_MODE_POSITION"),
      field("position_kd_nm_s_rad", &C::position_kd_nm_s_rad,
            in_range(0, ref(self.max_kd_nm_s_rad, "max_kd_nm_s_rad")), "Nm s/rad",
            "damping of HIP_MODE_POSITION"),
      field("safe_damping_nm_s_rad", &C::safe_damping_nm_s_rad,
            in_range(0.01, ref(self.max_kd_nm_s_rad, "max_kd_nm_s_rad")), "Nm s/rad",
            "damping on watchdog, fault and shutdown"),
      field("gains_refresh_cycles", &C::gains_refresh_cycles, int_in_range(1, 10000), "cycles",
            "gains frame resent this often"),
      params::choice("zeroing", &C::zeroing,
                     {{"endstop", ZeroingMethod::kEndStop}, {"offset", ZeroingMethod::kOffset}},
                     "endstop: search the mechanical stop; offset: zero_offset_rad"),
      field("endstop_angle_rad", &C::endstop_angle_rad, in_range(-3.2, 3.2), "rad",
            "joint angle at the end stop, within 0.5 rad of the joint range"),
      field("search_velocity_rad_s", &C::search_velocity_rad_s, in_range(-2, 2), "rad/s",
            "towards the stop (joint frame), \\|v\\| > 0.01"),
      field("search_torque_nm", &C::search_torque_nm,
            in_range(0.1, ref(self.max_torque_nm, "max_torque_nm")), "Nm",
            "torque limit of the search"),
      field("stall_velocity_rad_s", &C::stall_velocity_rad_s, positive(), "rad/s",
            "stalled below this speed ..."),
      ms_field("stall_time_ms", &C::stall_time_ns, in_range(1, 5000), "... for this long"),
      ms_field("zeroing_timeout_ms", &C::zeroing_timeout_ns, in_range(100, 120000),
               "zeroing must finish within this"),
      only_if(
          [](const C& c) { return c.zeroing == ZeroingMethod::kOffset; },
          field("zero_offset_rad", &C::zero_offset_rad, in_range(-6.3, 6.3), "rad",
                "read with zeroing: offset only, required then: joint = direction x raw - offset")
              .required()),
      flat(&C::supply),
      ms_field("command_timeout_ms", &C::command_timeout_ns, in_range(1, 1000),
               "watchdog: no valid command for this long, damping"),
      ms_field("feedback_timeout_ms", &C::feedback_timeout_ns, in_range(1, 1000),
               "no feedback: fault"),
      ms_field("identify_timeout_ms", &C::identify_timeout_ns, in_range(10, 10000),
               "wait for the identity"));
}

// The checks across keys (each key's range is in describe): distinct actuator ids, the joint
// range, gains and search torque within the limits the file sets, the end-stop search, the supply
// hysteresis.
std::optional<params::Invalid> cross_check(const HipConfig& c);

// Reads section `node` as describe() declares; throws params::ConfigError
// ("file:line: key: reason").
HipConfig load_hip_config(const params::Node& node);

}  // namespace ascento::hardware::hips
