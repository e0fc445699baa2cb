// The device side of SeaCanProtocol, for tests: one series-elastic hip actuator with a joint
// model (inertia, viscous friction, stiff end stops), the five modes, gain generations, identity,
// enable/disable, fault injection, feedback per setpoint and status at 10 Hz.
#pragma once

#include <cstdint>

#include "ascento/hardware/can/frame.hpp"
#include "ascento/hardware/hips/hip_protocol.hpp"

namespace ascento::hardware::hips {

struct HipEmulatorConfig {
  std::uint8_t actuator_id = 1;
  HipIdentity identity{0x41534541, 0x0040, 0x0102};
  double inertia_kg_m2 = 0.02;  // reflected to the output
  double friction_nm_s_rad = 0.2;
  double raw_min_rad = -1.0, raw_max_rad = 1.5;  // hard stops in the actuator frame
  double start_raw_rad = 0.4;
  double max_torque_nm = 40.0;
  double bus_voltage_v = 44.4;
};

class HipEmulator {
 public:
  explicit HipEmulator(const HipEmulatorConfig& c) : c_(c), q_(c.start_raw_rad) {}
  void on_frame(const can::Frame& f, can::OutQueue& out) noexcept;
  void poll(std::int64_t now_ns, can::OutQueue& out) noexcept;  // physics and status
  void inject_fault(std::uint16_t code) noexcept {
    state_ = ActuatorState::kFault;
    error_ = code;
  }
  void set_silent(bool s) noexcept { silent_ = s; }
  void set_bus_voltage(double v) noexcept { c_.bus_voltage_v = v; }

  double position_raw() const noexcept { return q_; }
  double velocity_raw() const noexcept { return v_; }
  double torque_nm() const noexcept { return tau_; }
  data::HipMode mode() const noexcept { return mode_; }
  ActuatorState state() const noexcept { return state_; }
  const HipGains& gains() const noexcept { return gains_; }
  std::uint64_t setpoints() const noexcept { return setpoints_; }
  std::uint64_t generation_mismatches() const noexcept { return mismatches_; }

 private:
  HipEmulatorConfig c_;
  double q_, v_ = 0.0, tau_ = 0.0;
  HipSetpoint sp_{};
  HipGains gains_{};
  data::HipMode mode_ = data::HipMode::kDisabled;
  ActuatorState state_ = ActuatorState::kDisabled;
  std::uint16_t error_ = 0;
  bool silent_ = false;
  std::int64_t last_ns_ = -1, last_status_ns_ = 0;
  std::uint64_t setpoints_ = 0, mismatches_ = 0;
};

}  // namespace ascento::hardware::hips
