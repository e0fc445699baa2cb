// hip_driver: the two series-elastic hip actuators on the hip CAN bus behind `hip_state` and
// `actuator_command` (the same topics the simulator serves); the node is can_driver_node.hpp.
//
// One cycle per millisecond: the core identifies both actuators, enables them and zeroes them
// (end stop or stored offsets) before any command is applied; the sample is complete when the
// feedback frames of both actuators answering that cycle's setpoints are in. On shutdown the core
// sends a damping setpoint, then disables.
#include <cstdio>

#include "ascento/framework/registry.hpp"
#include "ascento/hardware/hips/hip_config.hpp"
#include "ascento/hardware/hips/hip_driver.hpp"
#include "ascento/hardware/hips/hip_protocol.hpp"
#include "can_driver_node.hpp"

namespace ascento::hardware::nodes {
namespace {

namespace hips = hardware::hips;

struct HipSpec {
  using Config = hips::HipConfig;
  struct Core {
    explicit Core(const Config& c) : driver(c, protocol) {}
    hips::SeaCanProtocol protocol;  // before the driver, which keeps a reference
    hips::HipDriver driver;
  };
  using Phase = hips::HipPhase;
  static constexpr Phase kReadyPhase = Phase::kReady;
  static constexpr Phase kFailedPhase = Phase::kFailed;
  static constexpr const data::Topic<data::HipState>& kStateTopic = topics::kHipState;
  static constexpr const char* kType = "hip_driver";
  static constexpr const char* kSection = "hips";
  static constexpr const char* kBus = "hip";
  static constexpr const char* kDevices = "actuator";
  static constexpr std::uint32_t kIdMask = 0x1F;  // frame ids carry the actuator id in 5 bits
  static constexpr const char* kWatchdogOn =
      "no valid actuator_command within the timeout: hips damped";
  static constexpr const char* kWatchdogOff = "valid actuator_command: applying hip targets";

  static Config load(const params::Node& section) { return hips::load_hip_config(section); }
  // The actuators answer every setpoint with a feedback frame: the cycle is fixed.
  static std::int64_t cycle_ns(const Config&) { return 1'000'000; }
  static const std::array<std::uint8_t, 2>& device_ids(const Config& c) { return c.actuator_id; }
  static SampleIds sample_ids(const Config& c) {
    SampleIds ids;
    for (const auto id : c.actuator_id)
      ids.id[ids.count++] = hips::SeaCanProtocol::kFeedbackBase + id;
    return ids;
  }
  static void describe_modes(const data::ActuatorTargets& t, char* buf, std::size_t n) {
    std::snprintf(buf, n, "hip modes %u/%u", unsigned{data::to_underlying(t.hip_mode[0])},
                  unsigned{data::to_underlying(t.hip_mode[1])});
  }
  // Zeroing finished: the offsets found (logged once).
  static void ready_detail(const hips::HipDriver& d, char* buf, std::size_t n) {
    std::snprintf(buf, n, "zeroed: offsets %.4f / %.4f rad", d.zero_offset_rad(0),
                  d.zero_offset_rad(1));
  }
};

using HipDriverNode = CanDriverNode<HipSpec>;

}  // namespace

ASCENTO_REGISTER_NODE(HipDriverNode, "hip_driver",
                      "series-elastic hip actuators over SocketCAN: zeroing, hip_state at 1 kHz; "
                      "obeys actuator_command hip targets");

}  // namespace ascento::hardware::nodes
