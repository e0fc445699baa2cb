// An in-process CAN bus for core tests: any number of endpoints, every frame sent by one endpoint
// is delivered to all others (like a real bus, a sender does not hear itself), stamped with the
// bus's test time. Every frame is also logged in order, for byte-for-byte and bus-load checks.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <vector>

#include "ascento/hardware/can/bus.hpp"

namespace ascento::hardware::can {

class FakeBus {
 public:
  class Endpoint : public Bus {
   public:
    bool send(const Frame& f) noexcept override;
    bool receive(StampedFrame& out) noexcept override;
    BusState state() const noexcept override { return bus_->state_; }
    std::size_t pending() const { return rx_.size(); }

   private:
    friend class FakeBus;
    FakeBus* bus_ = nullptr;
    int index_ = 0;
    std::deque<StampedFrame> rx_;
  };

  struct LoggedFrame {
    int sender;
    std::int64_t stamp_ns;
    Frame frame;
  };

  // Creates a new endpoint; the reference stays valid for the bus's lifetime.
  Endpoint& add_endpoint();
  void set_time(std::int64_t now_ns) { now_ns_ = now_ns; }
  // Faults: a bus-off (or down) bus accepts nothing; drop_next(n) silently loses n frames.
  void set_state(BusState s) { state_ = s; }
  void drop_next(int n) { drop_ = n; }

  const std::vector<LoggedFrame>& log() const { return log_; }
  void clear_log() { log_.clear(); }

 private:
  std::vector<std::unique_ptr<Endpoint>> endpoints_;
  std::vector<LoggedFrame> log_;
  std::int64_t now_ns_ = 0;
  BusState state_ = BusState::kErrorActive;
  int drop_ = 0;
};

}  // namespace ascento::hardware::can
