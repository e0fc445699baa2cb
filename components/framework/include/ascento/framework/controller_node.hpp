// The shape the controller nodes share (lqr, jump, recovery): a pure core stepped once per
// `state_estimate`, on that sample's receive thread (the framework default: an update costs far
// less than a thread hop), whose proposal goes out on the controller's `ctrl/*` topic in the same
// callback; a maneuver core's `maneuver_status` goes out with it when the step reports a phase
// change. The node itself only converts, keeps the latest inputs and publishes.
//
//   class JumpNode final : public fw::ControllerNode {
//    public:
//     using Params = fw::RobotAndConfig<model::RobotParams, JumpConfig>;
//     static Params load_params(const params::Tree& tree, const std::string& name) {
//       return Params::load(tree, name, model::load_robot_params, load_jump_config);
//     }
//     JumpNode(fw::Context& ctx, std::string name, const Params& p)
//         : ControllerNode(ctx, std::move(name), topics::kCtrlJump, kWithManeuverStatus),
//           core_(p.robot, p.config) {
//       subscribe_robot_mode();
//       ... other inputs ...
//       drive_by_estimates(&JumpNode::step);  // last: the loop driver
//     }
//    private:
//     JumpOutput step(const data::StateEstimate& e);  // in_.mode = mode(); core_.update(in_)
//   };
//
// Declaration order is kept as written: publishers in the constructor (proposal, then
// maneuver_status), subscriptions in the order the derived constructor calls them, so the
// deployment graph and `--describe` list them so.
#pragma once

#include <concepts>
#include <string>
#include <utility>

#include "ascento/framework/node.hpp"
#include "ascento/framework/params.hpp"
#include "ascento/topics.hpp"

namespace ascento::fw {

// A controller node's parameters: the robot's (section `robot`) and its core's (the section
// named as the node), the core's checked against the robot's. Robot and Config are the
// component's structs; load() takes the component's loaders (load_robot(params::Node) and
// load_config(params::Node, const Robot&)) and lets their params::ConfigError through.
template <class Robot, class Config>
struct RobotAndConfig {
  Robot robot;
  Config config;

  template <class LoadRobot, class LoadConfig>
  static RobotAndConfig load(const params::Tree& tree, const std::string& name,
                             LoadRobot&& load_robot, LoadConfig&& load_config) {
    RobotAndConfig p;
    p.robot = load_robot(tree.section("robot"));
    p.config = load_config(tree.section(name), p.robot);
    return p;
  }
};

// What a maneuver core's update() returns: the proposal, and the status of a phase change
// (`has_status`) to publish on `maneuver_status`.
template <class T>
concept ManeuverOutput = requires(T& o) {
  { o.proposal } -> std::convertible_to<data::ControlProposal>;
  { o.has_status } -> std::convertible_to<bool>;
  { o.status } -> std::convertible_to<data::ManeuverStatus>;
};

class ControllerNode : public Node {
 public:
  // The robot mode last received on `robot_mode` (STARTUP before the first; only with
  // subscribe_robot_mode()).
  data::Mode mode() const { return mode_; }

 protected:
  enum StatusOutput : bool { kProposalOnly = false, kWithManeuverStatus = true };

  // Creates the writers: the proposal on `proposal_topic`, then `maneuver_status` if asked for.
  // Throws as Node::create_publisher does.
  ControllerNode(Context& ctx, std::string name,
                 const data::Topic<data::ControlProposal>& proposal_topic, StatusOutput status)
      : Node(ctx, std::move(name)),
        proposal_out_(create_publisher(proposal_topic)),
        status_out_(status == kWithManeuverStatus ? &create_publisher(topics::kManeuverStatus)
                                                  : nullptr) {}

  // Subscribes `robot_mode`, keeping its mode for mode().
  void subscribe_robot_mode() {
    subscribe(topics::kRobotMode,
              [this](const data::RobotMode& m, const SampleMeta&) { mode_ = m.mode; });
  }

  // Subscribes `state_estimate` as the loop driver: each sample calls (self->*step)(estimate)
  // and publishes what it returns, a data::ControlProposal& (stamped by the core) or a
  // ManeuverOutput (its proposal, then its status when has_status). Call it after the node's
  // other subscriptions. `step` may be a private member of the derived node: its address is
  // taken in the derived class.
  template <class Derived, class Out>
  void drive_by_estimates(Out (Derived::*step)(const data::StateEstimate&)) {
    subscribe(
        topics::kStateEstimate,
        [this, step](const data::StateEstimate& e, const SampleMeta&) {
          publish_output((static_cast<Derived*>(this)->*step)(e));
        },
        SubscribeOptions::loop_driver());
  }

 private:
  void publish_output(data::ControlProposal& proposal) { proposal_out_.publish(proposal); }
  template <ManeuverOutput O>
  void publish_output(O&& out) {
    proposal_out_.publish(out.proposal);
    if (out.has_status && status_out_ != nullptr) status_out_->publish(out.status);
  }

  Publisher<data::ControlProposal>& proposal_out_;
  Publisher<data::ManeuverStatus>* status_out_;
  data::Mode mode_ = data::Mode::kStartup;
};

}  // namespace ascento::fw
