// The jump node: one `ctrl/jump` proposal per `state_estimate`, stamped with the estimate's
// stamp, active only while the jump runs; a `maneuver_status` sample at each phase change.
//
// Inputs: `state_estimate` (drives the loop), `robot_mode` (the jump starts when the mode becomes
// JUMPING), `jump_params` (the latest sample; invalid ones are refused and counted), `tof` (the
// latest sample, used while no older than jump.trigger.tof_max_age_s against the estimate's stamp).
// The core runs on the estimate's receive thread, as the LQR node does: an update takes well under
// a microsecond.
#include <algorithm>
#include <cmath>

#include "ascento/framework/controller_node.hpp"
#include "ascento/framework/registry.hpp"
#include "ascento/jump/jump_controller.hpp"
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
        tof_max_age_ns_(static_cast<std::int64_t>(p.config.tof_max_age_s * 1e9)) {
    subscribe_robot_mode();
    subscribe(topics::kJumpParams, [this](const data::JumpParams& j, const fw::SampleMeta&) {
      if (!core_.set_request(j)) count_rejected_input();
    });
    subscribe(topics::kTof, [this](const data::Tof& t, const fw::SampleMeta&) { on_tof(t); });
    drive_by_estimates(&JumpNode::step);
  }

 private:
  // The nearest valid, finite, non-negative distance of the sample's sensors.
  void on_tof(const data::Tof& t) {
    float nearest = 0;
    bool any = false;
    const int n = std::min<int>(t.num_sensors, data::kTofMaxSensors);
    for (int i = 0; i < n; ++i) {
      const float d = t.distance_m[i];
      if ((t.valid_mask >> i & 1) && std::isfinite(d) && d >= 0 && (!any || d < nearest)) {
        nearest = d;
        any = true;
      }
    }
    tof_valid_ = any;
    tof_distance_m_ = nearest;
    tof_stamp_ns_ = t.header.stamp_ns;
  }

  JumpOutput step(const data::StateEstimate& e) {
    in_.estimate = e;
    in_.mode = mode();
    const std::int64_t age = e.header.stamp_ns - tof_stamp_ns_;
    in_.tof_valid = tof_valid_ && age >= 0 && age <= tof_max_age_ns_;
    in_.tof_distance_m = tof_distance_m_;
    return core_.update(in_);
  }

  JumpController core_;
  std::int64_t tof_max_age_ns_;
  bool tof_valid_ = false;
  float tof_distance_m_ = 0;
  std::int64_t tof_stamp_ns_ = 0;
  JumpInput in_;
};

}  // namespace

ASCENTO_REGISTER_NODE(
    JumpNode, "jump",
    "jump controller: ctrl/jump and maneuver_status from state_estimate and robot_mode");

}  // namespace ascento::jump
