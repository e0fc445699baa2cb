// A raw SocketCAN socket (PF_CAN / SOCK_RAW / CAN_RAW) bound to one named interface:
// non-blocking, with receive filters, error frames, kernel receive timestamps and bus-off handling.
//
// Receive stamps: the kernel stamps each frame at reception (SO_TIMESTAMPNS, CLOCK_REALTIME);
// the bus converts them to CLOCK_MONOTONIC with the realtime-monotonic offset, re-read once a
// second (kept only when read at least as precisely, or after ten seconds), so a wall-clock step
// shifts stamps for at most ten seconds.
//
// Bus-off: the kernel reports it as an error frame (CAN_ERR_BUSOFF) and state() becomes kBusOff;
// send() then fails. Recovery is either automatic (the interface's restart-ms, set where the
// interface is configured) or explicit through restart(), which asks the kernel over rtnetlink
// to restart the controller (the same request as `ip link set <if> type can restart`).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "ascento/hardware/can/bus.hpp"

namespace ascento::hardware::can {

// A receive filter: a frame passes if (frame_id & mask) == (id & mask). (CAN_RAW_FILTER)
struct Filter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
};

struct SocketCanStats {
  std::uint64_t rx_frames = 0;
  std::uint64_t tx_frames = 0;
  std::uint64_t tx_failed = 0;     // send() returned false (queue full, bus off, down)
  std::uint64_t error_frames = 0;  // error frames received
  std::uint64_t bus_off_events = 0;
  std::uint64_t restarts = 0;      // CAN_ERR_RESTARTED seen
  std::uint64_t rx_overflows = 0;  // frames the kernel dropped for this socket (SO_RXQ_OVFL)
};

class SocketCanBus : public Bus {
 public:
  // Opens and binds the socket. Empty `filters` receives every frame. Throws std::system_error
  // naming the interface if it does not exist or the socket cannot be set up (configure time).
  explicit SocketCanBus(const std::string& interface, const std::vector<Filter>& filters = {});
  ~SocketCanBus() override;
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  bool send(const Frame& f) noexcept override;
  bool receive(StampedFrame& out) noexcept override;
  BusState state() const noexcept override { return state_; }

  // Waits until a frame (or error frame) can be read or `timeout_ns` passes. True if readable.
  bool wait_readable(std::int64_t timeout_ns) const noexcept;
  // Asks the kernel to restart the controller after bus-off (needs CAP_NET_ADMIN). Returns 0 or
  // an errno value (EBUSY/EINVAL when the controller is not bus-off or not a real controller).
  int restart() noexcept;

  int fd() const noexcept { return fd_; }
  const std::string& interface() const noexcept { return interface_; }
  const SocketCanStats& stats() const noexcept { return stats_; }
  // The last error frame's class bits (CAN_ERR_* of linux/can/error.h) and data bytes.
  std::uint32_t last_error_class() const noexcept { return last_error_class_; }

 private:
  void handle_error_frame(std::uint32_t can_id, const std::uint8_t* data) noexcept;
  void refresh_clock_offset() noexcept;

  std::string interface_;
  int ifindex_ = 0;
  int fd_ = -1;
  BusState state_ = BusState::kErrorActive;
  SocketCanStats stats_;
  std::uint32_t last_error_class_ = 0;
  std::uint32_t last_drop_count_ = 0;
  std::int64_t offset_ns_ = 0;          // CLOCK_REALTIME - CLOCK_MONOTONIC
  std::int64_t offset_read_ns_ = 0;     // monotonic time the offset was read
  std::int64_t offset_window_ns_ = 0;   // how tightly it was bracketed
  std::int64_t offset_checked_ns_ = 0;  // last refresh attempt
};

// Link set-up through rtnetlink, for test programs and tools (the robot configures its interfaces
// with systemd-networkd). Each returns 0 or an errno value.
int set_link_up(const std::string& interface, bool up) noexcept;
int set_bitrate(const std::string& interface, std::uint32_t bitrate,
                std::uint32_t restart_ms) noexcept;

}  // namespace ascento::hardware::can
