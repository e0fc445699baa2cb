#include "disturbance_queue.hpp"

#include <algorithm>
#include <cmath>

namespace ascento::sim::detail {
namespace {
using Kind = data::DisturbanceKind;
using data::Sensor;

bool is_sensor_fault(Kind k) {
  return (k >= Kind::kSensorDropout && k <= Kind::kSensorNoise) ||
         (k >= Kind::kSensorStuck && k <= Kind::kSensorSpike);
}
}  // namespace

bool DisturbanceQueue::add(const data::Disturbance& d) noexcept {
  if (d.kind > Kind::kSensorSpike) return false;
  if (d.kind == Kind::kObstacle &&
      !(d.point_body_m[0] > 0 && d.point_body_m[1] > 0 && d.point_body_m[2] > 0))
    return false;
  for (double v : d.vector)
    if (!std::isfinite(v)) return false;
  for (double v : d.point_body_m)
    if (!std::isfinite(v)) return false;
  if (!std::isfinite(d.magnitude) || d.duration_ns < 0) return false;
  if (is_sensor_fault(d.kind) && d.sensor > Sensor::kTof) return false;
  if (d.kind == Kind::kPayload && !(d.magnitude > 0)) return false;
  if (d.kind == Kind::kForce && d.duration_ns <= 0) return false;
  for (auto& slot : slots_) {
    if (!slot.used) {
      slot.used = true;
      slot.applied = false;
      slot.d = d;
      return true;
    }
  }
  return false;
}

DisturbanceQueue::CommandFaults DisturbanceQueue::command_faults(std::int64_t t) const noexcept {
  CommandFaults f;
  for (const auto& slot : slots_) {
    if (!slot.used || !active(slot.d, t)) continue;
    if (slot.d.kind == Kind::kCommandDrop) f.drop = true;
    if (slot.d.kind == Kind::kCommandDelay) {
      f.delay_steps =
          std::max(f.delay_steps,
                   static_cast<int>(std::clamp(slot.d.magnitude, 0.0, kCommandHistory - 1.0)));
    }
  }
  return f;
}

DisturbanceQueue::SensorFaults DisturbanceQueue::sensor_faults(
    std::int64_t t, std::int64_t period_ns) const noexcept {
  SensorFaults f;
  for (auto& b : f.bias_vector) b.setZero();
  for (const auto& slot : slots_) {
    if (!slot.used) continue;
    const data::Disturbance& d = slot.d;
    if (!is_sensor_fault(d.kind)) continue;
    if (d.sensor > Sensor::kTof || !active(d, t)) continue;
    const std::size_t s = data::to_underlying(d.sensor);
    f.active_kinds |= 1u << data::to_underlying(d.kind);
    if (d.kind == Kind::kSensorDropout && d.sensor == Sensor::kImu) f.imu_dropped = true;
    if (d.kind == Kind::kSensorBias) {
      f.bias_vector[s] += Eigen::Vector3d(d.vector[0], d.vector[1], d.vector[2]);
      f.bias_magnitude[s] += d.magnitude;
    }
    if (d.kind == Kind::kSensorNoise) f.extra_noise[s] = std::max(f.extra_noise[s], d.magnitude);
    if (d.kind == Kind::kSensorStuck) f.stuck[s] = true;
    if (d.kind == Kind::kSensorZero) f.zero[s] = true;
  }
  // A spike is one sample: the first at or after its start (active() would give it a whole
  // duration; a start between two samples belongs to the next).
  for (const auto& slot : slots_) {
    const data::Disturbance& d = slot.d;
    if (slot.used && d.kind == Kind::kSensorSpike && d.sensor <= Sensor::kTof && t >= d.start_ns &&
        t < d.start_ns + std::max<std::int64_t>(period_ns, 1)) {
      f.spike[data::to_underlying(d.sensor)] += d.magnitude;
      f.active_kinds |= 1u << data::to_underlying(d.kind);
    }
  }
  return f;
}

bool DisturbanceQueue::sensor_available(data::Sensor sensor, std::int64_t t) const noexcept {
  for (const auto& slot : slots_) {
    if (slot.used && slot.d.kind == Kind::kSensorDropout && slot.d.sensor == sensor &&
        active(slot.d, t)) {
      return false;
    }
  }
  return true;
}

void DisturbanceQueue::expire(std::int64_t t) noexcept {
  for (auto& slot : slots_) {
    if (!slot.used) continue;
    const data::Disturbance& d = slot.d;
    if (d.kind == Kind::kSensorSpike) {
      // Its one sample is behind it once the next has come.
      if (t > d.start_ns + kMaxPeriodNs) slot.used = false;
      continue;
    }
    const bool once =
        d.kind == Kind::kImpulse || d.kind == Kind::kPayload || d.kind == Kind::kObstacle;
    if (once ? (slot.applied && d.duration_ns <= 0)
             : (d.duration_ns > 0 && t >= d.start_ns + d.duration_ns)) {
      slot.used = false;
    }
  }
}

}  // namespace ascento::sim::detail
