// A scripted operator: publishes `operator_command` at a fixed rate on sim (or replayed) time,
// following a timeline of set-points and requests from its parameters. The main job, scenario
// runs and tests drive the stack through it, exactly as a remote operator's client would.
//
//   operator_script:
//     rate_hz: 50
//     timeline:                       # sorted by t; each entry changes what is sent from t on
//       - {t: 0.0, enable: true}
//       - {t: 1.0, v: 0.5}
//       - {t: 4.0, v: 0.0, omega: 0.8}
//       - {t: 6.0, request: jump}     # stand_up, sit_down, jump: sent once, with a new id
//       - {t: 6.5, on_mode: balancing, v: 0.0}  # from t on, once robot_mode changes into it
//     end_s: 0                        # after this sim time, stop publishing (0: never)
#include <cmath>
#include <map>

#include "ascento/framework/registry.hpp"
#include "ascento/msg/control.h"
#include "ascento/msg/operator.h"
#include "ascento/msg/system.h"

namespace ascento::operator_script {
namespace {

struct Entry {
  double t_s = 0;
  std::optional<bool> enable;
  std::optional<double> v, omega, h, beta;
  std::uint8_t request = msg::REQUEST_NONE;
  int on_mode = -1;  // >= 0: waits for robot_mode to change into this MODE_* at or after t
};

// control.idl MODE_*, by the names the scenario files use.
const std::map<std::string, std::uint8_t>& mode_names() {
  static const std::map<std::string, std::uint8_t> m = {
      {"startup", msg::MODE_STARTUP},         {"resting", msg::MODE_RESTING},
      {"standing_up", msg::MODE_STANDING_UP}, {"balancing", msg::MODE_BALANCING},
      {"jumping", msg::MODE_JUMPING},         {"sitting_down", msg::MODE_SITTING_DOWN},
      {"safe_stop", msg::MODE_SAFE_STOP},     {"fault", msg::MODE_FAULT}};
  return m;
}

class OperatorScriptNode final : public fw::Node {
 public:
  struct Params {
    double rate_hz = 50;
    double end_s = 0;
    double initial_h_m = 0.45;
    std::vector<Entry> timeline;
  };

  static Params load_params(const params::Tree& tree, const std::string& name) {
    Params p;
    const auto n = tree.section(name);
    p.rate_hz = n.get<double>("rate_hz", p.rate_hz, params::in_range(1, 1000));
    p.end_s = n.get<double>("end_s", 0, params::non_negative());
    p.initial_h_m = n.get<double>("initial_h_m", p.initial_h_m, params::positive());
    static const std::map<std::string, std::uint8_t> requests = {
        {"none", msg::REQUEST_NONE}, {"jump", msg::REQUEST_JUMP},
        {"stand_up", msg::REQUEST_STAND_UP}, {"sit_down", msg::REQUEST_SIT_DOWN}};
    double last = -1;
    for (const auto& e : n.require_children("timeline")) {
      Entry x;
      x.t_s = e.require<double>("t", params::non_negative());
      if (x.t_s < last) e.fail("t", "the timeline must be sorted by t");
      last = x.t_s;
      if (e.has("enable")) x.enable = e.require<bool>("enable");
      if (e.has("v")) x.v = e.require<double>("v", params::in_range(-5, 5));
      if (e.has("omega")) x.omega = e.require<double>("omega", params::in_range(-5, 5));
      if (e.has("h")) x.h = e.require<double>("h", params::in_range(0.1, 1.0));
      if (e.has("beta")) x.beta = e.require<double>("beta", params::in_range(-1, 1));
      const auto r = e.get<std::string>("request", "none");
      if (!requests.count(r)) e.fail("request", "must be none, jump, stand_up or sit_down (got '" + r + "')");
      x.request = requests.at(r);
      if (e.has("on_mode")) {
        const auto m = e.require<std::string>("on_mode");
        if (!mode_names().count(m)) {
          e.fail("on_mode", "must be a robot mode (startup, resting, standing_up, balancing, "
                            "jumping, sitting_down, safe_stop, fault), got '" + m + "'");
        }
        x.on_mode = mode_names().at(m);
      }
      e.reject_unknown_keys();
      p.timeline.push_back(x);
    }
    n.reject_unknown_keys();
    return p;
  }

  OperatorScriptNode(fw::Context& ctx, std::string name, const Params& p)
      : Node(ctx, std::move(name)), p_(p), pub_(create_publisher<msg::OperatorCommand>("operator_command")) {
    cmd_.h_m(p_.initial_h_m);
    subscribe<msg::RobotMode>("robot_mode", [this](const msg::RobotMode& m, const fw::SampleMeta&) {
      if (have_mode_ && m.mode() != mode_) entered_ns_[m.mode()] = m.header().stamp_ns();
      mode_ = m.mode();
      have_mode_ = true;
    });
    subscribe<msg::Clock>("clock", [this](const msg::Clock& c, const fw::SampleMeta&) { on_time(c.header().stamp_ns()); },
                          fw::SubscribeOptions::loop_driver());
  }

 private:
  void on_time(std::int64_t t_ns) {
    if (p_.end_s > 0 && t_ns > static_cast<std::int64_t>(p_.end_s * 1e9)) return;
    bool new_request = false;
    while (next_ < p_.timeline.size()) {
      const Entry& e = p_.timeline[next_];
      const auto t_e = static_cast<std::int64_t>(e.t_s * 1e9);
      if (t_ns < t_e) break;
      if (e.on_mode >= 0 && !(entered_ns_.count(e.on_mode) && entered_ns_.at(e.on_mode) >= t_e)) break;
      ++next_;
      if (e.enable) cmd_.enable(*e.enable);
      if (e.v) cmd_.v_m_s(*e.v);
      if (e.omega) cmd_.omega_rad_s(*e.omega);
      if (e.h) cmd_.h_m(*e.h);
      if (e.beta) cmd_.beta_rad(*e.beta);
      if (e.request != msg::REQUEST_NONE) {
        cmd_.request(e.request);
        cmd_.request_id(cmd_.request_id() + 1);
        new_request = true;
      }
    }
    const auto period = static_cast<std::int64_t>(1e9 / p_.rate_hz);
    if (!new_request && last_sent_ns_ >= 0 && t_ns - last_sent_ns_ < period) return;
    cmd_.header().stamp_ns(t_ns);
    pub_.publish(cmd_);
    last_sent_ns_ = t_ns;
  }

  Params p_;
  fw::Publisher<msg::OperatorCommand>& pub_;
  msg::OperatorCommand cmd_;
  std::size_t next_ = 0;
  bool have_mode_ = false;
  std::uint8_t mode_ = 0;
  std::map<int, std::int64_t> entered_ns_;  // MODE_* -> stamp of the latest change into it
  std::int64_t last_sent_ns_ = -1;
};

}  // namespace

ASCENTO_REGISTER_NODE(OperatorScriptNode, "operator_script", "scripted operator: operator_command from a timeline on sim time");

}  // namespace ascento::operator_script
