// The simulator's queue of disturbances (kinds of sim.idl) and what of it is active at a sim
// time: the timing and the bookkeeping of disturbance injection, without Bullet. SimCore applies
// the forces, impulses and payload mass it finds here to the multibody, the sensor faults to
// the samples and the command faults to the drives. No allocation, no exceptions.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>

#include "ascento/data/sim.hpp"

namespace ascento::sim::detail {

class DisturbanceQueue {
 public:
  static constexpr int kCapacity = 64;
  // Commands kept for COMMAND_DELAY: a delay is clamped to [0, kCommandHistory - 1] steps.
  static constexpr int kCommandHistory = 128;
  static constexpr std::size_t kSensors = 4;  // data::Sensor::kImu .. kTof

  struct Slot {
    bool used = false;
    bool applied = false;  // impulse given / payload placed (set by the one who applies it)
    data::Disturbance d;
  };

  // Command faults active at a step.
  struct CommandFaults {
    bool drop = false;    // COMMAND_DROP: the drives keep the last command
    int delay_steps = 0;  // COMMAND_DELAY: the largest active delay, 0 if none
  };

  // Sensor faults active at a sample time, indexed by data::Sensor.
  struct SensorFaults {
    std::array<double, kSensors> extra_noise{};           // largest SENSOR_NOISE std per sensor
    std::array<Eigen::Vector3d, kSensors> bias_vector{};  // sum of SENSOR_BIAS vectors
    std::array<double, kSensors> bias_magnitude{};        // sum of SENSOR_BIAS magnitudes
    bool imu_dropped = false;                             // SENSOR_DROPOUT of the IMU
    std::array<bool, kSensors> stuck{};                   // SENSOR_STUCK: values frozen
    std::array<bool, kSensors> zero{};                    // SENSOR_ZERO: every channel 0
    std::array<double, kSensors> spike{};                 // SENSOR_SPIKE: added this sample
    std::uint32_t active_kinds = 0;  // bit (1 << kind) per active sensor fault kind
  };

  // Queues `d` in the first free slot. False (and ignored) if it is malformed: an unknown kind,
  // a sensor fault on an unknown sensor, a non-finite vector, point or magnitude, a negative
  // duration, a payload without mass, a force without duration; or if every slot is in use.
  bool add(const data::Disturbance& d) noexcept;

  // Active at sim time t (ns): from start_ns on, for duration_ns (<= 0: from then on).
  static bool active(const data::Disturbance& d, std::int64_t t) noexcept {
    return t >= d.start_ns && (d.duration_ns <= 0 || t < d.start_ns + d.duration_ns);
  }

  CommandFaults command_faults(std::int64_t t) const noexcept;
  // The sensor faults of the sample at t; `period_ns` (the control period) is the window of a
  // SENSOR_SPIKE, which falls on the first sample at or after its start.
  SensorFaults sensor_faults(std::int64_t t, std::int64_t period_ns = 1'000'000) const noexcept;
  // A spike is freed once this much past its start (longer than any control period).
  static constexpr std::int64_t kMaxPeriodNs = 1'000'000'000;
  // False while a SENSOR_DROPOUT of `sensor` is active at t.
  bool sensor_available(data::Sensor sensor, std::int64_t t) const noexcept;

  // Frees the slots that are done at sim time t: impulses and permanent payloads once applied,
  // every timed entry once its duration has passed. Permanent faults stay.
  void expire(std::int64_t t) noexcept;

  // In queue order, for applying forces and payloads (which set `applied`, and free a timed
  // payload's slot when they remove its mass).
  std::array<Slot, kCapacity>& slots() noexcept { return slots_; }
  const std::array<Slot, kCapacity>& slots() const noexcept { return slots_; }

 private:
  std::array<Slot, kCapacity> slots_{};
};

}  // namespace ascento::sim::detail
