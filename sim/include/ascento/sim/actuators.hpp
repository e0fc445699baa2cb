// Drive models of the four motors, evaluated at every physics substep (the drives' own control
// loops run faster than the 1 kHz command rate). Pure functions: no Bullet, no state.
#pragma once

#include "ascento/data/actuator.hpp"
#include "ascento/model/robot_params.hpp"
#include "ascento/sim/config.hpp"

namespace ascento::sim {

// Clamps a requested motor torque (Nm) to the motor's envelope at joint speed `speed_rad_s`:
// |tau| <= peak always; when the torque drives the joint in its direction of motion (motoring),
// |tau| <= limits.available_torque(speed), which falls to zero at the no-load speed, so the
// drive cannot push the joint past its speed limit; beyond it (a load drives the joint) the
// envelope's slope continues into a braking torque, capped at the peak. Braking torque keeps the
// full peak. A non-finite request gives 0.
double limit_motor_torque(double requested_nm, double speed_rad_s,
                          const model::MotorLimits& limits) noexcept;

// Torque (Nm, positive drives forward) the wheel drive `side` (0 left, 1 right) applies for
// command `cmd` at wheel speed `speed_rad_s` (relative to the leg), after limits.
double wheel_drive_torque(const data::ActuatorTargets& cmd, int side, double speed_rad_s,
                          const model::MotorLimits& limits) noexcept;

// Torque (Nm, positive extends the leg) the hip drive `side` applies in the commanded mode at
// hip angle q (rad) and speed qd (rad/s), after limits. HIP_MODE_POSITION uses the drive's own
// gains `drive`; IMPEDANCE and DAMPING the commanded ones. Unknown modes act as DISABLED.
double hip_drive_torque(const data::ActuatorTargets& cmd, int side, double q, double qd,
                        const HipDriveConfig& drive, const model::MotorLimits& limits) noexcept;

}  // namespace ascento::sim
