// A stand-in estimator and LQR in a process of its own, for the supervisor's functional test:
// each `clock` tick is answered with a state_estimate and a ctrl/lqr proposal of the same stamp,
// so the test can kill it (SIGKILL) like a crashed estimator while the simulator keeps ticking.
#include <cmath>

#include "ascento/framework/registry.hpp"
#include "ascento/topics.hpp"
#include "stand_in.hpp"

namespace ascento::supervisor {
namespace {

class TestPeerNode final : public fw::Node {
 public:
  struct Params {};
  static Params load_params(const params::Tree& tree, const std::string& name) {
    tree.optional_section(name).reject_unknown_keys();
    return {};
  }
  TestPeerNode(fw::Context& ctx, std::string name, const Params&)
      : Node(ctx, std::move(name)),
        est_pub_(create_publisher(topics::kStateEstimate)),
        lqr_pub_(create_publisher(topics::kCtrlLqr)) {
    subscribe(
        topics::kClock,
        [this](const data::Clock& c, const fw::SampleMeta&) { answer(c.header.stamp_ns); },
        fw::SubscribeOptions::loop_driver());
  }

 private:
  void answer(std::int64_t stamp) {
    const int k = stand_in::step_of(stamp);
    est_.header.stamp_ns = stamp;
    est_.theta_rad = 0.001 * std::sin(0.01 * k);
    est_.h_m = 0.45;
    est_.hip_position_rad = {0.3, 0.3};
    est_.ground_contact = true;
    est_pub_.publish(est_);
    p_.header.stamp_ns = stamp;
    p_.controller = data::Controller::kLqr;
    p_.active = true;
    p_.ownership = data::Own::kBoth;
    p_.targets.wheel_mode = data::WheelMode::kTorque;
    const double tau = stand_in::lqr_torque(k);
    p_.targets.wheel_torque_nm = {tau, -tau};
    p_.targets.hip_mode = {data::HipMode::kPosition, data::HipMode::kPosition};
    p_.targets.hip_position_rad = {0.3, 0.3};
    lqr_pub_.publish(p_);
  }

  fw::Publisher<data::StateEstimate>& est_pub_;
  fw::Publisher<data::ControlProposal>& lqr_pub_;
  data::StateEstimate est_;
  data::ControlProposal p_;
};

}  // namespace

ASCENTO_REGISTER_NODE(TestPeerNode, "supervisor_test_peer",
                      "test stand-in: answers each clock tick with state_estimate and ctrl/lqr");

}  // namespace ascento::supervisor
