// The device side of the EPOS4 protocol, for tests (in-process on a FakeBus, or as a static
// program on a real CAN interface in the QEMU guest): an object dictionary with an expedited SDO
// server, NMT with boot-up and heartbeat, PDOs driven by their mapping entries, the CiA 402 power
// state machine and a one-inertia motor model. Frames in, frames out, time passed in.
//
// It behaves like the drive where the driver depends on it: PDO mapping is only writable while
// the PDO is disabled (bit 31 of its COB-ID), PDOs run only in NMT operational, an RPDO takes
// effect at the next SYNC, TPDOs go out after a SYNC, torque is applied only in operation enabled
// with mode of operation 10, and fault reset acts on the rising edge of controlword bit 7.
#pragma once

#include <cstdint>
#include <map>

#include "ascento/hardware/can/frame.hpp"
#include "ascento/hardware/wheels/canopen.hpp"

namespace ascento::hardware::wheels {

struct Epos4EmulatorConfig {
  std::uint8_t node_id = 1;
  std::uint32_t vendor_id = 0x000000FB;
  std::uint32_t product_code = 0x65520000;
  std::uint32_t rated_torque_mnm = 1000;  // 0x6076
  double supply_voltage_v = 44.4;         // reported through 0x2200:01 [0.1 V]
  double inertia_kg_m2 = 0.01;            // motor model: J dw/dt = tau - b w
  double friction_nm_s_rad = 0.01;
  double increments_per_rev = 20000.0;
  bool answer_sdo = true;  // false: a silent SDO server (timeout tests)
};

class Epos4Emulator {
 public:
  explicit Epos4Emulator(const Epos4EmulatorConfig& c);

  // Power on: NMT pre-operational after the boot-up message.
  void power_on(std::int64_t now_ns, can::OutQueue& out) noexcept;
  void on_frame(const can::Frame& f, std::int64_t now_ns, can::OutQueue& out) noexcept;
  // Heartbeat production; call often (every ms).
  void poll(std::int64_t now_ns, can::OutQueue& out) noexcept;

  // Fault injection: enters fault with an error code (EMCY sent), or silences the node.
  void inject_fault(std::uint16_t error_code, can::OutQueue& out) noexcept;
  void set_fault_persistent(bool p) noexcept { fault_persistent_ = p; }
  void set_silent(bool s) noexcept { silent_ = s; }
  void set_supply_voltage(double v) noexcept { config_.supply_voltage_v = v; }

  canopen::NmtState nmt_state() const noexcept { return nmt_; }
  canopen::Cia402State cia_state() const noexcept {
    return canopen::decode_statusword(statusword());
  }
  std::uint16_t statusword() const noexcept;
  std::int8_t mode_of_operation() const noexcept;
  double applied_torque_nm() const noexcept { return applied_torque_nm_; }
  std::int16_t target_torque_permille() const noexcept;
  double velocity_rad_s() const noexcept { return velocity_; }
  std::uint64_t syncs() const noexcept { return syncs_; }
  std::uint64_t rpdos_applied() const noexcept { return rpdos_applied_; }
  std::uint64_t sdo_requests() const noexcept { return sdo_requests_; }
  // Raw object value, or 0 if absent (tests).
  std::uint32_t object(std::uint16_t index, std::uint8_t sub) const noexcept;

 private:
  struct Entry {
    std::uint32_t value;
    std::uint8_t size;  // bytes
    bool writable;
  };
  static std::uint32_t key(std::uint16_t i, std::uint8_t s) { return (std::uint32_t{i} << 8) | s; }
  void define(std::uint16_t i, std::uint8_t s, std::uint32_t v, std::uint8_t size, bool w);
  void handle_sdo(const can::Frame& f, can::OutQueue& out) noexcept;
  std::uint32_t write_check(std::uint16_t i, std::uint8_t s, std::uint32_t v) const noexcept;
  void on_sync(std::int64_t now_ns, can::OutQueue& out) noexcept;
  void apply_controlword(std::uint16_t cw) noexcept;
  void set(std::uint16_t i, std::uint8_t s, std::uint32_t v) noexcept;
  std::uint32_t get(std::uint16_t i, std::uint8_t s) const noexcept { return object(i, s); }

  enum class St : std::uint8_t {
    kSwitchOnDisabled,
    kReady,
    kSwitchedOn,
    kEnabled,
    kQuickStop,
    kFault
  };

  Epos4EmulatorConfig config_;
  std::map<std::uint32_t, Entry> od_;
  canopen::NmtState nmt_ = canopen::NmtState::kBootUp;
  St st_ = St::kSwitchOnDisabled;
  std::uint16_t last_cw_ = 0;
  bool rpdo_pending_[4] = {};
  std::uint8_t rpdo_buf_[4][8] = {};
  std::uint64_t sync_count_[4] = {};
  std::int64_t last_heartbeat_ns_ = 0;
  std::int64_t last_sync_ns_ = -1;
  double position_ = 0.0, velocity_ = 0.0, applied_torque_nm_ = 0.0;
  bool fault_persistent_ = false, silent_ = false;
  std::uint64_t syncs_ = 0, rpdos_applied_ = 0, sdo_requests_ = 0;
};

}  // namespace ascento::hardware::wheels
