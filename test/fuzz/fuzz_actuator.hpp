// Actuator targets read from a fuzz input: any mode byte, any double (NaN, infinities, huge).
#pragma once

#include "ascento/data/actuator.hpp"
#include "fuzz_input.hpp"

namespace ascento::fuzz {

inline data::ActuatorTargets take_targets(Input& in) {
  data::ActuatorTargets t;
  t.wheel_mode = in.take<data::WheelMode>();
  for (auto& x : t.wheel_torque_nm) x = in.take<double>();
  t.wheel_damping_nm_s_rad = in.take<double>();
  for (auto& m : t.hip_mode) m = in.take<data::HipMode>();
  for (auto* a : {&t.hip_position_rad, &t.hip_velocity_rad_s, &t.hip_torque_ff_nm, &t.hip_kp_nm_rad,
                  &t.hip_kd_nm_s_rad})
    for (auto& x : *a) x = in.take<double>();
  return t;
}

}  // namespace ascento::fuzz
