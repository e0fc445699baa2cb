// The jump node: one `ctrl/jump` proposal per `state_estimate`, stamped with the estimate's
// stamp, active only while the jump runs; a `maneuver_status` sample at each phase change.
//
// Inputs: `state_estimate` (drives the loop), `robot_mode` (the jump starts when the mode becomes
// JUMPING), `jump_params` (the latest sample; invalid ones are refused and counted), `tof` (the
// latest sample's nearest valid distance, used while no older than jump.trigger.tof_max_age_s
// against the estimate's stamp: jump::TofInput, which the replay uses too).
// The core runs on the estimate's receive thread, as the LQR node does: an update takes well under
// a microsecond.
#include "ascento/framework/controller_node.hpp"
#include "ascento/framework/registry.hpp"
#include "ascento/jump/jump_controller.hpp"
#include "ascento/jump/tof_input.hpp"
#include "ascento/model/robot_params.hpp"
#include "ascento/topics.hpp"

namespace ascento::jump {

namespace {

class JumpNode final : public fw::ControllerNode {
 public:
  using Params = fw::RobotAndConfig<model::RobotParams, JumpConfig>;

  static Params load_params(const params::Tree& tree, const std::string& name) {
    return Params::load(tree, name, model::load_robot_params, load_jump_config);
  }

  JumpNode(fw::Context& ctx, std::string name, const Params& p)
      : ControllerNode(ctx, std::move(name), topics::kCtrlJump, kWithManeuverStatus),
        core_(p.robot, p.config),
        tof_(p.config.tof_max_age_s, p.config.tof_sensors) {
    subscribe_robot_mode();
    subscribe(topics::kJumpParams, [this](const data::JumpParams& j, const fw::SampleMeta&) {
      if (!core_.set_request(j)) count_rejected_input();
    });
    subscribe(topics::kTof, [this](const data::Tof& t, const fw::SampleMeta&) { tof_.take(t); });
    drive_by_estimates(&JumpNode::step);
  }

 private:
  JumpOutput step(const data::StateEstimate& e) {
    in_.estimate = e;
    in_.mode = mode();
    tof_.apply(e.header.stamp_ns, in_);
    return core_.update(in_);
  }

  JumpController core_;
  TofInput tof_;
  JumpInput in_;
};

}  // namespace

ASCENTO_REGISTER_NODE(
    JumpNode, "jump",
    "jump controller: ctrl/jump and maneuver_status from state_estimate and robot_mode");

}  // namespace ascento::jump
