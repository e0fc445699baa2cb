#include "ascento/hardware/can/socketcan_bus.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/netlink.h>
#include <linux/can/raw.h>
#include <linux/net_tstamp.h>
#include <linux/rtnetlink.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdint>
#include <cstring>
#include <system_error>

namespace ascento::hardware::can {

namespace {

std::int64_t clock_ns(clockid_t id) noexcept {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

[[noreturn]] void fail(const std::string& what, const std::string& interface, int err) {
  throw std::system_error(err, std::generic_category(),
                          "SocketCAN interface '" + interface + "': " + what);
}

}  // namespace

SocketCanBus::SocketCanBus(const std::string& interface, const std::vector<Filter>& filters)
    : interface_(interface) {
  if (interface.empty() || interface.size() >= IFNAMSIZ)
    fail("bad interface name", interface, EINVAL);
  fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd_ < 0) fail("socket(PF_CAN) failed (kernel without CAN?)", interface, errno);
  ifindex_ = static_cast<int>(if_nametoindex(interface.c_str()));
  if (ifindex_ == 0) {
    const int e = errno;
    ::close(fd_);
    fail("no such interface", interface, e);
  }
  auto setopt = [&](int level, int name, const void* v, socklen_t len, const char* what) {
    if (::setsockopt(fd_, level, name, v, len) < 0) {
      const int e = errno;
      ::close(fd_);
      fail(what, interface, e);
    }
  };
  if (!filters.empty()) {
    std::vector<can_filter> kf;
    kf.reserve(filters.size());
    for (const Filter& f : filters) kf.push_back({f.id, f.mask});
    setopt(SOL_CAN_RAW, CAN_RAW_FILTER, kf.data(),
           static_cast<socklen_t>(kf.size() * sizeof(can_filter)), "CAN_RAW_FILTER");
  }
  // Every error class: bus-off, controller state changes and restarts drive state().
  const can_err_mask_t err_mask = CAN_ERR_MASK;
  setopt(SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof(err_mask), "CAN_RAW_ERR_FILTER");
  const int one = 1;
  setopt(SOL_SOCKET, SO_TIMESTAMPNS, &one, sizeof(one), "SO_TIMESTAMPNS");
  setopt(SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof(one), "SO_RXQ_OVFL");
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifindex_;
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) < 0) {
    const int e = errno;
    ::close(fd_);
    fail("bind failed", interface, e);
  }
}

SocketCanBus::~SocketCanBus() {
  if (fd_ >= 0) ::close(fd_);
}

bool SocketCanBus::send(const Frame& f) noexcept {
  if (f.len > 8) {
    ++stats_.tx_failed;
    return false;
  }
  can_frame kf{};
  kf.can_id = f.extended ? ((f.id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (f.id & CAN_SFF_MASK);
  if (f.rtr) kf.can_id |= CAN_RTR_FLAG;
  kf.len = f.len;
  std::memcpy(kf.data, f.data.data(), f.len);
  const ssize_t n = ::send(fd_, &kf, sizeof(kf), MSG_DONTWAIT);
  if (n != static_cast<ssize_t>(sizeof(kf))) {
    ++stats_.tx_failed;
    // ENOBUFS: the device queue is full (typical when no node acknowledges or bus-off);
    // ENETDOWN: the interface went down.
    if (n < 0 && errno == ENETDOWN) state_ = BusState::kDown;
    return false;
  }
  ++stats_.tx_frames;
  return true;
}

bool SocketCanBus::receive(StampedFrame& out) noexcept {
  for (;;) {
    can_frame kf{};
    iovec iov{&kf, sizeof(kf)};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t))];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof(control);
    const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (n < 0) {
      if (errno == ENETDOWN) state_ = BusState::kDown;
      return false;  // EAGAIN: nothing pending
    }
    if (n < static_cast<ssize_t>(sizeof(kf))) continue;  // not a classic frame: ignore
    std::int64_t stamp_rt = -1;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_TIMESTAMPNS) {
        timespec ts{};
        std::memcpy(&ts, CMSG_DATA(c), sizeof(ts));
        stamp_rt = static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
      } else if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
        std::uint32_t drops = 0;
        std::memcpy(&drops, CMSG_DATA(c), sizeof(drops));
        if (drops != last_drop_count_) {
          stats_.rx_overflows += drops - last_drop_count_;
          last_drop_count_ = drops;
        }
      }
    }
    if (kf.can_id & CAN_ERR_FLAG) {
      handle_error_frame(kf.can_id, kf.data);
      continue;
    }
    const std::int64_t mono = clock_ns(CLOCK_MONOTONIC);
    if (stamp_rt >= 0) {
      if (offset_ns_ == 0 || mono - offset_checked_ns_ > 1'000'000'000) refresh_clock_offset();
      out.stamp_ns = stamp_rt - offset_ns_;
      if (out.stamp_ns > mono) out.stamp_ns = mono;  // never in the future
    } else {
      out.stamp_ns = mono;
    }
    Frame& f = out.frame;
    f.extended = (kf.can_id & CAN_EFF_FLAG) != 0;
    f.rtr = (kf.can_id & CAN_RTR_FLAG) != 0;
    f.id = kf.can_id & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
    f.len = kf.len > 8 ? 8 : kf.len;
    f.data = {};
    std::memcpy(f.data.data(), kf.data, f.len);
    ++stats_.rx_frames;
    // A frame received means the controller is on the bus again.
    if (state_ == BusState::kBusOff || state_ == BusState::kDown) state_ = BusState::kErrorActive;
    return true;
  }
}

void SocketCanBus::refresh_clock_offset() noexcept {
  // A preemption between the two clock reads would put its length into the offset (and into
  // every stamp until the next refresh): read monotonic-realtime-monotonic a few times, keep the
  // tightest bracket, and replace the current offset only by one read at least as tightly
  // (or when the current one is over ten seconds old, to follow clock adjustments).
  std::int64_t window = INT64_MAX, offset = 0, read_at = 0;
  for (int i = 0; i < 8; ++i) {
    const std::int64_t m0 = clock_ns(CLOCK_MONOTONIC);
    const std::int64_t rt = clock_ns(CLOCK_REALTIME);
    const std::int64_t m1 = clock_ns(CLOCK_MONOTONIC);
    if (m1 - m0 < window) {
      window = m1 - m0;
      offset = rt - (m0 + (m1 - m0) / 2);
      read_at = m1;
    }
  }
  if (offset_ns_ == 0 || window <= offset_window_ns_ ||
      read_at - offset_read_ns_ > 10'000'000'000) {
    offset_ns_ = offset;
    offset_window_ns_ = window;
    offset_read_ns_ = read_at;
  }
  offset_checked_ns_ = read_at;
}

void SocketCanBus::handle_error_frame(std::uint32_t can_id, const std::uint8_t* data) noexcept {
  ++stats_.error_frames;
  last_error_class_ = can_id & CAN_ERR_MASK;
  if (can_id & CAN_ERR_BUSOFF) {
    if (state_ != BusState::kBusOff) ++stats_.bus_off_events;
    state_ = BusState::kBusOff;
  }
  if (can_id & CAN_ERR_RESTARTED) {
    ++stats_.restarts;
    state_ = BusState::kErrorActive;
  }
  if (can_id & CAN_ERR_CRTL) {
    const std::uint8_t c = data[1];
    if (c & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) {
      state_ = BusState::kErrorPassive;
    } else if (c & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) {
      state_ = BusState::kErrorWarning;
    }
#ifdef CAN_ERR_CRTL_ACTIVE
    if (c & CAN_ERR_CRTL_ACTIVE) state_ = BusState::kErrorActive;
#endif
  }
}

bool SocketCanBus::wait_readable(std::int64_t timeout_ns) const noexcept {
  pollfd p{fd_, POLLIN, 0};
  timespec ts{static_cast<time_t>(timeout_ns / 1000000000LL),
              static_cast<long>(timeout_ns % 1000000000LL)};
  return ::ppoll(&p, 1, &ts, nullptr) > 0 && (p.revents & POLLIN);
}

// rtnetlink: one RTM_NEWLINK request, answered by an ACK carrying an errno.
namespace {

struct NlRequest {
  nlmsghdr hdr;
  ifinfomsg ifi;
  char attrs[256];
};

rtattr* add_attr(NlRequest& r, int type, const void* data, int len) {
  const int aligned = NLMSG_ALIGN(r.hdr.nlmsg_len);
  auto* a = reinterpret_cast<rtattr*>(reinterpret_cast<char*>(&r) + aligned);
  a->rta_type = static_cast<unsigned short>(type);
  a->rta_len = static_cast<unsigned short>(RTA_LENGTH(len));
  if (len > 0) std::memcpy(RTA_DATA(a), data, len);
  r.hdr.nlmsg_len = aligned + RTA_ALIGN(a->rta_len);
  return a;
}
void end_nest(NlRequest& r, rtattr* nest) {
  nest->rta_len = static_cast<unsigned short>(reinterpret_cast<char*>(&r) + r.hdr.nlmsg_len -
                                              reinterpret_cast<char*>(nest));
}

NlRequest new_link_request(int ifindex) {
  NlRequest r{};
  r.hdr.nlmsg_len = NLMSG_LENGTH(sizeof(ifinfomsg));
  r.hdr.nlmsg_type = RTM_NEWLINK;
  r.hdr.nlmsg_flags = NLM_F_REQUEST | NLM_F_ACK;
  r.hdr.nlmsg_seq = 1;
  r.ifi.ifi_family = AF_UNSPEC;
  r.ifi.ifi_index = ifindex;
  return r;
}

int talk(NlRequest& r) noexcept {
  const int fd = ::socket(AF_NETLINK, SOCK_RAW | SOCK_CLOEXEC, NETLINK_ROUTE);
  if (fd < 0) return errno;
  sockaddr_nl sa{};
  sa.nl_family = AF_NETLINK;
  int result = 0;
  if (::sendto(fd, &r, r.hdr.nlmsg_len, 0, reinterpret_cast<sockaddr*>(&sa), sizeof(sa)) < 0) {
    result = errno;
  } else {
    char buf[1024];
    const ssize_t n = ::recv(fd, buf, sizeof(buf), 0);
    if (n < 0) {
      result = errno;
    } else {
      auto* h = reinterpret_cast<nlmsghdr*>(buf);
      if (NLMSG_OK(h, static_cast<unsigned>(n)) && h->nlmsg_type == NLMSG_ERROR) {
        result = -reinterpret_cast<nlmsgerr*>(NLMSG_DATA(h))->error;
      }
    }
  }
  ::close(fd);
  return result;
}

rtattr* begin_can_data(NlRequest& r, rtattr** linkinfo) {
  *linkinfo = add_attr(r, IFLA_LINKINFO, nullptr, 0);
  add_attr(r, IFLA_INFO_KIND, "can", 3);
  return add_attr(r, IFLA_INFO_DATA, nullptr, 0);
}

}  // namespace

int SocketCanBus::restart() noexcept {
  NlRequest r = new_link_request(ifindex_);
  rtattr* linkinfo = nullptr;
  rtattr* data = begin_can_data(r, &linkinfo);
  const std::uint32_t one = 1;
  add_attr(r, IFLA_CAN_RESTART, &one, sizeof(one));
  end_nest(r, data);
  end_nest(r, linkinfo);
  return talk(r);
}

int set_link_up(const std::string& interface, bool up) noexcept {
  const int index = static_cast<int>(if_nametoindex(interface.c_str()));
  if (index == 0) return ENODEV;
  NlRequest r = new_link_request(index);
  r.ifi.ifi_change = IFF_UP;
  r.ifi.ifi_flags = up ? IFF_UP : 0;
  return talk(r);
}

int set_bitrate(const std::string& interface, std::uint32_t bitrate,
                std::uint32_t restart_ms) noexcept {
  const int index = static_cast<int>(if_nametoindex(interface.c_str()));
  if (index == 0) return ENODEV;
  NlRequest r = new_link_request(index);
  rtattr* linkinfo = nullptr;
  rtattr* data = begin_can_data(r, &linkinfo);
  can_bittiming bt{};
  bt.bitrate = bitrate;
  add_attr(r, IFLA_CAN_BITTIMING, &bt, sizeof(bt));
  add_attr(r, IFLA_CAN_RESTART_MS, &restart_ms, sizeof(restart_ms));
  end_nest(r, data);
  end_nest(r, linkinfo);
  return talk(r);
}

}  // namespace ascento::hardware::can
