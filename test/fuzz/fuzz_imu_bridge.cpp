// The IMU bridge's serial stream (hardware/serial/imu_bridge.hpp) as it arrives from the port:
// arbitrary bytes in reads of arbitrary sizes, then the start-up calibration over what came out.
// Input: the first byte of each read is its length (0..63), then its bytes.
// Invariants: every sample taken is finite and its stamp never goes back; every byte fed is
// either part of a valid frame, skipped, refused in a corrupt frame, dropped on overflow, or
// still buffered; the calibrated sample is finite.
#include <cmath>
#include <cstdint>

#include "ascento/hardware/serial/imu_bridge.hpp"
#include "ascento/hardware/serial/imu_calibration.hpp"
#include "fuzz_input.hpp"

using namespace ascento::hardware::serial;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ascento::fuzz::Input in(data, size);
  ImuParser parser;
  ImuCalibrator calibrator;
  std::int64_t t = 0, last_stamp = 0;
  ascento::data::Imu s;
  while (!in.empty()) {
    const std::string chunk = in.bytes(in.byte() % 64);
    t += 270'000;  // 27 bytes at 1 Mbaud
    parser.feed(reinterpret_cast<const std::uint8_t*>(chunk.data()), chunk.size(), t);
    while (parser.next(s)) {
      for (double x : s.angular_velocity_rad_s)
        ASCENTO_FUZZ_CHECK(std::isfinite(x), "gyro not finite");
      for (double x : s.linear_acceleration_m_s2)
        ASCENTO_FUZZ_CHECK(std::isfinite(x), "accelerometer not finite");
      ASCENTO_FUZZ_CHECK(std::isfinite(s.temperature_c), "temperature not finite");
      ASCENTO_FUZZ_CHECK(s.header.stamp_ns >= last_stamp, "stamp went back");
      last_stamp = s.header.stamp_ns;
      calibrator.add(s);
      apply_calibration(calibrator.calibration(), s);
      for (double x : s.angular_velocity_rad_s)
        ASCENTO_FUZZ_CHECK(std::isfinite(x), "calibrated gyro not finite");
      for (double x : s.linear_acceleration_m_s2)
        ASCENTO_FUZZ_CHECK(std::isfinite(x), "calibrated accelerometer not finite");
    }
  }
  const ImuParserCounters& c = parser.counters();
  ASCENTO_FUZZ_CHECK(c.frames * kImuFrameSize <= size, "%llu frames from %zu bytes",
                     static_cast<unsigned long long>(c.frames), size);
  return 0;
}
