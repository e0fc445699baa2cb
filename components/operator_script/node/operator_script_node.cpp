// A scripted operator: publishes `operator_command` at a fixed rate on sim (or replayed) time
// (on every step of a lockstep clock), following a timeline of set-points and requests from its
// parameters. The main job, scenario runs and tests drive the stack through it, exactly as a remote
// operator's client would.
//
// Parameters: `operator_script:` as ascento/operator_script/script.hpp describes (rate_hz,
// initial_h_m, end_s, timeline of set-points, requests and waits for a robot mode).
#include "ascento/framework/registry.hpp"
#include "ascento/operator_script/player.hpp"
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
      : Node(ctx, std::move(name)),
        player_(p),
        pub_(create_publisher(topics::kOperatorCommand)),
        goal_pub_(create_publisher(topics::kGoal)) {
    subscribe(topics::kRobotMode,
              [this](const data::RobotMode& m, const fw::SampleMeta&) { player_.on_mode(m); });
    subscribe(
        topics::kClock,
        [this](const data::Clock& c, const fw::SampleMeta&) {
          // In lockstep a command on every step: a supervisor with fusion.wait_for_operator
          // waits for it, so it acts in the step it was sent for, whatever the load.
          const bool every_step = c.mode == data::ClockMode::kLockstep;
          const data::OperatorCommand* due = player_.on_time(c.header.stamp_ns, every_step);
          if (const data::Goal* g = player_.due_goal()) {
            goal_ = *g;
            goal_pub_.publish(goal_);
          }
          if (due) {
            cmd_ = *due;
            pub_.publish(cmd_);
          }
        },
        fw::SubscribeOptions::loop_driver());
  }

 private:
  ScriptPlayer player_;
  fw::Publisher<data::OperatorCommand>& pub_;
  fw::Publisher<data::Goal>& goal_pub_;
  data::Goal goal_;
  data::OperatorCommand cmd_;  // the player's, with the publisher's seq and source id
};

}  // namespace

ASCENTO_REGISTER_NODE(OperatorScriptNode, "operator_script",
                      "scripted operator: operator_command from a timeline on sim time");

}  // namespace ascento::operator_script
