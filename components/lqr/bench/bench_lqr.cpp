// bench_lqr: time of one LQR update (gain interpolation, 2x4 product, saturation, finite checks)
// and of one height-controller update, and the heap allocations each makes, counted by
// ascento_alloc_counter. Prints one JSON object on stdout.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "ascento/framework/params.hpp"
#include "ascento/lqr/gain_schedule.hpp"
#include "ascento/lqr/height_controller.hpp"
#include "ascento/lqr/lqr_controller.hpp"
#include "ascento/testing/alloc_counter.hpp"

namespace {

using Clock = std::chrono::steady_clock;

// Median over repetitions of the mean time per call, in ns; `calls` per repetition.
template <class F>
double median_ns(F&& f, int calls, int reps) {
  std::vector<double> t;
  t.reserve(reps);
  for (int r = 0; r < reps; ++r) {
    const auto t0 = Clock::now();
    for (int i = 0; i < calls; ++i) f(i);
    const auto t1 = Clock::now();
    t.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / calls);
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  const char* env = std::getenv("ASCENTO_CONFIG_DIR");
  std::string dir = env ? env : ASCENTO_BENCH_CONFIG_DIR;
  if (argc > 1) dir = argv[1];
  try {
    const auto tree = ascento::params::Tree::load({dir + "/robot.yaml", dir + "/controllers.yaml"});
    const auto robot = ascento::model::load_robot_params(tree.section("robot"));
    const auto config = ascento::lqr::load_lqr_config(tree.section("lqr"), robot);
    const auto legs = ascento::model::make_leg_kinematics(robot);

    const auto d0 = Clock::now();
    auto schedule = ascento::lqr::GainSchedule::design(robot, legs, config);
    const double design_ms = std::chrono::duration<double, std::milli>(Clock::now() - d0).count();
    const ascento::lqr::LqrController lqr(schedule, config.torque_limit_nm);
    ascento::lqr::HeightController hc(legs, config.height);

    // Inputs sweep the height range and the saturation boundary so every branch is timed.
    std::vector<ascento::lqr::LqrInput> inputs(1024);
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      auto& in = inputs[i];
      in.theta_rad = 0.2 * std::sin(0.37 * i);
      in.theta_dot_rad_s = std::cos(0.11 * i);
      in.v_m_s = 0.5 * std::sin(0.05 * i);
      in.omega_rad_s = 0.3 * std::cos(0.07 * i);
      in.h_m = 0.31 + 0.35 * (0.5 + 0.5 * std::sin(0.013 * i));
      in.v_ref_m_s = 1.0;
      in.omega_ref_rad_s = 0.2;
    }
    // The counter must see an allocation, or a zero below would mean nothing.
    const long c0 = ascento::testing::allocations();
    int* volatile probe = new int(1);  // volatile: the pair may not be elided
    delete probe;
    const bool counter_works = ascento::testing::allocations() == c0 + 1;
    volatile double sink = 0;
    const int calls = 200000, reps = 9;
    auto lqr_call = [&](int i) {
      const auto out = lqr.update(inputs[i & 1023]);
      sink = sink + out.wheel_torque_nm[0];
    };
    for (int i = 0; i < 10000; ++i) lqr_call(i);  // warm-up
    long a0 = ascento::testing::allocations();
    for (int i = 0; i < calls; ++i) lqr_call(i);
    const double lqr_allocs = double(ascento::testing::allocations() - a0) / calls;
    const double lqr_ns = median_ns(lqr_call, calls, reps);

    auto hc_call = [&](int i) {
      const auto t = hc.update((i & 4096) ? 0.66 : 0.31, 1e-3);
      sink = sink + t.position_rad[0];
    };
    const int hc_calls = calls / 10;
    a0 = ascento::testing::allocations();
    for (int i = 0; i < hc_calls; ++i) hc_call(i);
    const double hc_allocs = double(ascento::testing::allocations() - a0) / hc_calls;
    const double hc_ns = median_ns(hc_call, hc_calls, reps);

    std::printf(
        "{\"benchmark\": \"bench_lqr\", \"lqr_update_ns\": %.1f, "
        "\"lqr_update_allocations_per_call\": %.3f, \"height_controller_update_ns\": %.1f, "
        "\"height_controller_allocations_per_call\": %.3f, \"schedule_design_ms\": %.2f, "
        "\"design_heights\": %zu, \"allocation_counter_works\": %s}\n",
        lqr_ns, lqr_allocs, hc_ns, hc_allocs, design_ms, schedule.points().size(),
        counter_works ? "true" : "false");
    return (counter_works && lqr_allocs == 0 && hc_allocs == 0) ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_lqr: %s\n", e.what());
    return 1;
  }
}
