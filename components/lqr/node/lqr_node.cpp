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
#include <cmath>
#include <optional>

#include "ascento/framework/registry.hpp"
#include "ascento/lqr/gain_schedule.hpp"
#include "ascento/lqr/height_controller.hpp"
#include "ascento/lqr/lqr_config.hpp"
#include "ascento/lqr/lqr_controller.hpp"
#include "ascento/model/robot_params.hpp"
#include "ascento/msg/control.h"
#include "ascento/msg/estimate.h"

namespace ascento::lqr {
namespace {

class LqrNode final : public fw::Node {
 public:
  struct Params {
    model::RobotParams robot;
    LqrConfig config;
    std::shared_ptr<const GainSchedule> schedule;  // designed at configure time
  };

  static Params load_params(const params::Tree& tree, const std::string& name) {
    Params p;
    p.robot = model::load_robot_params(tree.section("robot"));
    p.config = load_lqr_config(tree.section(name == "lqr" ? "lqr" : name), p.robot);
    const auto legs = model::make_leg_kinematics(p.robot);
    p.schedule = std::make_shared<const GainSchedule>(GainSchedule::design(p.robot, legs, p.config));
    return p;
  }

  LqrNode(fw::Context& ctx, std::string name, const Params& p)
      : Node(ctx, std::move(name)),
        controller_(*p.schedule, p.config.torque_limit_nm),
        height_(model::make_leg_kinematics(p.robot), p.config.height,
                0.5 * (p.robot.total_mass_kg - 2 * p.robot.wheel_mass_kg) * p.robot.gravity_m_s2),
        period_s_(p.config.period_s),
        out_(create_publisher<msg::ControlProposal>("ctrl/lqr")) {
    subscribe<msg::Setpoint>("setpoint", [this](const msg::Setpoint& s, const fw::SampleMeta&) {
      if (std::isfinite(s.v_m_s()) && std::isfinite(s.omega_rad_s()) && std::isfinite(s.h_m())) {
        setpoint_ = s;
      } else {
        count_rejected_input();
      }
    });
    subscribe<msg::RobotMode>("robot_mode", [this](const msg::RobotMode& m, const fw::SampleMeta&) {
      mode_ = m.mode();
    });
    subscribe<msg::StateEstimate>(
        "state_estimate", [this](const msg::StateEstimate& e, const fw::SampleMeta&) { step(e); },
        fw::SubscribeOptions::loop_driver());
    proposal_.controller(msg::CONTROLLER_LQR);
  }

 private:
  void step(const msg::StateEstimate& e) {
    LqrInput in;
    in.theta_rad = e.theta_rad();
    in.theta_dot_rad_s = e.theta_dot_rad_s();
    in.v_m_s = e.v_m_s();
    in.omega_rad_s = e.omega_rad_s();
    in.h_m = e.h_m();
    in.v_ref_m_s = setpoint_ ? setpoint_->v_m_s() : 0.0;
    in.omega_ref_rad_s = setpoint_ ? setpoint_->omega_rad_s() : 0.0;
    const LqrOutput u = controller_.update(in);

    // Hip targets: follow the measured height until balancing (or jumping) is under way.
    const bool finite_h = std::isfinite(e.h_m());
    const bool in_charge = mode_ == msg::MODE_BALANCING || mode_ == msg::MODE_JUMPING;
    if (finite_h && (!height_started_ || !in_charge)) {
      height_.reset(e.h_m());
      height_started_ = true;
    }
    double dt = period_s_;
    if (last_stamp_ns_ && e.header().stamp_ns() > *last_stamp_ns_) {
      dt = std::min(0.05, 1e-9 * static_cast<double>(e.header().stamp_ns() - *last_stamp_ns_));
    }
    last_stamp_ns_ = e.header().stamp_ns();
    const double h_ref = setpoint_ && in_charge ? setpoint_->h_m() : height_.commanded_height();
    const HipTargets hips = height_.update(h_ref, dt);

    const bool ok = u.status != LqrStatus::kNonFiniteInput && u.status != LqrStatus::kNonFiniteOutput &&
                    finite_h && height_started_;
    if (!ok) count_rejected_input();
    proposal_.header().stamp_ns(e.header().stamp_ns());
    proposal_.active(ok);
    proposal_.ownership(msg::OWN_BOTH);
    proposal_.phase(u.status == LqrStatus::kSaturated ? msg::LQR_PHASE_SATURATED : msg::LQR_PHASE_BALANCING);
    proposal_.request_balance(false);
    auto& t = proposal_.targets();
    t.wheel_mode(ok ? msg::WHEEL_MODE_TORQUE : msg::WHEEL_MODE_DISABLED);
    t.wheel_torque_nm({ok ? u.wheel_torque_nm[0] : 0.0, ok ? u.wheel_torque_nm[1] : 0.0});
    t.wheel_damping_nm_s_rad(0.0);
    t.hip_mode({ok ? msg::HIP_MODE_POSITION : msg::HIP_MODE_DISABLED,
                ok ? msg::HIP_MODE_POSITION : msg::HIP_MODE_DISABLED});
    t.hip_position_rad(hips.position_rad);
    t.hip_velocity_rad_s(hips.velocity_rad_s);
    t.hip_torque_ff_nm(hips.torque_ff_nm);
    t.hip_kp_nm_rad({0.0, 0.0});
    t.hip_kd_nm_s_rad({0.0, 0.0});
    out_.publish(proposal_);
  }

  LqrController controller_;
  HeightController height_;
  double period_s_;
  fw::Publisher<msg::ControlProposal>& out_;
  std::optional<msg::Setpoint> setpoint_;
  std::uint8_t mode_ = msg::MODE_STARTUP;
  bool height_started_ = false;
  std::optional<std::int64_t> last_stamp_ns_;
  msg::ControlProposal proposal_;
};

}  // namespace

ASCENTO_REGISTER_NODE(LqrNode, "lqr", "gain-scheduled LQR: ctrl/lqr from state_estimate and setpoint");

}  // namespace ascento::lqr
