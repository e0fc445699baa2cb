// wheel_driver: the two EPOS4 wheel controllers on the wheel CAN bus behind `wheel_state` and
// `actuator_command` (the same topics the simulator serves); the node is can_driver_node.hpp.
//
// One cycle per `cycle_ms`; the sample is complete when TPDO1 and TPDO2 of both drives of that
// cycle are in. On shutdown the core sends zero torque, controlword 0x06 + SYNC, then NMT
// pre-operational.
#include <cstdio>

#include "ascento/framework/registry.hpp"
#include "ascento/hardware/wheels/epos4_config.hpp"
#include "ascento/hardware/wheels/epos4_driver.hpp"
#include "can_driver_node.hpp"

namespace ascento::hardware::nodes {
namespace {

namespace wheels = hardware::wheels;

struct WheelSpec {
  using Config = wheels::Epos4Config;
  struct Core {
    explicit Core(const Config& c) : driver(c) {}
    wheels::Epos4Driver driver;
  };
  using Phase = wheels::Phase;
  static constexpr Phase kReadyPhase = Phase::kOperational;
  static constexpr Phase kFailedPhase = Phase::kFailed;
  static constexpr const data::Topic<data::WheelState>& kStateTopic = topics::kWheelState;
  static constexpr const char* kType = "wheel_driver";
  static constexpr const char* kSection = "wheels";
  static constexpr const char* kBus = "wheel";
  static constexpr const char* kDevices = "motor";
  static constexpr std::uint32_t kIdMask = 0x7F;  // EPOS4 frames: node id in the low 7 bits
  static constexpr const char* kWatchdogOn =
      "no valid actuator_command within the timeout: zero torque";
  static constexpr const char* kWatchdogOff = "valid actuator_command: applying wheel torques";

  static Config load(const params::Node& section) { return wheels::load_epos4_config(section); }
  static std::int64_t cycle_ns(const Config& c) { return c.cycle_ns; }
  static const std::array<std::uint8_t, 2>& device_ids(const Config& c) { return c.node_id; }
  static SampleIds sample_ids(const Config& c) {
    SampleIds ids;
    for (const auto id : c.node_id) {
      ids.id[ids.count++] = 0x180u + id;  // TPDO1: position, velocity (the stamp)
      ids.id[ids.count++] = 0x280u + id;  // TPDO2: torque, statusword
    }
    return ids;
  }
  static void describe_modes(const data::ActuatorTargets& t, char* buf, std::size_t n) {
    std::snprintf(buf, n, "wheel mode %u", unsigned{data::to_underlying(t.wheel_mode)});
  }
  static void ready_detail(const wheels::Epos4Driver&, char*, std::size_t) {}
};

using WheelDriverNode = CanDriverNode<WheelSpec>;

}  // namespace

ASCENTO_REGISTER_NODE(WheelDriverNode, "wheel_driver",
                      "EPOS4 wheel motors over SocketCAN: wheel_state at 1 kHz; obeys "
                      "actuator_command wheel targets");

}  // namespace ascento::hardware::nodes
