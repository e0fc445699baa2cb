// A scripted operator: publishes `operator_command` at a fixed rate on sim (or replayed) time,
// following a timeline of set-points and requests from its parameters. The main job, scenario
// runs and tests drive the stack through it, exactly as a remote operator's client would.
//
// Parameters: `operator_script:` as ascento/operator_script/script.hpp describes (rate_hz,
// initial_h_m, end_s, timeline of set-points, requests and waits for a robot mode).
#include <map>

#include "ascento/framework/registry.hpp"
#include "ascento/operator_script/script.hpp"
#include "ascento/topics.hpp"

namespace ascento::operator_script {
namespace {

class OperatorScriptNode final : public fw::Node {
 public:
  using Params = Script;

  static Params load_params(const params::Tree& tree, const std::string& name) {
    return load_script(tree.section(name));
  }

  OperatorScriptNode(fw::Context& ctx, std::string name, const Params& p)
      : Node(ctx, std::move(name)), p_(p), pub_(create_publisher(topics::kOperatorCommand)) {
    cmd_.h_m = p_.initial_h_m;
    subscribe(topics::kRobotMode, [this](const data::RobotMode& m, const fw::SampleMeta&) {
      if (have_mode_ && m.mode != mode_) entered_ns_[m.mode] = m.header.stamp_ns;
      mode_ = m.mode;
      have_mode_ = true;
    });
    subscribe(
        topics::kClock,
        [this](const data::Clock& c, const fw::SampleMeta&) { on_time(c.header.stamp_ns); },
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
      if (e.on_mode && !(entered_ns_.count(*e.on_mode) && entered_ns_.at(*e.on_mode) >= t_e)) break;
      ++next_;
      if (e.enable) cmd_.enable = *e.enable;
      if (e.v) cmd_.v_m_s = *e.v;
      if (e.omega) cmd_.omega_rad_s = *e.omega;
      if (e.h) cmd_.h_m = *e.h;
      if (e.beta) cmd_.beta_rad = *e.beta;
      if (e.request != data::Request::kNone) {
        cmd_.request = e.request;
        cmd_.request_id = cmd_.request_id + 1;
        new_request = true;
      }
    }
    const auto period = static_cast<std::int64_t>(1e9 / p_.rate_hz);
    if (!new_request && last_sent_ns_ >= 0 && t_ns - last_sent_ns_ < period) return;
    cmd_.header.stamp_ns = t_ns;
    pub_.publish(cmd_);
    last_sent_ns_ = t_ns;
  }

  Params p_;
  fw::Publisher<data::OperatorCommand>& pub_;
  data::OperatorCommand cmd_;
  std::size_t next_ = 0;
  bool have_mode_ = false;
  data::Mode mode_ = data::Mode::kStartup;
  std::map<data::Mode, std::int64_t> entered_ns_;  // stamp of the latest change into each mode
  std::int64_t last_sent_ns_ = -1;
};

}  // namespace

ASCENTO_REGISTER_NODE(OperatorScriptNode, "operator_script",
                      "scripted operator: operator_command from a timeline on sim time");

}  // namespace ascento::operator_script
