// A stand-in controller for the simulator's own tests and benchmarks (not part of the stack):
// answers each step with an actuator_command stamped like the step's samples. Wheel torques
// from the LQR core on the ground truth's tilt and velocity, with the tilt rate taken from the
// IMU's gyro (so the sensor noise reaches the dynamics); hips hold the angle they started at.
// Mode `trivial` answers with zero torque and held hips, as fast as it can (benchmarks).
#include <cmath>
#include <map>
#include <optional>

#include "ascento/framework/registry.hpp"
#include "ascento/lqr/gain_schedule.hpp"
#include "ascento/lqr/lqr_config.hpp"
#include "ascento/lqr/lqr_controller.hpp"
#include "ascento/model/robot_params.hpp"
#include "ascento/topics.hpp"

namespace ascento::sim {
namespace {

class StandInController final : public fw::Node {
 public:
  struct Params {
    bool trivial = false;
    std::shared_ptr<const lqr::LqrController> lqr;
  };
  static Params load_params(const params::Tree& tree, const std::string& name) {
    Params p;
    const auto n = tree.optional_section(name);
    p.trivial = n.get<std::string>("mode", "balance") == "trivial";
    n.reject_unknown_keys();
    if (!p.trivial) {
      const auto robot = model::load_robot_params(tree.section("robot"));
      const auto cfg = lqr::load_lqr_config(tree.section("lqr"), robot);
      p.lqr = std::make_shared<const lqr::LqrController>(
          lqr::GainSchedule::design(robot, model::make_leg_kinematics(robot), cfg),
          cfg.torque_limit_nm);
    }
    return p;
  }

  StandInController(fw::Context& ctx, std::string name, const Params& p)
      : Node(ctx, std::move(name)), p_(p), pub_(create_publisher(topics::kActuatorCommand)) {
    subscribe(topics::kGroundTruth, [this](const data::GroundTruth& g, const fw::SampleMeta&) {
      truth_[g.header.stamp_ns] = g;
      try_answer(g.header.stamp_ns);
    });
    subscribe(
        topics::kImu,
        [this](const data::Imu& m, const fw::SampleMeta&) {
          imu_[m.header.stamp_ns] = m;
          try_answer(m.header.stamp_ns);
        },
        fw::SubscribeOptions::loop_driver());
  }

 private:
  void try_answer(std::int64_t t) {
    auto g = truth_.find(t);
    auto i = imu_.find(t);
    if (g == truth_.end() || i == imu_.end()) return;
    if (!hold_) hold_ = g->second.hip_position_rad;
    auto& tg = cmd_.targets;
    tg.hip_mode = {data::HipMode::kPosition, data::HipMode::kPosition};
    tg.hip_position_rad = *hold_;
    tg.wheel_mode = data::WheelMode::kTorque;
    if (p_.trivial) {
      tg.wheel_torque_nm = {0.0, 0.0};
    } else {
      lqr::LqrInput in;
      in.theta_rad = g->second.theta_rad;
      in.theta_dot_rad_s = i->second.angular_velocity_rad_s[1];
      in.v_m_s = g->second.v_m_s;
      in.omega_rad_s = g->second.omega_rad_s;
      in.h_m = g->second.h_m;
      tg.wheel_torque_nm = p_.lqr->update(in).wheel_torque_nm;
    }
    cmd_.header.stamp_ns = t;
    pub_.publish(cmd_);
    truth_.erase(truth_.begin(), std::next(g));
    imu_.erase(imu_.begin(), std::next(i));
  }

  Params p_;
  fw::Publisher<data::ActuatorCommand>& pub_;
  std::map<std::int64_t, data::GroundTruth> truth_;
  std::map<std::int64_t, data::Imu> imu_;
  std::optional<std::array<double, 2>> hold_;
  data::ActuatorCommand cmd_;
};

}  // namespace

ASCENTO_REGISTER_NODE(StandInController, "standin_controller",
                      "simulator test peer: balances on ground truth");

}  // namespace ascento::sim
