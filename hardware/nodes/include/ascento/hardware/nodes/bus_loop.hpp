// The cyclic bus loop of the CAN driver nodes (wheel_driver, hip_driver), without DDS, so that a
// test program (in-process with a FakeBus, or the QEMU guest on a kernel CAN interface) runs the
// exact code path the node runs.
//
// A cycle: at each deadline (absolute, CLOCK_MONOTONIC, period `cycle_ns`) the driver core steps
// (bring-up progress, or the setpoint frames plus SYNC) and its frames are sent. Between
// deadlines the loop waits on the socket and hands every received frame (kernel receive stamp) to
// the core. A state sample is complete when every frame of `SampleIds` (e.g. TPDO1 and TPDO2 of
// both EPOS4s) has arrived since the last cycle: the sample is then handed out once, stamped by
// the core with the receive stamp of those frames. When a deadline is missed by more than one
// period the schedule restarts from now (counted in `overruns()`), it never bursts cycles.
//
// The driver type needs: start(now), on_frame(StampedFrame), step(now, OutQueue&), state(),
// shutdown(OutQueue&) (Epos4Driver, HipDriver). Nothing here throws or allocates.
#pragma once

#include <time.h>

#include <array>
#include <cstdint>
#include <mutex>
#include <type_traits>

#include "ascento/hardware/can/bus.hpp"
#include "ascento/hardware/can/frame.hpp"

namespace ascento::hardware::nodes {

inline std::int64_t monotonic_now_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

// Standard-frame ids that together complete one state sample (at most 8).
struct SampleIds {
  std::array<std::uint32_t, 8> id{};
  int count = 0;
};

template <class Driver>
class BusCycle {
 public:
  // `cycle_ns` > 0. The driver outlives the cycle.
  BusCycle(Driver& driver, std::int64_t cycle_ns, const SampleIds& ids) noexcept
      : driver_(driver), cycle_ns_(cycle_ns), ids_(ids), full_((1u << ids.count) - 1u) {}

  // Starts the driver's bring-up; the first cycle is due now.
  void start(std::int64_t now_ns) noexcept {
    driver_.start(now_ns);
    next_ns_ = now_ns;
  }

  // Hands a received frame to the core. True when this frame completed the current cycle's
  // state sample (once per cycle).
  bool on_frame(const can::StampedFrame& f) noexcept {
    driver_.on_frame(f);
    if (f.frame.extended || f.frame.rtr) return false;
    for (int i = 0; i < ids_.count; ++i) {
      if (f.frame.id == ids_.id[i]) seen_ |= 1u << i;
    }
    if (!completed_ && full_ != 0 && seen_ == full_) {
      completed_ = true;
      ++samples_;
      return true;
    }
    return false;
  }

  // Runs the cycle if it is due: clears `out` and fills it with the frames to send. True if a
  // cycle ran.
  bool poll(std::int64_t now_ns, can::OutQueue& out) noexcept {
    if (now_ns < next_ns_) return false;
    out.clear();
    driver_.step(now_ns, out);
    seen_ = 0;
    completed_ = false;
    ++cycles_;
    next_ns_ += cycle_ns_;
    if (next_ns_ <= now_ns - cycle_ns_) {
      ++overruns_;
      next_ns_ = now_ns + cycle_ns_;
    }
    return true;
  }

  std::int64_t next_cycle_ns() const noexcept { return next_ns_; }
  std::uint64_t cycles() const noexcept { return cycles_; }
  std::uint64_t samples() const noexcept { return samples_; }
  std::uint64_t overruns() const noexcept { return overruns_; }
  Driver& driver() noexcept { return driver_; }

 private:
  Driver& driver_;
  std::int64_t cycle_ns_;
  SampleIds ids_;
  std::uint32_t full_;
  std::uint32_t seen_ = 0;
  bool completed_ = false;
  std::int64_t next_ns_ = 0;
  std::uint64_t cycles_ = 0, samples_ = 0, overruns_ = 0;
};

// The node's bus thread body: runs `cycle` on `bus` until `stop()` is true, then sends the driver's
// stop frames (shutdown()). `wait(bus, timeout_ns)` blocks until the bus is readable or the time
// passes (SocketCanBus::wait_readable). The driver is only touched with `mutex` held, so another
// thread may offer commands meanwhile. With the mutex released:
//   on_sample(state, now)  a state sample completed (copy of driver.state())
//   on_cycle(now)          after each cycle's frames were sent (logging, slow status)
template <class Driver, class BusT, class Stop, class Wait, class OnSample, class OnCycle>
void run_bus_loop(BusT& bus, BusCycle<Driver>& cycle, std::mutex& mutex, Stop stop, Wait wait,
                  OnSample on_sample, OnCycle on_cycle) noexcept {
  can::OutQueue out;
  can::StampedFrame f;
  {
    std::lock_guard<std::mutex> l(mutex);
    cycle.start(monotonic_now_ns());
  }
  while (!stop()) {
    const std::int64_t wait_ns = cycle.next_cycle_ns() - monotonic_now_ns();
    if (wait_ns > 0) wait(bus, wait_ns);
    bool sample = false, ran = false;
    std::remove_cvref_t<decltype(cycle.driver().state())> state{};
    std::int64_t now = 0;
    {
      std::lock_guard<std::mutex> l(mutex);
      while (bus.receive(f)) {
        if (cycle.on_frame(f)) {
          sample = true;
          state = cycle.driver().state();
        }
      }
      now = monotonic_now_ns();
      if (cycle.poll(now, out)) {
        can::send_all(bus, out);
        ran = true;
      }
    }
    if (sample) on_sample(state, now);
    if (ran) on_cycle(now);
  }
  std::lock_guard<std::mutex> l(mutex);
  out.clear();
  cycle.driver().shutdown(out);
  can::send_all(bus, out);
}

}  // namespace ascento::hardware::nodes
