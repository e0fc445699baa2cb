// The callback gate: one per process (Context). Every callback of every node of the process runs
// under it: subscription callbacks, wall-timer ticks, deadline and liveliness events, on_shutdown.
// So no two callbacks of a process ever run at the same time, and a callback that publishes
// (which, between nodes of one process, delivers into the other node's callback on the same
// thread) never waits for a lock another callback holds.
//
// Why one gate and not one mutex per node: with a mutex per node, a composed process
// deadlocked. The simulator's thread ran imu -> estimator -> lqr (holding the lqr's mutex) and
// published ctrl/lqr into the supervisor, whose mutex a DDS receive thread held while it ran an
// operator_command callback that published robot_mode into the lqr: each waited for the other
// (console_browser_test, under load, at the take-over).
//
// Why never block in a DDS listener: Fast DDS calls a listener holding that reader's mutex, and a
// callback holding the gate takes the mutexes of the readers it publishes to. A listener that
// waited for the gate while another thread held it and published to that listener's reader
// would deadlock again. So a listener only tries the gate: if another thread holds it, the work
// is queued (run_or_defer) and the holder runs it before it lets the gate go. Threads that hold
// no DDS lock (timers, workers, shutdown) lock the gate and wait.
//
// Lockable (lock, try_lock, unlock): std::scoped_lock l(node.callback_mutex()).
#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>
#include <vector>

namespace ascento::fw {

class CallbackGate {
 public:
  // Work that runs under the gate: now, or later on the thread that holds it. Queued at most once
  // at a time (a second request while queued is the same work).
  class Deferred {
   public:
    virtual void run_deferred() = 0;

   protected:
    Deferred() = default;
    ~Deferred() = default;
    Deferred(const Deferred&) = delete;
    Deferred& operator=(const Deferred&) = delete;

   private:
    friend class CallbackGate;
    std::atomic<bool> queued_{false};
  };

  CallbackGate();
  CallbackGate(const CallbackGate&) = delete;
  CallbackGate& operator=(const CallbackGate&) = delete;

  // Waits for the gate: only for threads that hold no DDS reader or writer lock.
  void lock();
  bool try_lock();
  // The outermost unlock first runs what other threads queued meanwhile.
  void unlock();

  // Runs `work` under the gate now if it is free or this thread holds it; else queues it for the
  // holder, who runs it before letting the gate go. Never waits: for DDS listeners.
  void run_or_defer(Deferred& work);
  // Takes `work` out of the queue (call with the gate held, before `work` is destroyed).
  void forget(Deferred& work);

  // Runs queued by another thread and run later by the gate's holder (a figure for tests).
  std::uint64_t deferred_runs() const { return deferred_runs_.load(std::memory_order_relaxed); }

 private:
  void run_queued();  // the holder, at depth 1

  std::recursive_mutex mutex_;
  int depth_ = 0;  // read and written by the holder only
  std::mutex queue_mutex_;
  std::vector<Deferred*> queue_;    // guarded by queue_mutex_
  std::vector<Deferred*> running_;  // the holder's: swapped with queue_, so nothing allocates
  std::atomic<bool> any_queued_{false};
  std::atomic<std::uint64_t> deferred_runs_{0};
};

}  // namespace ascento::fw
