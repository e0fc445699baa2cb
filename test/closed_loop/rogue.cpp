// A rogue writer on ctrl/lqr for the supervisor's closed-loop test: alternately NaN torques and
// torques far beyond the motor limit, at 1 kHz on the wall clock, with stamps that follow the
// simulator's clock (so they compete with the real proposals for the same steps).
#include <cmath>

#include "ascento/framework/registry.hpp"
#include "ascento/topics.hpp"

namespace {
namespace data = ascento::data;
namespace topics = ascento::topics;

class RogueNode final : public ascento::fw::Node {
 public:
  struct Params {};
  static Params load_params(const ascento::params::Tree&, const std::string&) { return {}; }
  RogueNode(ascento::fw::Context& ctx, std::string name, const Params&)
      : Node(ctx, std::move(name)), pub_(create_publisher(topics::kCtrlLqr)) {
    subscribe(topics::kClock, [this](const data::Clock& c, const ascento::fw::SampleMeta&) {
      auto& p = bad_;
      p.header.stamp_ns = c.header.stamp_ns;
      p.controller = data::Controller::kLqr;
      p.active = true;
      p.ownership = data::Own::kBoth;
      const bool nan = (n_++ % 2) == 0;
      p.targets.wheel_mode = data::WheelMode::kTorque;
      p.targets.wheel_torque_nm = {nan ? std::nan("") : 50.0, nan ? std::nan("") : -50.0};
      pub_.publish(p);
    });
  }

 private:
  ascento::fw::Publisher<data::ControlProposal>& pub_;
  data::ControlProposal bad_;
  std::uint64_t n_ = 0;
};
}  // namespace

ASCENTO_REGISTER_NODE(RogueNode, "rogue", "test: NaN and out-of-range ctrl/lqr proposals");
