#include "ascento/estimator/synchronizer.hpp"

#include <algorithm>

#include <cstdlib>

namespace ascento::estimator {

template <class S>
void Synchronizer::RingBuffer<S>::push(const S& s) noexcept {
  if (size == kRing) {
    head = (head + 1) % kRing;
    --size;
  }
  items[(head + size) % kRing] = s;
  ++size;
  any = true;
  newest = s.header.stamp_ns;
}

template <class S>
const S* Synchronizer::RingBuffer<S>::find(std::int64_t stamp) const noexcept {
  for (int i = size - 1; i >= 0; --i) {
    const S& s = items[(head + i) % kRing];
    if (s.header.stamp_ns == stamp) return &s;
    if (s.header.stamp_ns < stamp) return nullptr;  // stamps increase along the ring
  }
  return nullptr;
}

template <class S>
const S* Synchronizer::RingBuffer<S>::latest() const noexcept {
  return size > 0 ? &items[(head + size - 1) % kRing] : nullptr;
}

Synchronizer::Synchronizer(const SyncParams& params) noexcept : params_(params) {}

Ready Synchronizer::push_imu(const data::Imu& s) noexcept {
  Ready out;
  if (have_imu_ && s.header.stamp_ns <= last_imu_stamp_) {
    count_rejected();
    return out;
  }
  have_imu_ = true;
  last_imu_stamp_ = s.header.stamp_ns;
  if (params_.match == MatchMode::kLatest) {
    pending_imu_ = s;
    pending_missing_ = false;
    has_pending_ = true;
    emit(out);
    return out;
  }
  // The previous step can no longer be completed: a newer IMU sample means its wheel and hip
  // samples, if they ever come, come too late to be used in order.
  if (has_pending_) try_resolve(out, true);
  pending_imu_ = s;
  pending_missing_ = false;
  has_pending_ = true;
  try_resolve(out, false);
  return out;
}

// Wheel and hip samples alike: stamps must increase per topic; in exact mode a new one may
// complete the waiting step.
template <class S>
Ready Synchronizer::push_encoder(RingBuffer<S>& ring, const S& s) noexcept {
  Ready out;
  if (ring.any && s.header.stamp_ns <= ring.newest) {
    count_rejected();
    return out;
  }
  ring.push(s);
  if (params_.match == MatchMode::kExact && has_pending_) try_resolve(out, false);
  return out;
}

Ready Synchronizer::push_wheel(const data::WheelState& s) noexcept {
  return push_encoder(wheels_, s);
}

Ready Synchronizer::push_hip(const data::HipState& s) noexcept { return push_encoder(hips_, s); }

Ready Synchronizer::resolve_pending() noexcept {
  Ready out;
  if (params_.match == MatchMode::kExact && has_pending_) try_resolve(out, true);
  return out;
}

std::int64_t Synchronizer::orphan_stamp() const noexcept {
  if (params_.match != MatchMode::kExact || has_pending_) return 0;
  std::int64_t s = 0;
  if (wheels_.any) s = wheels_.newest;
  if (hips_.any) s = std::max(s, hips_.newest);
  return (s != 0 && (!have_imu_ || s > last_imu_stamp_)) ? s : 0;
}

Ready Synchronizer::resolve_missing_imu() noexcept {
  Ready out;
  const std::int64_t s = orphan_stamp();
  if (s == 0) return out;
  data::Imu missing;
  missing.header.stamp_ns = s;
  have_imu_ = true;
  last_imu_stamp_ = s;
  pending_imu_ = missing;
  pending_missing_ = true;
  has_pending_ = true;
  emit(out);
  return out;
}

void Synchronizer::try_resolve(Ready& out, bool force) noexcept {
  const std::int64_t k = pending_imu_.header.stamp_ns;
  // A topic is settled for step k when its sample k is here or a later stamp came (in order).
  const bool wheel_settled = wheels_.find(k) != nullptr || (wheels_.any && wheels_.newest > k);
  const bool hip_settled = hips_.find(k) != nullptr || (hips_.any && hips_.newest > k);
  if (force || (wheel_settled && hip_settled)) emit(out);
}

void Synchronizer::emit(Ready& out) noexcept {
  FusedInput& f = out.items[static_cast<std::size_t>(out.count++)];
  f = FusedInput{};
  f.imu = pending_imu_;
  f.imu_missing = pending_missing_;
  const std::int64_t k = pending_imu_.header.stamp_ns;
  const data::WheelState* w = nullptr;
  const data::HipState* h = nullptr;
  if (params_.match == MatchMode::kExact) {
    w = wheels_.find(k);
    h = hips_.find(k);
  } else {
    const auto max_age = static_cast<std::int64_t>(params_.max_age_s * 1e9);
    w = wheels_.latest();
    h = hips_.latest();
    if (w && std::llabs(k - w->header.stamp_ns) > max_age) w = nullptr;
    if (h && std::llabs(k - h->header.stamp_ns) > max_age) h = nullptr;
  }
  if (w) {
    f.has_wheel = true;
    f.wheel = *w;
    f.wheel_new = w->header.stamp_ns != last_used_wheel_;
    last_used_wheel_ = w->header.stamp_ns;
  }
  if (h) {
    f.has_hip = true;
    f.hip = *h;
    f.hip_new = h->header.stamp_ns != last_used_hip_;
    last_used_hip_ = h->header.stamp_ns;
  }
  f.rejected = rejected_since_;
  rejected_since_ = 0;
  has_pending_ = false;
}

}  // namespace ascento::estimator
