// The keyboard fallback: keys from the terminal (keyboard.hpp has the keys). stdin goes into raw
// mode (no line buffering, no echo, no Ctrl-Z: a stopped teleop would leave the terminal raw);
// Ctrl-C still raises SIGINT, which the node runtime turns into an orderly shutdown. The saved
// mode comes back when the device ends, at exit, and on a fatal signal (SIGSEGV, SIGABRT, ...),
// whose handler restores it and re-raises. From a pipe instead of a terminal, the bytes are read
// as they come and the end of the input quits.
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>

#include "ascento/teleop/keyboard.hpp"
#include "device.hpp"

namespace ascento::teleop {
namespace {

// The terminal mode to restore, for the exit and signal paths (which have nothing else).
struct SavedTerminal {
  termios mode{};
  volatile std::sig_atomic_t raw = 0;
};
SavedTerminal g_terminal;

void restore_terminal() noexcept {
  if (g_terminal.raw != 0) {
    ::tcsetattr(STDIN_FILENO, TCSANOW, &g_terminal.mode);  // async-signal-safe
    g_terminal.raw = 0;
  }
}

constexpr std::array<int, 6> kFatalSignals{SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGQUIT};

extern "C" void restore_and_reraise(int sig) {
  restore_terminal();
  // SA_RESETHAND put the default action back: the signal now does what it would have done.
  ::raise(sig);
}

class RawTerminal {
 public:
  RawTerminal() {
    if (::tcgetattr(STDIN_FILENO, &g_terminal.mode) != 0) {
      throw std::runtime_error(std::string("keyboard: cannot read the terminal's mode (") +
                               std::strerror(errno) + ")");
    }
    termios raw = g_terminal.mode;
    raw.c_lflag &= ~static_cast<tcflag_t>(ICANON | ECHO | IEXTEN);
    raw.c_cc[VMIN] = 0;
    raw.c_cc[VTIME] = 0;
    raw.c_cc[VSUSP] = _POSIX_VDISABLE;
    struct sigaction sa {};
    sa.sa_handler = restore_and_reraise;
    sa.sa_flags = SA_RESETHAND;
    sigemptyset(&sa.sa_mask);
    for (std::size_t i = 0; i < kFatalSignals.size(); ++i) {
      ::sigaction(kFatalSignals[i], &sa, &previous_[i]);
    }
    static const bool at_exit_registered = std::atexit(restore_terminal) == 0;
    (void)at_exit_registered;
    g_terminal.raw = 1;
    if (::tcsetattr(STDIN_FILENO, TCSANOW, &raw) != 0) {
      g_terminal.raw = 0;
      restore_handlers();
      throw std::runtime_error(std::string("keyboard: cannot put the terminal into raw mode (") +
                               std::strerror(errno) + ")");
    }
  }
  ~RawTerminal() {
    restore_terminal();
    restore_handlers();
  }
  RawTerminal(const RawTerminal&) = delete;
  RawTerminal& operator=(const RawTerminal&) = delete;

 private:
  void restore_handlers() {
    for (std::size_t i = 0; i < kFatalSignals.size(); ++i) {
      ::sigaction(kFatalSignals[i], &previous_[i], nullptr);
    }
  }
  std::array<struct sigaction, kFatalSignals.size()> previous_{};
};

class KeyboardDevice final : public InputDevice {
 public:
  explicit KeyboardDevice(const TeleopConfig& config)
      : keys_(config), arm_takes_over_(config.keyboard.take_over_on_arm) {
    if (::isatty(STDIN_FILENO) != 0) {
      terminal_.emplace();
    } else {
      say("keyboard: stdin is not a terminal; reading keys from it as they come");
    }
    say("keys: e arm, space stop sending, w/s v +/-%.2f m/s, a/d omega +/-%.2f rad/s, x zero, "
        "r/f height, j jump, u stand up, n sit down, b stop (enable false), t take over, "
        "g release, q quit",
        config.keyboard.v_step_m_s, config.keyboard.omega_step_rad_s);
  }

  void poll(double, InputState& in) override {
    read_keys();
    const InputState& k = keys_.state();
    in.connected = k.connected;
    in.deadman = k.deadman;
    in.v_axis = k.v_axis;
    in.omega_axis = k.omega_axis;
    for (std::size_t i = 0; i < kActionCount; ++i) {
      for (int n = 0; n < k.presses[i]; ++n) in.press(static_cast<Action>(i));
    }
    keys_.state().clear_presses();
  }

  bool quit_requested() const override { return keys_.quit_requested(); }

  std::string description() const override {
    return terminal_ ? "keyboard (this terminal)" : "keyboard (stdin)";
  }
  std::string take_over_hint() const override { return "press t"; }
  std::string control_note() const override {
    return arm_takes_over_ ? "e arms and takes over control" : "t takes over control";
  }

 private:
  void read_keys() {
    if (keys_.quit_requested()) return;
    const double v0 = keys_.v_m_s(), w0 = keys_.omega_rad_s();
    for (int rounds = 0; rounds < 16; ++rounds) {
      pollfd p{STDIN_FILENO, POLLIN, 0};
      const int r = ::poll(&p, 1, 0);
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) break;
      if ((p.revents & POLLIN) == 0) {
        // A hang-up or an error without data: the input is gone.
        end("the terminal is gone");
        return;
      }
      std::array<unsigned char, 64> buf{};
      const ssize_t n = ::read(STDIN_FILENO, buf.data(), buf.size());
      if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
      if (n <= 0) {
        end(n == 0 ? "end of input" : std::strerror(errno));
        return;
      }
      for (ssize_t i = 0; i < n; ++i) keys_.on_byte(buf[static_cast<std::size_t>(i)]);
    }
    if (keys_.v_m_s() != v0 || keys_.omega_rad_s() != w0) {
      say("keys: v %+.2f m/s, omega %+.2f rad/s", keys_.v_m_s(), keys_.omega_rad_s());
    }
  }

  void end(const char* why) {
    keys_.on_end_of_input();
    say("keyboard: %s: quitting", why);
  }

  KeyboardInput keys_;
  bool arm_takes_over_;
  std::optional<RawTerminal> terminal_;
};

}  // namespace

std::unique_ptr<InputDevice> make_keyboard(const TeleopConfig& config) {
  return std::make_unique<KeyboardDevice>(config);
}

}  // namespace ascento::teleop
