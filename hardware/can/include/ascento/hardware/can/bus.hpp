// The bus a driver talks through: SocketCAN on hardware, FakeBus in tests. Both non-blocking.
#pragma once

#include <cstdint>

#include "ascento/hardware/can/frame.hpp"

namespace ascento::hardware::can {

// Controller state as reported by error frames (or Down when the interface is not up).
enum class BusState : std::uint8_t { kErrorActive, kErrorWarning, kErrorPassive, kBusOff, kDown };

const char* to_string(BusState s) noexcept;

class Bus {
 public:
  virtual ~Bus() = default;
  // Queues a frame for transmission. False if it could not be queued (queue full, bus off,
  // interface down); never blocks.
  virtual bool send(const Frame& f) noexcept = 0;
  // Takes the next received data frame, if any. Never blocks. Error frames are consumed here
  // and update state() instead of being returned.
  virtual bool receive(StampedFrame& out) noexcept = 0;
  virtual BusState state() const noexcept = 0;
};

// Sends every frame of a queue; returns how many were accepted by the bus.
template <class Queue>
int send_all(Bus& bus, const Queue& q) noexcept {
  int n = 0;
  for (const Frame& f : q) n += bus.send(f) ? 1 : 0;
  return n;
}

// Hands every pending received frame to a driver core (anything with on_frame(StampedFrame)).
template <class Driver>
int drain(Bus& bus, Driver& driver) noexcept {
  int n = 0;
  StampedFrame f;
  while (bus.receive(f)) {
    driver.on_frame(f);
    ++n;
  }
  return n;
}

}  // namespace ascento::hardware::can
