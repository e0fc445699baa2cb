// tof_driver: the TeraRanger Multiflex serial stream behind the `tof` topic (the sensors in the
// mount's order from their configured board channels; consumers take the latest sample up to a
// maximum age); the node is serial_driver_node.hpp.
#include <cstdio>

#include "ascento/framework/registry.hpp"
#include "ascento/hardware/serial/multiflex.hpp"
#include "ascento/hardware/serial/serial_config.hpp"
#include "serial_driver_node.hpp"

namespace ascento::hardware::nodes {
namespace {

namespace serial = hardware::serial;

struct TofDevice {
  using Config = serial::TofDriverConfig;
  using Sample = data::Tof;
  static constexpr const data::Topic<data::Tof>& kTopic = topics::kTof;
  static constexpr const char* kType = "tof_driver";
  static constexpr const char* kSection = "tof";
  static constexpr const char* kPortName = "ToF";
  // The Multiflex streams at tens of Hz: this much silence is a stalled sensor, logged once.
  static constexpr std::int64_t kSilenceNs = 500'000'000;
  static constexpr std::int64_t kExpectedPeriodNs = 0;  // the sensor's own rate

  static Config load(const params::Node& section) { return serial::load_tof_config(section); }

  explicit TofDevice(const Config& c) : parser(c.tof) {}

  void before_samples() {}

  // The line damage, at most once a second.
  void after_samples(const std::string& node, std::int64_t now) {
    const auto& k = parser.counters();
    if (k.corrupt_frames != corrupt_reported) {
      damage_log.event(now, node,
                       "line damage: %llu corrupt frames, %llu garbage bytes, %llu valid "
                       "frames in total",
                       static_cast<unsigned long long>(k.corrupt_frames),
                       static_cast<unsigned long long>(k.garbage_bytes),
                       static_cast<unsigned long long>(k.frames));
      corrupt_reported = k.corrupt_frames;
    }
  }

  serial::MultiflexParser parser;
  std::uint64_t corrupt_reported = 0;
  RateLimitedLog damage_log;
};

using TofDriverNode = SerialDriverNode<TofDevice>;

}  // namespace

ASCENTO_REGISTER_NODE(TofDriverNode, "tof_driver",
                      "TeraRanger Multiflex on a serial line: tof, [0] left and [1] right sensor");

}  // namespace ascento::hardware::nodes
