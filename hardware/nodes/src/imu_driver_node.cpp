// imu_driver: the ADIS16460 bridge's serial line behind the `imu` topic; the node is
// serial_driver_node.hpp.
//
// Every valid frame goes out at once (the control chain starts on `imu`). Samples lost on the
// line show as gaps in `sample_counter` and as IMU_STATUS_SAMPLE_MISSED on the next sample; until
// the standstill calibration completed they carry IMU_STATUS_NOT_CALIBRATED.
#include <cstdio>

#include "ascento/framework/registry.hpp"
#include "ascento/hardware/serial/imu_driver.hpp"
#include "ascento/hardware/serial/serial_config.hpp"
#include "serial_driver_node.hpp"

namespace ascento::hardware::nodes {
namespace {

namespace serial = hardware::serial;

struct ImuDevice {
  using Config = serial::ImuDriverConfig;
  using Sample = data::Imu;
  static constexpr const data::Topic<data::Imu>& kTopic = topics::kImu;
  static constexpr const char* kType = "imu_driver";
  static constexpr const char* kSection = "imu";
  static constexpr const char* kPortName = "IMU";
  // The bridge sends at 1 kHz: this much silence is a stalled sensor, logged once.
  static constexpr std::int64_t kSilenceNs = 100'000'000;
  static constexpr std::int64_t kExpectedPeriodNs = 1'000'000;

  static Config load(const params::Node& section) { return serial::load_imu_config(section); }

  explicit ImuDevice(const Config& c) : parser(c.calibration) {}

  void before_samples() { was_calibrated = parser.calibrated(); }

  // The calibration once it completed, and the line damage at most once a second.
  void after_samples(const std::string& node, std::int64_t now) {
    if (!was_calibrated && parser.calibrated()) {
      const auto& c = parser.calibration();
      std::fprintf(stderr,
                   "[%s] standstill calibration: gyro bias %.5f %.5f %.5f rad/s, mounting roll "
                   "%.4f pitch %.4f rad\n",
                   node.c_str(), c.gyro_bias_rad_s[0], c.gyro_bias_rad_s[1], c.gyro_bias_rad_s[2],
                   c.roll_rad, c.pitch_rad);
    }
    const auto& k = parser.counters();
    if (k.corrupt_frames != corrupt_reported || k.dropped_samples != dropped_reported) {
      damage_log.event(now, node,
                       "line damage: %llu corrupt frames, %llu garbage bytes, %llu samples "
                       "missed, %llu valid frames in total",
                       static_cast<unsigned long long>(k.corrupt_frames),
                       static_cast<unsigned long long>(k.garbage_bytes),
                       static_cast<unsigned long long>(k.dropped_samples),
                       static_cast<unsigned long long>(k.frames));
      corrupt_reported = k.corrupt_frames;
      dropped_reported = k.dropped_samples;
    }
  }

  serial::ImuDriver parser;
  bool was_calibrated = false;
  std::uint64_t corrupt_reported = 0, dropped_reported = 0;
  RateLimitedLog damage_log;
};

using ImuDriverNode = SerialDriverNode<ImuDevice>;

}  // namespace

ASCENTO_REGISTER_NODE(ImuDriverNode, "imu_driver",
                      "ADIS16460 through the serial bridge: imu at 1 kHz, standstill calibration");

}  // namespace ascento::hardware::nodes
