// The recovery node: one `ctrl/recovery` proposal per `state_estimate`, stamped with the
// estimate's stamp, active only while a stand-up or sit-down runs; a `maneuver_status` sample at
// each phase change. Inputs: `state_estimate` (drives the loop; its resting position chooses the
// stand-up), `robot_mode` (a maneuver starts when the mode becomes STANDING_UP or SITTING_DOWN).
// The core runs on the estimate's receive thread, as in the LQR node.
#include "ascento/framework/controller_node.hpp"
#include "ascento/framework/registry.hpp"
#include "ascento/model/robot_params.hpp"
#include "ascento/recovery/recovery_controller.hpp"
#include "ascento/topics.hpp"

namespace ascento::recovery {

namespace {

class RecoveryNode final : public fw::ControllerNode {
 public:
  using Params = fw::RobotAndConfig<model::RobotParams, RecoveryConfig>;

  static Params load_params(const params::Tree& tree, const std::string& name) {
    return Params::load(tree, name, model::load_robot_params, load_recovery_config);
  }

  RecoveryNode(fw::Context& ctx, std::string name, const Params& p)
      : ControllerNode(ctx, std::move(name), topics::kCtrlRecovery, kWithManeuverStatus),
        core_(p.robot, p.config) {
    subscribe_robot_mode();
    drive_by_estimates(&RecoveryNode::step);
  }

 private:
  RecoveryOutput step(const data::StateEstimate& e) {
    in_.estimate = e;
    in_.mode = mode();
    return core_.update(in_);
  }

  RecoveryController core_;
  RecoveryInput in_;
};

}  // namespace

ASCENTO_REGISTER_NODE(
    RecoveryNode, "recovery",
    "fall recovery: ctrl/recovery and maneuver_status from state_estimate and robot_mode");

}  // namespace ascento::recovery
