// The LQR node: one `ctrl/lqr` proposal per `state_estimate`, stamped with the estimate's stamp.
//
// Inputs: `state_estimate` (drives the loop), `setpoint` (the supervisor's gated references, the
// latest one received: in lockstep that is step k-1's, published before step k's sensors exist),
// `robot_mode` (while the robot is not balancing or jumping, the height controller follows the
// measured height, so taking the hips back causes no jump in the targets).
// Output: wheel torques from the gain-scheduled LQR and hip position targets from the height
// controller, asking for both wheels and hips. A non-finite estimate gives an inactive proposal
// with zero torque (the supervisor then keeps its safe state).
// Delivery: the core runs on the DDS receive thread of the estimate (framework default): one
// update is ~40 ns, a thread hop would cost a thousand times that.
#include <memory>

#include "ascento/framework/controller_node.hpp"
#include "ascento/framework/registry.hpp"
#include "ascento/lqr/gain_schedule.hpp"
#include "ascento/lqr/lqr_config.hpp"
#include "ascento/lqr/lqr_stage.hpp"
#include "ascento/model/robot_params.hpp"
#include "ascento/topics.hpp"

namespace ascento::lqr {
namespace {

class LqrNode final : public fw::ControllerNode {
 public:
  struct Params {
    model::RobotParams robot;
    LqrConfig config;
    std::shared_ptr<const GainSchedule> schedule;  // designed at configure time
  };

  static Params load_params(const params::Tree& tree, const std::string& name) {
    Params p;
    p.robot = model::load_robot_params(tree.section("robot"));
    p.config = load_lqr_config(tree.section(name), p.robot);
    const auto legs = model::make_leg_kinematics(p.robot);
    p.schedule =
        std::make_shared<const GainSchedule>(GainSchedule::design(p.robot, legs, p.config));
    return p;
  }

  LqrNode(fw::Context& ctx, std::string name, const Params& p)
      : ControllerNode(ctx, std::move(name), topics::kCtrlLqr, kProposalOnly),
        stage_(p.robot, p.config, *p.schedule) {
    subscribe(topics::kSetpoint, [this](const data::Setpoint& s, const fw::SampleMeta&) {
      if (!stage_.set_setpoint(s)) count_rejected_input();
    });
    subscribe(topics::kRobotMode, [this](const data::RobotMode& m, const fw::SampleMeta&) {
      stage_.set_robot_mode(m);
    });
    drive_by_estimates(&LqrNode::step);
  }

 private:
  data::ControlProposal& step(const data::StateEstimate& e) {
    const StageProposal& p = stage_.step(e);
    if (!p.active) count_rejected_input();
    proposal_ = control_proposal(p);
    return proposal_;
  }

  LqrStage stage_;
  data::ControlProposal proposal_;
};

}  // namespace

ASCENTO_REGISTER_NODE(LqrNode, "lqr",
                      "gain-scheduled LQR: ctrl/lqr from state_estimate and setpoint");

}  // namespace ascento::lqr
