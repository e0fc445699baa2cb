// Shared by the teleop process tests: the fake spacenavd as a child process with its control
// socket, the operator_command samples a test hears, and files in a test's folder. Header-only.
#pragma once

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "ascento/framework/node.hpp"
#include "ascento/testing/process.hpp"
#include "ascento/topics.hpp"

namespace ascento::teleop::testing {

using ascento::testing::ChildProcess;
using ascento::testing::wait_until;

// $ASCENTO_BUILD_DIR/test_bin/<name>: the test programs.
inline std::string test_bin(const std::string& name) {
  const char* b = std::getenv("ASCENTO_BUILD_DIR");
  if (b == nullptr) throw std::runtime_error("ASCENTO_BUILD_DIR is not set (run through ctest)");
  return std::string(b) + "/test_bin/" + name;
}

inline std::string write_file(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

inline bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// test/fake_spacenavd.cpp in a child process, listening in `dir`.
class FakeSpacenavd {
 public:
  explicit FakeSpacenavd(const std::string& dir)
      : socket_(dir + "/spnav.sock"),
        control_path_(dir + "/control.sock"),
        process_(ChildProcess::spawn(
            {test_bin("teleop_fake_spacenavd"), "--socket", socket_, "--control", control_path_})) {
    if (!wait_until([&] { return contains(process_.stdout_text(), "listening"); }, 20)) {
      throw std::runtime_error("the fake spacenavd did not start: " + process_.stderr_text());
    }
  }
  ~FakeSpacenavd() {
    if (control_ >= 0) ::close(control_);
  }
  FakeSpacenavd(const FakeSpacenavd&) = delete;
  FakeSpacenavd& operator=(const FakeSpacenavd&) = delete;

  const std::string& socket_path() const { return socket_; }

  // Sends one control command and returns its answer ("ok ..."), once the daemon has written
  // the event to every client.
  std::string send(const std::string& line) {
    if (control_ < 0) connect_control();
    const std::string out = line + "\n";
    if (::send(control_, out.data(), out.size(), MSG_NOSIGNAL) !=
        static_cast<ssize_t>(out.size())) {
      throw std::runtime_error("fake spacenavd: control write failed");
    }
    std::string reply;
    char c = 0;
    while (::recv(control_, &c, 1, 0) == 1 && c != '\n') reply += c;
    return reply;
  }
  // Clients past the handshake.
  int clients() {
    const std::string r = send("clients");
    return r.rfind("ok ", 0) == 0 ? std::atoi(r.c_str() + 3) : -1;
  }
  // SIGKILL, and wait until it is gone (its sockets closed by the kernel).
  void kill() {
    process_.send_signal(SIGKILL);
    ASSERT_TRUE(process_.wait_for_exit(10).has_value());
  }
  std::string output() const { return process_.stdout_text() + process_.stderr_text(); }

 private:
  void connect_control() {
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, control_path_.c_str(), sizeof addr.sun_path - 1);
    control_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (control_ < 0 ||
        ::connect(control_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
      throw std::runtime_error("fake spacenavd: cannot connect to its control socket: " +
                               std::string(std::strerror(errno)));
    }
  }

  std::string socket_, control_path_;
  ChildProcess process_;
  int control_ = -1;
};

// Every operator_command sample heard, in arrival order.
class CommandLog {
 public:
  void add(const data::OperatorCommand& c) {
    std::lock_guard<std::mutex> l(mu_);
    commands_.push_back(c);
  }
  std::vector<data::OperatorCommand> all() const {
    std::lock_guard<std::mutex> l(mu_);
    return commands_;
  }
  std::size_t size() const {
    std::lock_guard<std::mutex> l(mu_);
    return commands_.size();
  }

 private:
  mutable std::mutex mu_;
  std::vector<data::OperatorCommand> commands_;
};

// The commands stamped in [from_s, to_s).
inline std::vector<data::OperatorCommand> stamped_in(const std::vector<data::OperatorCommand>& all,
                                                     double from_s, double to_s) {
  std::vector<data::OperatorCommand> out;
  for (const auto& c : all) {
    if (c.header.stamp_ns >= static_cast<std::int64_t>(from_s * 1e9) &&
        c.header.stamp_ns < static_cast<std::int64_t>(to_s * 1e9)) {
      out.push_back(c);
    }
  }
  return out;
}

// One armed stretch as sent: the first command takes over, the others keep; v and omega follow
// the ramp from 0 at the first command's stamp towards the targets at 1.5 m/s^2 and 3 rad/s^2
// (the defaults).
inline void expect_stretch(const std::vector<data::OperatorCommand>& s, double v_target,
                           double omega_target, double tolerance = 1e-6) {
  ASSERT_FALSE(s.empty());
  EXPECT_EQ(s.front().control, data::Control::kTakeOver);
  const double t0 = s.front().header.stamp_ns * 1e-9;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto& c = s[i];
    if (i > 0) {
      EXPECT_EQ(c.control, data::Control::kKeep) << i;
    }
    EXPECT_TRUE(c.enable);
    const double dt = c.header.stamp_ns * 1e-9 - t0;
    const double v = v_target >= 0 ? std::min(v_target, 1.5 * dt) : std::max(v_target, -1.5 * dt);
    const double w =
        omega_target >= 0 ? std::min(omega_target, 3.0 * dt) : std::max(omega_target, -3.0 * dt);
    EXPECT_NEAR(c.v_m_s, v, tolerance) << "at " << c.header.stamp_ns * 1e-9 << " s";
    EXPECT_NEAR(c.omega_rad_s, w, tolerance) << "at " << c.header.stamp_ns * 1e-9 << " s";
  }
}

}  // namespace ascento::teleop::testing
