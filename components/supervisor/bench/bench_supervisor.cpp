// bench_supervisor: time of one supervisor step in the balancing mode (clock tick, estimate,
// LQR proposal, decision with setpoint gating and the command out) and the heap allocations it
// makes, counted by ascento_alloc_counter. Prints one JSON object on stdout.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "ascento/supervisor/supervisor.hpp"
#include "ascento/testing/alloc_counter.hpp"

namespace {

namespace sv = ascento::supervisor;

struct Counter {
  double checksum = 0;
  long modes = 0;
  void take(const sv::Output& out) {
    for (const sv::Publication& p : out.publications()) {
      if (p.kind == sv::Publication::Kind::kStep) {
        checksum += p.step.command.targets.wheel_torque_nm[0];
      } else {
        ++modes;
      }
    }
  }
};

}  // namespace

int main(int argc, char** argv) {
  const char* env = std::getenv("ASCENTO_CONFIG_DIR");
  std::string dir = env ? env : ASCENTO_BENCH_CONFIG_DIR;
  if (argc > 1) dir = argv[1];
  const auto tree = ascento::params::Tree::load({dir + "/robot.yaml", dir + "/controllers.yaml"});
  sv::SupervisorParams p = sv::load_supervisor_params(tree);
  p.enable_on_start = true;
  Counter sink;
  sv::Supervisor sup(p, 0x1234);

  namespace data = ascento::data;
  data::StateEstimate e;
  e.h_m = 0.45;
  e.hip_position_rad = {0.3, 0.3};
  e.ground_contact = true;
  data::ControlProposal q;
  q.controller = data::Controller::kLqr;
  q.active = true;
  q.ownership = data::Own::kBoth;
  q.targets.wheel_mode = data::WheelMode::kTorque;
  q.targets.hip_mode = {data::HipMode::kPosition, data::HipMode::kPosition};
  q.targets.hip_position_rad = {0.3, 0.3};
  data::OperatorCommand op;
  op.enable = true;
  op.v_m_s = 1.0;
  op.h_m = 0.5;
  op.control = data::Control::kTakeOver;

  std::int64_t k = 0;
  auto one_step = [&] {
    const std::int64_t t = 1'000'000 * ++k;
    if (k % 20 == 0) sink.take(sup.on_operator(op));  // a 50 Hz operator
    sink.take(sup.on_clock(t));
    e.header.stamp_ns = t;
    e.theta_rad = 1e-3 * static_cast<double>(k % 7);
    sink.take(sup.on_estimate(e));
    q.header.stamp_ns = t;
    q.targets.wheel_torque_nm = {1e-3 * static_cast<double>(k % 11), 0.5};
    sink.take(sup.on_proposal(sv::Slot::kLqr, q));
  };
  for (int i = 0; i < 10000; ++i) one_step();  // warm-up: into BALANCING

  const int calls = 200000, reps = 7;
  std::vector<double> t;
  t.reserve(reps);
  const long alloc_before = ascento::testing::allocations();
  for (int r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < calls; ++i) one_step();
    const auto t1 = std::chrono::steady_clock::now();
    t.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / calls);
  }
  const long allocations = ascento::testing::allocations() - alloc_before;
  std::sort(t.begin(), t.end());
  const bool balancing = sup.mode() == data::Mode::kBalancing;
  std::printf(
      "{\"benchmark\": \"supervisor\", \"step_ns_median\": %.1f, \"step_ns_min\": %.1f, "
      "\"steps\": %d, \"allocations_per_step\": %.6f, \"balancing\": %s, \"answered\": %u, "
      "\"mode_reports\": %ld, \"checksum\": %.3f}\n",
      t[t.size() / 2], t.front(), calls * reps,
      static_cast<double>(allocations) / (static_cast<double>(calls) * reps),
      balancing ? "true" : "false", sup.counters().answered_steps, sink.modes, sink.checksum);
  return balancing && allocations == 0 ? 0 : 1;
}
