// The recovery node: one `ctrl/recovery` proposal per `state_estimate`, stamped with the
// estimate's stamp, active only while a stand-up or sit-down runs; a `maneuver_status` sample at
// each phase change. Inputs: `state_estimate` (drives the loop; its resting position chooses the
// stand-up), `robot_mode` (a maneuver starts when the mode becomes STANDING_UP or SITTING_DOWN).
// The core runs on the estimate's receive thread, as in the LQR node.
#include "ascento/framework/registry.hpp"
#include "ascento/model/robot_params.hpp"
#include "ascento/recovery/recovery_controller.hpp"
#include "ascento/topics.hpp"

namespace ascento::recovery {

namespace {

class RecoveryNode final : public fw::Node {
 public:
  struct Params {
    model::RobotParams robot;
    RecoveryConfig config;
  };

  static Params load_params(const params::Tree& tree, const std::string& name) {
    Params p;
    p.robot = model::load_robot_params(tree.section("robot"));
    p.config = load_recovery_config(tree.section(name == "recovery" ? "recovery" : name), p.robot);
    return p;
  }

  RecoveryNode(fw::Context& ctx, std::string name, const Params& p)
      : Node(ctx, std::move(name)),
        core_(p.robot, p.config),
        out_(create_publisher(topics::kCtrlRecovery)),
        status_out_(create_publisher(topics::kManeuverStatus)) {
    subscribe(topics::kRobotMode,
              [this](const data::RobotMode& m, const fw::SampleMeta&) { mode_ = m.mode; });
    subscribe(
        topics::kStateEstimate,
        [this](const data::StateEstimate& e, const fw::SampleMeta&) { step(e); },
        fw::SubscribeOptions::loop_driver());
  }

 private:
  void step(const data::StateEstimate& e) {
    in_.estimate = e;
    in_.mode = mode_;
    RecoveryOutput o = core_.update(in_);
    out_.publish(o.proposal);
    if (o.has_status) status_out_.publish(o.status);
  }

  RecoveryController core_;
  fw::Publisher<data::ControlProposal>& out_;
  fw::Publisher<data::ManeuverStatus>& status_out_;
  data::Mode mode_ = data::Mode::kStartup;
  RecoveryInput in_;
};

}  // namespace

ASCENTO_REGISTER_NODE(
    RecoveryNode, "recovery",
    "fall recovery: ctrl/recovery and maneuver_status from state_estimate and robot_mode");

}  // namespace ascento::recovery
