#include "disturbance_injector.hpp"

namespace ascento::sim::detail {
namespace {
using Kind = data::DisturbanceKind;
constexpr std::uint32_t kind_bit(Kind k) { return 1u << data::to_underlying(k); }
}  // namespace

std::uint32_t DisturbanceInjector::apply(std::int64_t t, const Eigen::Matrix3d& R,
                                         const Eigen::Vector3d& com_b, double dt_sub,
                                         DisturbanceTarget& target) noexcept {
  std::uint32_t acted = 0;
  for (auto& slot : queue_.slots()) {
    if (!slot.used) continue;
    const data::Disturbance& d = slot.d;
    const Eigen::Vector3d v(d.vector[0], d.vector[1], d.vector[2]);
    const Eigen::Vector3d p(d.point_body_m[0], d.point_body_m[1], d.point_body_m[2]);
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    if (d.kind == Kind::kImpulse) {
      if (t >= d.start_ns && !slot.applied) {
        f = v / dt_sub;
        slot.applied = true;
        acted |= kind_bit(d.kind);
      }
    } else if (d.kind == Kind::kForce) {
      if (DisturbanceQueue::active(d, t)) {
        f = v;
        acted |= kind_bit(d.kind);
      }
    } else if (d.kind == Kind::kPayload) {
      const bool on = DisturbanceQueue::active(d, t);
      if (on && !slot.applied) {
        const double i = 1e-4 * d.magnitude;  // a compact mass: small own inertia
        target.place_payload(d.magnitude, i, p - com_b);
        payload_kg_ = d.magnitude;
        slot.applied = true;
      } else if (!on && slot.applied && d.duration_ns > 0) {
        target.remove_payload();
        payload_kg_ = 0;
        slot.used = false;
      }
      if (on) acted |= kind_bit(d.kind);
    } else if (d.kind == Kind::kObstacle) {
      if (t >= d.start_ns && !slot.applied) {
        target.place_obstacle(v, p, d.magnitude);
        slot.applied = true;
        acted |= kind_bit(d.kind);
      }
    }
    if (f.squaredNorm() > 0) {
      target.add_body_force(f, (R * (p - com_b)).cross(f));
      force_sum_ += f;
    }
  }
  return acted;
}

}  // namespace ascento::sim::detail
