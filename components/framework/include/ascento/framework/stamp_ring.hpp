// Matching the samples of several topics by their stamps: the one rule that the estimator (an IMU
// sample with the wheel and hip samples of its step) and the supervisor (a state estimate with the
// controllers' proposals of its step) share. No DDS, no clock, no allocation: cores include it.
//
// Every sample carries the stamp of the step it belongs to (header.stamp_ns). A StampRing keeps
// the newest N samples of one topic. A topic comes from one writer, in order, so its stamps
// increase: a stamp it holds already is a duplicate, and one older than its newest came out of
// order; both are refused (the first sample of a step stands). Hence the matching rule:
//
//   the topic is settled for step k when its sample k is here, or a later stamp arrived
//   (sample k will not come any more).
//
// A step is complete, and may be decided, when every topic it waits for is settled for it; what
// to do with a topic that is settled without its sample (a step with it missing, a stale slot) is
// the caller's.
#pragma once

#include <array>
#include <cstdint>

namespace ascento::fw {

template <class T, int N>
class StampRing {
  static_assert(N > 0, "a ring holds at least one sample");

 public:
  enum class Push : std::uint8_t {
    kStored,
    kDuplicate,   // a sample of that stamp is held already
    kOutOfOrder,  // older than the newest held: its step has been settled without it
  };

  // Keeps `value` as the sample of step `stamp`; the oldest falls out when the ring is full.
  Push push(std::int64_t stamp, const T& value) noexcept {
    if (size_ > 0 && stamp <= newest_) {
      return find(stamp) != nullptr ? Push::kDuplicate : Push::kOutOfOrder;
    }
    if (size_ == N) {
      head_ = (head_ + 1) % N;
      --size_;
    }
    Item& it = items_[static_cast<std::size_t>((head_ + size_) % N)];
    it.stamp = stamp;
    it.value = value;
    ++size_;
    newest_ = stamp;
    return Push::kStored;
  }

  // The sample of step `stamp`, nullptr if it is not held.
  const T* find(std::int64_t stamp) const noexcept {
    for (int i = size_ - 1; i >= 0; --i) {
      const Item& it = items_[static_cast<std::size_t>((head_ + i) % N)];
      if (it.stamp == stamp) return &it.value;
      if (it.stamp < stamp) return nullptr;  // stamps increase along the ring
    }
    return nullptr;
  }

  // The newest sample, nullptr before the first.
  const T* latest() const noexcept {
    return size_ > 0 ? &items_[static_cast<std::size_t>((head_ + size_ - 1) % N)].value : nullptr;
  }

  // Step k's sample is here, or a later stamp came: sample k will not come any more.
  bool settled(std::int64_t k) const noexcept {
    return size_ > 0 && (newest_ > k || find(k) != nullptr);
  }

  bool any() const noexcept { return size_ > 0; }
  // The newest stamp held (meaningful once any()).
  std::int64_t newest() const noexcept { return newest_; }

 private:
  struct Item {
    std::int64_t stamp = 0;
    T value{};
  };
  std::array<Item, static_cast<std::size_t>(N)> items_{};
  int size_ = 0, head_ = 0;  // head_: index of the oldest
  std::int64_t newest_ = 0;
};

}  // namespace ascento::fw
