// A 3Dconnexion SpaceMouse through libspnav and spacenavd's unix socket.
//
// libspnav returns 0 from spnav_poll_event both for "no event" and for a connection the daemon
// closed, so the connection is watched here: poll() on spnav_fd() for a hang-up, and a peek for
// end of file before each read. A lost daemon stops the commands in the same period. libspnav
// also leaks its event queue on every failed spnav_open and writes without MSG_NOSIGNAL (the
// process ignores SIGPIPE: teleop_main.cpp), so reconnection first checks, with a connection of
// its own, that a daemon listens at the path libspnav would use: $SPNAV_SOCKET, else the
// `socket = PATH` line of /etc/spnavrc, else /var/run/spnav.sock (libspnav 1.0, spnav.c).
#include <poll.h>
#include <spnav.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "ascento/framework/clock.hpp"
#include "device.hpp"

namespace ascento::teleop {
namespace {

constexpr int kMaxButtons = 64;

// The socket paths libspnav 1.0 tries, in its order.
std::vector<std::string> socket_paths() {
  std::vector<std::string> out;
  if (const char* env = std::getenv("SPNAV_SOCKET"); env != nullptr && *env != '\0') {
    out.emplace_back(env);
  }
  std::ifstream rc("/etc/spnavrc");
  for (std::string line; std::getline(rc, line);) {
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    if (line.compare(first, 6, "socket") != 0) continue;
    const auto eq = line.find('=', first);
    if (eq == std::string::npos) continue;
    const auto b = line.find_first_not_of(" \t", eq + 1);
    const auto e = line.find_last_not_of(" \t\r\n");
    if (b != std::string::npos && e >= b) {
      out.push_back(line.substr(b, e - b + 1));
      break;
    }
  }
  out.emplace_back("/var/run/spnav.sock");
  return out;
}

// Whether something accepts a connection at `path`; else why not.
bool accepts(const std::string& path, std::string& why) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (path.size() >= sizeof addr.sun_path) {
    why = path + ": path too long";
    return false;
  }
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  const int s = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (s < 0) {
    why = std::string("socket: ") + std::strerror(errno);
    return false;
  }
  const bool ok = ::connect(s, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0;
  if (!ok) why = path + ": " + std::strerror(errno);
  ::close(s);
  return ok;
}

class SpaceMouse final : public InputDevice {
 public:
  explicit SpaceMouse(const TeleopConfig& config) : c_(config.spacemouse) {
    std::string why;
    if (!connect(why)) {
      throw std::runtime_error("SpaceMouse: cannot reach spacenavd (" + why +
                               "). Is spacenavd running (systemctl status spacenavd)? "
                               "SPNAV_SOCKET names another socket.");
    }
  }

  ~SpaceMouse() override {
    if (open_) spnav_close();
  }

  void poll(double, InputState& in) override {
    if (!open_ && fw::monotonic_ns() >= next_attempt_ns_) reconnect();
    if (open_) read_events(in);
    in.connected = open_ && device_present_;
    in.deadman = in.connected && held(c_.deadman);
    in.v_axis = in.connected ? axis(c_.v_axis, c_.v_invert) : 0.0;
    in.omega_axis = in.connected ? axis(c_.omega_axis, c_.omega_invert) : 0.0;
  }

  std::string description() const override {
    return "SpaceMouse '" + device_name_ + "' through spacenavd (protocol " +
           std::to_string(protocol_) + "): dead-man button " + std::to_string(c_.deadman);
  }

  std::string take_over_hint() const override {
    const int b = c_.buttons[index_of(Action::kTakeOver)];
    return b >= 0 ? "press button " + std::to_string(b) : "release and press the dead-man";
  }
  std::string control_note() const override {
    const int b = c_.buttons[index_of(Action::kTakeOver)];
    if (c_.take_over_on_arm) return "the dead-man takes over control";
    return b >= 0 ? "button " + std::to_string(b) + " takes over control"
                  : "no take_over button is mapped: control cannot be taken";
  }

 private:
  bool connect(std::string& why) {
    bool listening = false;
    for (const std::string& path : socket_paths()) {
      std::string w;
      if (accepts(path, w)) {
        listening = true;
        break;
      }
      why += (why.empty() ? "" : "; ") + w;
    }
    if (!listening) return false;
    if (spnav_open() == -1) {
      why = "spacenavd accepted a connection, libspnav's spnav_open failed";
      return false;
    }
    open_ = true;
    fd_ = spnav_fd();
    protocol_ = spnav_protocol();
    device_present_ = true;
    held_ = 0;
    axes_.fill(0);
    device_name_ = "unnamed";
    spnav_client_name("ascento teleop");
    if (protocol_ >= 1) {
      // Requests wait for their answer (at most 0.4 s each); only done when (re)connecting.
      std::array<char, 128> name{};
      if (spnav_dev_name(name.data(), static_cast<int>(name.size())) >= 0 && name[0] != '\0') {
        device_name_ = name.data();
      }
    }
    return true;
  }

  void reconnect() {
    std::string why;
    if (connect(why)) {
      say("reconnected to spacenavd: %s; press the dead-man to drive", description().c_str());
    } else {
      next_attempt_ns_ = fw::monotonic_ns() + static_cast<std::int64_t>(c_.reconnect_s * 1e9);
    }
  }

  void lost(const char* why) {
    spnav_close();
    open_ = false;
    fd_ = -1;
    held_ = 0;
    axes_.fill(0);
    next_attempt_ns_ = fw::monotonic_ns() + static_cast<std::int64_t>(c_.reconnect_s * 1e9);
    say("lost spacenavd (%s): stopped sending; reconnecting every %.1f s", why, c_.reconnect_s);
  }

  // Reads every event waiting (bounded, so a flooding daemon cannot hold the period).
  void read_events(InputState& in) {
    for (int n = 0; n < 512; ++n) {
      pollfd p{fd_, POLLIN | POLLRDHUP, 0};
      const int r = ::poll(&p, 1, 0);
      if (r < 0) {
        if (errno == EINTR) continue;
        lost(std::strerror(errno));
        return;
      }
      if (r == 0) return;
      // A hang-up ends the connection even with events still queued: they are stale now.
      if ((p.revents & (POLLHUP | POLLRDHUP | POLLERR | POLLNVAL)) != 0) {
        lost("the daemon closed the connection");
        return;
      }
      char byte = 0;
      const ssize_t k = ::recv(fd_, &byte, 1, MSG_PEEK | MSG_DONTWAIT);
      if (k == 0) {
        lost("the daemon closed the connection");
        return;
      }
      if (k < 0) {
        if (errno == EINTR) continue;
        if (errno == EAGAIN || errno == EWOULDBLOCK) return;
        lost(std::strerror(errno));
        return;
      }
      spnav_event e{};
      // 0 here is a message that is no event (an answer to a request): skipped.
      if (spnav_poll_event(&e) != 0) handle(e, in);
    }
  }

  void handle(const spnav_event& e, InputState& in) {
    switch (e.type) {
      case SPNAV_EVENT_MOTION:
        axes_ = {e.motion.x, e.motion.y, e.motion.z, e.motion.rx, e.motion.ry, e.motion.rz};
        break;
      case SPNAV_EVENT_BUTTON: {
        const int b = e.button.bnum;
        if (b < 0 || b >= kMaxButtons) break;
        const std::uint64_t bit = std::uint64_t{1} << b;
        if (e.button.press == 0) {
          held_ &= ~bit;
          break;
        }
        held_ |= bit;
        for (std::size_t i = 0; i < kActionCount; ++i) {
          if (c_.buttons[i] == b) in.press(static_cast<Action>(i));
        }
        break;
      }
      case SPNAV_EVENT_DEV:
        if (e.dev.op == SPNAV_DEV_RM && device_present_) {
          device_present_ = false;
          held_ = 0;
          axes_.fill(0);
          say("spacenavd reports the SpaceMouse removed: stopped sending");
        } else if (e.dev.op == SPNAV_DEV_ADD && !device_present_) {
          device_present_ = true;
          say("spacenavd reports a SpaceMouse added: press the dead-man to drive");
        }
        break;
      default:
        break;
    }
  }

  bool held(int button) const {
    return button >= 0 && button < kMaxButtons && (held_ & (std::uint64_t{1} << button)) != 0;
  }

  double axis(PuckAxis a, bool invert) const {
    const double x = axes_[static_cast<std::size_t>(a)] / c_.full_scale;
    return std::clamp(invert ? -x : x, -1.0, 1.0);
  }

  SpaceMouseConfig c_;
  bool open_ = false;
  int fd_ = -1;
  int protocol_ = 0;
  bool device_present_ = false;
  std::uint64_t held_ = 0;  // buttons held, bit n = button n
  std::array<int, 6> axes_{};
  std::string device_name_ = "unnamed";
  std::int64_t next_attempt_ns_ = 0;
};

}  // namespace

std::unique_ptr<InputDevice> make_spacemouse(const TeleopConfig& config) {
  return std::make_unique<SpaceMouse>(config);
}

}  // namespace ascento::teleop
