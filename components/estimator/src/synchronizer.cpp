#include "ascento/estimator/synchronizer.hpp"

#include <algorithm>

#include <cstdlib>

namespace ascento::estimator {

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
Ready Synchronizer::push_encoder(Ring<S>& ring, const S& s) noexcept {
  Ready out;
  if (ring.push(s.header.stamp_ns, s) != Ring<S>::Push::kStored) {
    count_rejected();
    return out;
  }
  if (params_.match == MatchMode::kExact) {
    if (has_pending_)
      try_resolve(out, false);
    else
      try_missing_imu(out);
  }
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
  if (wheels_.any()) s = wheels_.newest();
  if (hips_.any()) s = std::max(s, hips_.newest());
  return (s != 0 && (!have_imu_ || s > last_imu_stamp_)) ? s : 0;
}

Ready Synchronizer::resolve_missing_imu() noexcept {
  Ready out;
  const std::int64_t s = orphan_stamp();
  if (s != 0) emit_missing_imu(out, s);
  return out;
}

void Synchronizer::emit_missing_imu(Ready& out, std::int64_t k) noexcept {
  data::Imu missing;
  missing.header.stamp_ns = k;
  have_imu_ = true;
  last_imu_stamp_ = k;
  pending_imu_ = missing;
  pending_missing_ = true;
  has_pending_ = true;
  emit(out);
}

Ready Synchronizer::expect(std::int64_t stamp, std::uint8_t sensors) noexcept {
  Ready out;
  using CS = data::ClockSensors;
  if (params_.match != MatchMode::kExact || (sensors & CS::kStated) == 0 || stamp <= 0) return out;
  if (stamp <= announced_stamp_) return out;  // in order, once per step
  announced_stamp_ = stamp;
  announced_ = sensors;
  if (has_pending_)
    try_resolve(out, false);
  else
    try_missing_imu(out);
  return out;
}

void Synchronizer::try_missing_imu(Ready& out) noexcept {
  using CS = data::ClockSensors;
  const std::int64_t k = announced_stamp_;
  if (k == 0 || carries(k, CS::kImu) || has_pending_ || (have_imu_ && k <= last_imu_stamp_)) return;
  const bool wheel = !carries(k, CS::kWheel) || wheels_.find(k) != nullptr;
  const bool hip = !carries(k, CS::kHip) || hips_.find(k) != nullptr;
  if (!wheel || !hip || (!carries(k, CS::kWheel) && !carries(k, CS::kHip))) return;
  emit_missing_imu(out, k);
}

void Synchronizer::try_resolve(Ready& out, bool force) noexcept {
  using CS = data::ClockSensors;
  const std::int64_t k = pending_imu_.header.stamp_ns;
  const bool wheel = wheels_.settled(k) || !carries(k, CS::kWheel);
  const bool hip = hips_.settled(k) || !carries(k, CS::kHip);
  if (force || (wheel && hip)) emit(out);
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
