// `ascento teleop`'s node: reads the input device every period of wall time (rate_hz), feeds the
// core with the node clock's time (sim time with --sim-time, which the supervisor's staleness
// and a recording's stamps are on) and publishes what the core returns on operator_command.
//
// Parameters: `teleop:` (teleop_config.hpp, config/teleop.yaml); `robot:` if given bounds the
// height limits. The device is opened when the node activates, so `--describe` needs none.
#include <array>
#include <chrono>
#include <cstdarg>
#include <cstdio>
#include <exception>
#include <memory>
#include <optional>
#include <random>
#include <string>

#include "ascento/framework/registry.hpp"
#include "ascento/teleop/pad_timeline.hpp"
#include "ascento/teleop/teleop.hpp"
#include "ascento/teleop/teleop_config.hpp"
#include "ascento/topics.hpp"
#include "device.hpp"

namespace ascento::teleop {

void say(const char* format, ...) {
  std::array<char, 512> line{};
  va_list args;
  va_start(args, format);
  std::vsnprintf(line.data(), line.size(), format, args);
  va_end(args);
  std::fprintf(stderr, "[teleop] %s\n", line.data());
}

namespace {

const char* request_name(data::Request r) {
  switch (r) {
    case data::Request::kJump:
      return "jump";
    case data::Request::kStandUp:
      return "stand up";
    case data::Request::kSitDown:
      return "sit down";
    case data::Request::kNone:
      break;
  }
  return "none";
}

// Request ids start at a random base: the supervisor acts on an id that differs from the last
// one it saw from anyone, so a restarted client counting from 0 again could repeat one.
std::uint32_t random_request_id_base() {
  std::random_device rd;
  return rd() & 0x7fffffffu;
}

class TeleopNode final : public fw::Node {
 public:
  struct Params {
    TeleopConfig config;
    std::optional<PadTimeline> virtual_gamepad;
  };

  static Params load_params(const params::Tree& tree, const std::string& name) {
    Params p;
    p.config = load_teleop_config(tree, name);
    if (!p.config.virtual_gamepad.empty()) {
      p.virtual_gamepad = load_pad_timeline(p.config.virtual_gamepad);
    }
    return p;
  }

  TeleopNode(fw::Context& ctx, std::string name, const Params& p)
      : Node(ctx, std::move(name)),
        p_(p),
        core_(p.config, random_request_id_base()),
        pub_(create_publisher(topics::kOperatorCommand)) {}

 protected:
  void on_activate() override {
    switch (p_.config.device) {
      case Device::kGamepad:
        device_ = make_gamepad(p_.config, p_.virtual_gamepad);
        break;
      case Device::kSpaceMouse:
        device_ = make_spacemouse(p_.config);
        break;
      case Device::kKeyboard:
        device_ = make_keyboard(p_.config);
        break;
    }
    say("%s; %s; operator_command at %.0f Hz while the dead-man is held (v up to %.2f m/s, "
        "omega up to %.2f rad/s)",
        device_->description().c_str(), device_->control_note().c_str(), p_.config.rate_hz,
        p_.config.v_max_m_s, p_.config.omega_max_rad_s);
    const auto period =
        std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / p_.config.rate_hz));
    start_wall_timer("teleop", period, [this] { tick(); });
  }

  void on_shutdown() override {
    // Hand control back at once if it is held: the supervisor then ramps the robot to rest
    // without waiting for its staleness time.
    if (const data::OperatorCommand* c = core_.shutdown(clock().now_ns())) {
      publish(*c);
      say("shutting down: control released");
    }
    device_.reset();  // the terminal back in its mode, SDL and spacenavd closed
  }

 private:
  void tick() {
    if (done_ || !device_) return;
    if (const fw::SimClock* sim = context().sim_clock(); sim != nullptr && !sim->started()) {
      if (!said_waiting_) say("waiting for the clock topic (--sim-time)");
      said_waiting_ = true;
      return;
    }
    // The time before the device is read: a command is stamped no later than its input.
    const std::int64_t now = clock().now_ns();
    if (t0_ns_ < 0) t0_ns_ = now;
    const double t_s = clock().is_sim_time() ? now * 1e-9 : (now - t0_ns_) * 1e-9;
    try {
      device_->poll(t_s, input_);
    } catch (const std::exception& e) {
      // Nothing the device reports may stop the node; an unreadable device is a lost one.
      input_.connected = false;
      input_.deadman = false;
      if (!said_device_error_) say("device error: %s: stopped sending", e.what());
      said_device_error_ = true;
    }
    if (device_->quit_requested()) {
      done_ = true;
      if (const data::OperatorCommand* c = core_.shutdown(now)) publish(*c);
      say("quitting");
      context().request_shutdown(0);
      return;
    }
    const TeleopStatus before = core_.status();
    const data::OperatorCommand* cmd = core_.update(input_, now);
    input_.clear_presses();
    report(before, core_.status(), cmd);
    if (cmd != nullptr) publish(*cmd);
  }

  void publish(const data::OperatorCommand& c) {
    cmd_ = c;
    if (!pub_.publish(cmd_) && !said_write_failed_) {
      say("DDS refused an operator_command sample (reported once)");
      said_write_failed_ = true;
    }
  }

  // One line per change of the core's state, never one per period.
  void report(const TeleopStatus& was, const TeleopStatus& is, const data::OperatorCommand* cmd) {
    if (!was.armed && is.armed) {
      if (is.claimed) {
        say("dead-man held: sending, taking over control");
      } else {
        say("dead-man held: %s to take over control and send", device_->take_over_hint().c_str());
      }
    } else if (was.armed && !is.armed) {
      if (input_.connected) say("dead-man released: stopped sending");
    } else if (!was.claimed && is.claimed) {
      say("taking over control");
    }
    if (was.claimed && !is.claimed && is.armed) {
      say("control released: nothing is sent; %s to take over again",
          device_->take_over_hint().c_str());
    }
    if (!was.held_too_early && is.held_too_early) {
      say("the dead-man is held but was not pressed since the device came: release it and press "
          "it again to drive");
    }
    if (!was.stopped && is.stopped) say("stop: v, omega 0 and enable false (take over enables)");
    if (was.stopped && !is.stopped) say("enabled again");
    if (cmd != nullptr && is.request_id != was.request_id) {
      say("request %s (id %u)", request_name(cmd->request), is.request_id);
    }
    if (is.h_m != was.h_m) say("height reference %.3f m", is.h_m);
  }

  Params p_;
  Teleop core_;
  fw::Publisher<data::OperatorCommand>& pub_;
  std::unique_ptr<InputDevice> device_;
  InputState input_;
  data::OperatorCommand cmd_;  // the core's, with the publisher's seq and source id
  std::int64_t t0_ns_ = -1;
  bool done_ = false;
  bool said_waiting_ = false;
  bool said_write_failed_ = false;
  bool said_device_error_ = false;
};

}  // namespace

ASCENTO_REGISTER_NODE(TeleopNode, "teleop",
                      "game controller, SpaceMouse or keyboard to operator_command (dead-man)");

}  // namespace ascento::teleop
