// `ascento teleop`: the teleop node behind a short command line. The device options become the
// node's parameters (-p teleop.device=..., teleop.virtual_gamepad=...); the framework's own
// options (--config, -p, --sim-time, --domain, ...) pass through.
#include <csignal>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "ascento/framework/cli.hpp"
#include "ascento/framework/runtime.hpp"

namespace {

const char* kSummary =
    "drive the robot from a game controller, a SpaceMouse or the keyboard (with a dead-man)";

void help() {
  std::cout << R"(usage: ascento teleop [--gamepad | --spacemouse | --keyboard] [options]
)" << kSummary
            << R"(.
Publishes operator_command only while the dead-man is held; releasing it, unplugging the
device or losing spacenavd stops the commands at once (the supervisor then ramps the robot to
rest while it keeps balancing). Mappings, rules and parameters: components/teleop/README.md.

  --gamepad                 an SDL game controller (default): left stick v, right stick omega,
                            hold leftshoulder; start takes over, back releases, a jump, y stand
                            up, x sit down, b stop, d-pad up/down height
  --spacemouse              a 3Dconnexion SpaceMouse through spacenavd: push forward/back v,
                            twist omega, hold button 0 (takes over), button 1 releases
  --keyboard                this terminal: e arm, space stop sending, w/s a/d step v and omega,
                            q quit (the others in the README)
  --virtual-gamepad FILE    test mode: an SDL virtual game controller driven by FILE's timeline
  --config FILE             parameter file, e.g. config/teleop.yaml (and config/robot.yaml to
                            bound the height by the robot's)
  -p teleop.KEY=VALUE       one parameter (teleop.v_max_m_s=1.0, teleop.rate_hz=50, ...)
  --sim-time                stamp commands with the simulator's clock (against the sim)
  --domain N                DDS domain (default $ASCENTO_DOMAIN_ID or 0)
Other framework options (--qos, --participant-profile, --name, --describe) pass through.
Exit status: 0 done (q, a signal), 1 device error (no controller, no spacenavd), 2 configuration
error, 64 usage.
)";
}

}  // namespace

int main(int argc, char** argv) {
  return ascento::cli::guarded_main("ascento teleop", [&] {
    // libspnav writes to spacenavd's socket without MSG_NOSIGNAL: a daemon that died would
    // otherwise end this process with SIGPIPE instead of the "lost spacenavd" path.
    std::signal(SIGPIPE, SIG_IGN);
    std::vector<std::string> args = {"ascento-teleop"};
    std::string device;
    auto choose = [&](const std::string& d) {
      if (!device.empty() && device != d) {
        throw std::invalid_argument("one device only (--" + device + " and --" + d + ")");
      }
      device = d;
    };
    ascento::cli::Parser cli("ascento teleop", kSummary, help);
    cli.flag({"--gamepad"}, [&] { choose("gamepad"); })
        .flag({"--spacemouse"}, [&] { choose("spacemouse"); })
        .flag({"--keyboard"}, [&] { choose("keyboard"); })
        .value({"--virtual-gamepad"}, "FILE",
               [&](const std::string& f) {
                 choose("gamepad");
                 args.emplace_back("-p");
                 args.push_back("teleop.virtual_gamepad=" + f);
               })
        .pass_through([&](const std::string& a) { args.push_back(a); },
                      ascento::fw::options_with_value());
    if (const int rc = cli.parse(argc, argv); rc >= 0) return rc;
    if (!device.empty()) {
      args.emplace_back("-p");
      args.push_back("teleop.device=" + device);
    }
    auto cargs = ascento::cli::c_argv(args);
    return ascento::fw::run_main(static_cast<int>(cargs.size() - 1), cargs.data(), "teleop");
  });
}
