// Simulator throughput on this machine, as one JSON object on stdout:
//   physics_steps_per_s   bare Bullet substeps (drive torques held, no sensors, no ground truth)
//   control_steps_per_s   SimCore::step: all substeps, drives, every sensor, ground truth, with
//                         the robot balancing under the test stand-in controller
//   real_time_factor      control_steps_per_s / control rate
#include <chrono>
#include <cstdio>

#include "../src/sim_core_test_access.hpp"
#include "../test/test_support.hpp"

using namespace ascento::sim;

int main() {
  using Clock = std::chrono::steady_clock;
  const SimSetup s = test::setup("standing");

  double physics_rate = 0;
  {
    // Standing with the hips holding: 0.25 s of physics from upright, four times (it stays near
    // upright that long without balancing).
    const int n = static_cast<int>(0.25 * s.sim.physics_rate_hz);
    double wall = 0;
    for (int rep = 0; rep < 4; ++rep) {
      auto core = test::make_core(s, 1);
      core->step(test::hold_hips(core->leg(0).hip_angle_rad));
      const auto t0 = Clock::now();
      for (int i = 0; i < n; ++i) SimCoreTestAccess::step_physics_only(*core);
      wall += std::chrono::duration<double>(Clock::now() - t0).count();
    }
    physics_rate = 4 * n / wall;
  }
  double control_rate = 0;
  {
    auto core = test::make_core(s, 1);
    test::StandInBalancer ctrl(*core, core->leg(0).hip_angle_rad);
    const int n = 5000;
    const auto t0 = Clock::now();
    for (int i = 0; i < n; ++i) core->step(ctrl.update(*core));
    control_rate = n / std::chrono::duration<double>(Clock::now() - t0).count();
  }
  std::printf(
      "{\"physics_rate_hz\": %.0f, \"physics_steps_per_s\": %.0f, \"control_steps_per_s\": %.0f, "
      "\"real_time_factor\": %.2f}\n",
      s.sim.physics_rate_hz, physics_rate, control_rate, control_rate / s.sim.control_rate_hz);
  return 0;
}
