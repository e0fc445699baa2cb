// bench_estimator: time of one estimator update (attitude EKF, velocity KF, odometry, legs,
// contact, resting, status) and of one synchronizer round (three pushes), on a synthetic driving
// stream, and the heap allocations per call, counted by ascento_alloc_counter.
// Prints one JSON object on stdout; exit 1 if an update allocated.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "ascento/estimator/estimator.hpp"
#include "ascento/estimator/synchronizer.hpp"
#include "ascento/testing/alloc_counter.hpp"
#include "synthetic.hpp"

using Clock = std::chrono::steady_clock;

int main() {
  using namespace ascento::estimator;
  try {
    const auto c = testing::load_config();
    testing::Scenario sc;
    sc.duration_s = 10;
    sc.v_ref = [](double t) { return t > 1 ? 1.5 : 0.0; };
    sc.omega_ref = [](double t) { return t > 3 ? 0.5 : 0.0; };
    const auto steps = testing::simulate(c, sc, testing::SensorNoise{});
    const int n = static_cast<int>(steps.size());

    const long c0 = ascento::testing::allocations();
    int* volatile probe = new int(1);  // volatile: the pair may not be elided
    delete probe;
    const bool counter_works = ascento::testing::allocations() == c0 + 1;

    // Updates: median over repetitions of the mean time per call over the whole stream.
    std::vector<double> t_update, t_sync;
    long update_allocs = 0, sync_allocs = 0;
    long calls = 0;
    volatile double sink = 0;
    for (int rep = 0; rep < 9; ++rep) {
      Estimator est(c.robot, c.estimator);
      const long a0 = ascento::testing::allocations();
      const auto t0 = Clock::now();
      for (int i = 0; i < n; ++i)
        sink = sink + est.update(steps[static_cast<std::size_t>(i)].in).theta_rad;
      const auto t1 = Clock::now();
      update_allocs += ascento::testing::allocations() - a0;
      calls += n;
      t_update.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / n);

      Synchronizer sync(c.estimator.sync);
      const long b0 = ascento::testing::allocations();
      const auto s0 = Clock::now();
      for (int i = 0; i < n; ++i) {
        const auto& in = steps[static_cast<std::size_t>(i)].in;
        sync.push_hip(in.hip);
        sync.push_imu(in.imu);
        sink = sink + static_cast<double>(sync.push_wheel(in.wheel).count);
      }
      const auto s1 = Clock::now();
      sync_allocs += ascento::testing::allocations() - b0;
      t_sync.push_back(std::chrono::duration<double, std::nano>(s1 - s0).count() / n);
    }
    std::sort(t_update.begin(), t_update.end());
    std::sort(t_sync.begin(), t_sync.end());
    const double upd_allocs = static_cast<double>(update_allocs) / static_cast<double>(calls);
    const double syn_allocs = static_cast<double>(sync_allocs) / static_cast<double>(calls);
    std::printf(
        "{\"benchmark\": \"bench_estimator\", \"update_ns\": %.1f, \"update_ns_min\": %.1f, "
        "\"update_allocations_per_call\": %.3f, \"sync_round_ns\": %.1f, "
        "\"sync_allocations_per_round\": %.3f, \"calls\": %ld, \"allocation_counter_works\": %s}\n",
        t_update[t_update.size() / 2], t_update.front(), upd_allocs, t_sync[t_sync.size() / 2],
        syn_allocs, calls, counter_works ? "true" : "false");
    return (counter_works && update_allocs == 0 && sync_allocs == 0) ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_estimator: %s\n", e.what());
    return 1;
  }
}
