#include "ascento/framework/callback_gate.hpp"

#include <algorithm>

namespace ascento::fw {

namespace {
// Room for every subscription and event of a large composed process before a queue grows.
constexpr std::size_t kQueueCapacity = 256;
}  // namespace

CallbackGate::CallbackGate() {
  queue_.reserve(kQueueCapacity);
  running_.reserve(kQueueCapacity);
}

void CallbackGate::lock() {
  mutex_.lock();
  ++depth_;
}

bool CallbackGate::try_lock() {
  if (!mutex_.try_lock()) return false;
  ++depth_;
  return true;
}

void CallbackGate::unlock() {
  for (;;) {
    if (depth_ == 1 && any_queued_.load(std::memory_order_acquire)) {
      run_queued();
      continue;
    }
    --depth_;
    const bool outermost = depth_ == 0;
    mutex_.unlock();
    // Work queued after the last look and before the unlock: its thread's second try (in
    // run_or_defer) may have failed while this one still held the gate, so take it back.
    if (!outermost || !any_queued_.load(std::memory_order_acquire) || !try_lock()) return;
  }
}

void CallbackGate::run_queued() {
  running_.clear();
  {
    std::lock_guard<std::mutex> l(queue_mutex_);
    std::swap(running_, queue_);
    any_queued_.store(false, std::memory_order_release);
  }
  for (Deferred* d : running_) {
    // Cleared before it runs: what arrives while it runs queues it again.
    d->queued_.store(false, std::memory_order_release);
    d->run_deferred();
    deferred_runs_.fetch_add(1, std::memory_order_relaxed);
  }
  running_.clear();
}

void CallbackGate::run_or_defer(Deferred& work) {
  if (try_lock()) {
    work.run_deferred();
    unlock();
    return;
  }
  if (!work.queued_.exchange(true, std::memory_order_acq_rel)) {
    std::lock_guard<std::mutex> l(queue_mutex_);
    queue_.push_back(&work);
    any_queued_.store(true, std::memory_order_release);
  }
  // The holder may have let the gate go before it saw the queue: then run it here.
  if (try_lock()) unlock();
}

void CallbackGate::forget(Deferred& work) {
  std::lock_guard<std::mutex> l(queue_mutex_);
  std::erase(queue_, &work);
  work.queued_.store(false, std::memory_order_release);
}

}  // namespace ascento::fw
