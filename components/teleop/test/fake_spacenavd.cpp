// A stand-in for spacenavd for the teleop tests: it listens on a unix socket of the test's own
// (libspnav connects to $SPNAV_SOCKET first), speaks the protocol libspnav 1.0 speaks, and sends
// the events a test asks for on a second, control socket. Killing it is how a test loses the
// daemon.
//
//   teleop_fake_spacenavd --socket PATH --control PATH [--protocol 0|1] [--name NAME]
//
// The wire protocol (libspnav's src/proto.h and spnav.c): a client first writes the 32-bit
// request REQ_TAG | REQ_CHANGE_PROTO | version and, from a protocol-1 daemon, reads the same
// word back with the version agreed (a protocol-0 daemon stays silent, and libspnav then falls
// back to protocol 0 after 300 ms). Then every message either way is eight 32-bit integers:
// events from the daemon {UEV_MOTION, x, y, z, rx, ry, rz, period}, {UEV_PRESS or UEV_RELEASE,
// button}, {UEV_DEV, op, id, type, usb vendor, usb product}; requests from the client {REQ_TAG |
// request, data[7]}, answered with the same type, data[6] the status (< 0: failure); strings go
// in 24-byte pieces with the remaining length in data[6]. REQ_SET_NAME arrives without the tag
// and is not answered.
//
// Control commands, one per line, each answered "ok ..." once done (events written to every
// client) or "error ...":
//   motion X Y Z RX RY RZ | press N | release N | device-removed | device-added
//   clients (answers "ok N": the clients past the handshake) | disconnect (drops every client)
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace {

constexpr std::int32_t kReqTag = 0x7faa0000;
constexpr std::int32_t kReqChangeProto = 0x5500;
constexpr std::int32_t kReqSetName = 0x1000;
constexpr std::int32_t kReqDevName = 0x2000;
constexpr std::int32_t kReqDevNaxes = 0x2002;
constexpr std::int32_t kReqDevNbuttons = 0x2003;
constexpr std::int32_t kStrChunk = 24;
constexpr std::int32_t kStrContinued = 0x10000;
enum : std::int32_t { kUevMotion = 0, kUevPress = 1, kUevRelease = 2, kUevDev = 3 };
constexpr std::int32_t kDevAdd = 0, kDevRemove = 1;

using Message = std::array<std::int32_t, 8>;

volatile sig_atomic_t g_stop = 0;
extern "C" void on_signal(int) { g_stop = 1; }

int listen_on(const std::string& path) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (path.size() >= sizeof addr.sun_path) {
    std::fprintf(stderr, "fake_spacenavd: socket path too long: %s\n", path.c_str());
    return -1;
  }
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  ::unlink(path.c_str());
  const int s = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (s < 0 || ::bind(s, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0 ||
      ::listen(s, 8) != 0) {
    std::fprintf(stderr, "fake_spacenavd: cannot listen on %s: %s\n", path.c_str(),
                 std::strerror(errno));
    return -1;
  }
  return s;
}

bool write_all(int fd, const void* data, std::size_t n) {
  const auto* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t k = ::send(fd, p, n, MSG_NOSIGNAL);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return false;
    p += k;
    n -= static_cast<std::size_t>(k);
  }
  return true;
}

struct Client {
  int fd = -1;
  bool greeted = false;  // past the protocol handshake
  std::string in;
};

class Daemon {
 public:
  Daemon(int protocol, std::string name) : protocol_(protocol), name_(std::move(name)) {}

  int run(int listener, int control) {
    while (g_stop == 0) {
      std::vector<pollfd> fds{{listener, POLLIN, 0}, {control, POLLIN, 0}};
      for (const Client& c : clients_) fds.push_back({c.fd, POLLIN, 0});
      for (int c : controls_) fds.push_back({c, POLLIN, 0});
      if (::poll(fds.data(), fds.size(), 200) < 0) {
        if (errno == EINTR) continue;
        std::perror("fake_spacenavd: poll");
        return 1;
      }
      // The connections polled are the first ones of each list: one accepted below is polled
      // from the next round on (reading fds past the polled ones overran it).
      const std::size_t polled_clients = clients_.size(), polled_controls = controls_.size();
      if ((fds[0].revents & POLLIN) != 0) accept_client(listener);
      if ((fds[1].revents & POLLIN) != 0) {
        const int c = ::accept4(control, nullptr, nullptr, SOCK_CLOEXEC);
        if (c >= 0) controls_.push_back(c);
      }
      std::size_t k = 2;
      std::vector<int> dead_clients, dead_controls;
      for (std::size_t i = 0; i < polled_clients; ++i) {
        Client& c = clients_[i];
        if ((fds[k++].revents & (POLLIN | POLLHUP | POLLERR)) != 0 && !read_client(c)) {
          dead_clients.push_back(c.fd);
        }
      }
      for (std::size_t i = 0; i < polled_controls; ++i) {
        const int c = controls_[i];
        if ((fds[k++].revents & (POLLIN | POLLHUP | POLLERR)) != 0 && !read_control(c)) {
          dead_controls.push_back(c);
        }
      }
      for (int fd : dead_clients) drop_client(fd);
      for (int fd : dead_controls) {
        ::close(fd);
        controls_.erase(std::find(controls_.begin(), controls_.end(), fd));
        control_in_.erase(fd);
      }
    }
    return 0;
  }

 private:
  void accept_client(int listener) {
    const int fd = ::accept4(listener, nullptr, nullptr, SOCK_CLOEXEC);
    if (fd < 0) return;
    clients_.push_back({fd, false, {}});
  }

  void drop_client(int fd) {
    ::close(fd);
    clients_.erase(std::remove_if(clients_.begin(), clients_.end(),
                                  [fd](const Client& c) { return c.fd == fd; }),
                   clients_.end());
  }

  // False once the client is gone.
  bool read_client(Client& c) {
    std::array<char, 512> buf{};
    const ssize_t n = ::recv(c.fd, buf.data(), buf.size(), 0);
    if (n <= 0) return n < 0 && errno == EINTR;
    c.in.append(buf.data(), static_cast<std::size_t>(n));
    if (!c.greeted) {
      if (c.in.size() < 4) return true;
      std::int32_t word = 0;
      std::memcpy(&word, c.in.data(), 4);
      c.in.erase(0, 4);
      c.greeted = true;
      const bool asks_protocol = (word & ~0xff) == (kReqTag | kReqChangeProto);
      if (asks_protocol && protocol_ >= 1) {
        const std::int32_t agreed = kReqTag | kReqChangeProto | std::min(word & 0xff, protocol_);
        if (!write_all(c.fd, &agreed, sizeof agreed)) return false;
      }
      std::printf("client connected (protocol %d)\n", asks_protocol ? protocol_ : 0);
      std::fflush(stdout);
    }
    // Protocol 0 clients send 4-byte sensitivity values; nothing to answer.
    if (protocol_ < 1) {
      c.in.clear();
      return true;
    }
    while (c.in.size() >= sizeof(Message)) {
      Message rr{};
      std::memcpy(rr.data(), c.in.data(), sizeof rr);
      c.in.erase(0, sizeof rr);
      if (!answer(c.fd, rr)) return false;
    }
    return true;
  }

  bool answer(int fd, Message rr) {
    if ((rr[0] & 0xffff0000) != kReqTag) return true;  // REQ_SET_NAME and the like: no answer
    const std::int32_t req = rr[0] & 0xffff;
    if (req == (kReqSetName & 0xffff)) return true;
    if (req == kReqDevName) return send_string(fd, rr[0], name_);
    std::fill(rr.begin() + 1, rr.end(), 0);
    if (req == kReqDevNbuttons) {
      rr[1] = 2;
    } else if (req == kReqDevNaxes) {
      rr[1] = 6;
    } else if (req >= 0x2000) {
      rr[7] = -1;  // a query this stand-in does not know: failed
    }
    return write_all(fd, rr.data(), sizeof rr);
  }

  static bool send_string(int fd, std::int32_t type, const std::string& s) {
    auto remaining = static_cast<std::int32_t>(s.size());
    std::size_t at = 0;
    bool first = true;
    do {
      Message rr{};
      rr[0] = type;
      const auto n = static_cast<std::size_t>(std::min(remaining, kStrChunk));
      std::memcpy(&rr[1], s.data() + at, n);
      rr[7] = remaining | (first ? 0 : kStrContinued);
      if (!write_all(fd, rr.data(), sizeof rr)) return false;
      at += n;
      remaining -= static_cast<std::int32_t>(n);
      first = false;
    } while (remaining > 0);
    return true;
  }

  void broadcast(const Message& m) {
    std::vector<int> dead;
    for (const Client& c : clients_) {
      if (c.greeted && !write_all(c.fd, m.data(), sizeof m)) dead.push_back(c.fd);
    }
    for (int fd : dead) drop_client(fd);
  }

  bool read_control(int fd) {
    std::array<char, 256> buf{};
    const ssize_t n = ::recv(fd, buf.data(), buf.size(), 0);
    if (n <= 0) return n < 0 && errno == EINTR;
    std::string& in = control_in_[fd];
    in.append(buf.data(), static_cast<std::size_t>(n));
    for (auto nl = in.find('\n'); nl != std::string::npos; nl = in.find('\n')) {
      const std::string reply = command(in.substr(0, nl)) + "\n";
      in.erase(0, nl + 1);
      if (!write_all(fd, reply.data(), reply.size())) return false;
    }
    return true;
  }

  std::string command(const std::string& line) {
    std::istringstream in(line);
    std::string verb;
    in >> verb;
    Message m{};
    if (verb == "motion") {
      m[0] = kUevMotion;
      for (int i = 1; i <= 6; ++i) in >> m[static_cast<std::size_t>(i)];
      m[7] = 16;  // ms since the previous motion event, as spacenavd reports it
      if (in.fail()) return "error motion takes six integers";
    } else if (verb == "press" || verb == "release") {
      m[0] = verb == "press" ? kUevPress : kUevRelease;
      in >> m[1];
      if (in.fail()) return "error " + verb + " takes a button number";
    } else if (verb == "device-removed" || verb == "device-added") {
      m = {kUevDev, verb == "device-added" ? kDevAdd : kDevRemove, 0, 0x207, 0x256f, 0xc652, 0, 0};
    } else if (verb == "clients") {
      const auto greeted = std::count_if(clients_.begin(), clients_.end(),
                                         [](const Client& c) { return c.greeted; });
      return "ok " + std::to_string(greeted);
    } else if (verb == "disconnect") {
      while (!clients_.empty()) drop_client(clients_.front().fd);
      return "ok";
    } else {
      return "error unknown command '" + verb + "'";
    }
    broadcast(m);
    std::printf("sent %s\n", line.c_str());
    std::fflush(stdout);
    return "ok";
  }

  int protocol_;
  std::string name_;
  std::vector<Client> clients_;
  std::vector<int> controls_;
  std::map<int, std::string> control_in_;  // per control connection, a partial line
};

}  // namespace

int main(int argc, char** argv) {
  std::string socket_path, control_path, name = "SpaceMouse Compact (fake)";
  int protocol = 1;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--socket") {
      socket_path = argv[i + 1];
    } else if (a == "--control") {
      control_path = argv[i + 1];
    } else if (a == "--protocol") {
      protocol = std::atoi(argv[i + 1]);
    } else if (a == "--name") {
      name = argv[i + 1];
    } else {
      std::fprintf(stderr, "fake_spacenavd: unknown option %s\n", a.c_str());
      return 64;
    }
  }
  if (socket_path.empty() || control_path.empty()) {
    std::fprintf(stderr,
                 "usage: teleop_fake_spacenavd --socket PATH --control PATH [--protocol 0|1] "
                 "[--name NAME]\n");
    return 64;
  }
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  const int listener = listen_on(socket_path);
  const int control = listen_on(control_path);
  if (listener < 0 || control < 0) return 1;
  std::printf("listening on %s\n", socket_path.c_str());
  std::fflush(stdout);
  const int rc = Daemon(protocol, name).run(listener, control);
  ::unlink(socket_path.c_str());
  ::unlink(control_path.c_str());
  return rc;
}
