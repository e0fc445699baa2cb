// What the stand-in peers of the functional test publish, shared by the test and its peer process.
#pragma once

#include <cstdint>

namespace ascento::supervisor::stand_in {

// Step k's stamp [ns] and the stand-in LQR's wheel torque for it [Nm] (left; right = -left).
inline std::int64_t stamp(int k) { return 5'000'000'000LL + k * 1'000'000LL; }
inline int step_of(std::int64_t stamp_ns) {
  return static_cast<int>((stamp_ns - 5'000'000'000LL) / 1'000'000LL);
}
inline double lqr_torque(int k) { return 0.001 * (k % 1000) - 0.4; }

}  // namespace ascento::supervisor::stand_in
