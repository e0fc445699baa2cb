// Replay into a core, in messages per second: the committed reference recording
// (data/closed_loop_reference.mcap) decoded from the file, then fed into the estimator core
// (synchronizer + estimator) and into the LQR core (LqrStage), each output serialized and
// compared with the recorded one, as the replay regression test does. Prints one JSON object;
// exits 1 if the replay does not reproduce the recording.
#include <chrono>
#include <cstdio>

#include "replay_check.hpp"

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

int main() {
  using namespace ascento::replay;
  const std::string dir = ASCENTO_BENCH_CONFIG_DIR;
  const auto config = load_stack_config({dir + "/robot.yaml", dir + "/controllers.yaml"});

  constexpr int kLoads = 20;
  auto t0 = std::chrono::steady_clock::now();
  Recording rec;
  for (int i = 0; i < kLoads; ++i) rec = load_recording(ASCENTO_REPLAY_REFERENCE);
  const double load_s = seconds_since(t0) / kLoads;
  const std::size_t messages = rec.imu.size() + rec.wheel.size() + rec.hip.size() +
                               rec.estimate.size() + rec.setpoint.size() + rec.mode.size() +
                               rec.lqr.size();

  constexpr int kRounds = 100;
  CoreReport est, lqr;
  t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < kRounds; ++i) est = replay_estimator(rec, config);
  const double est_s = seconds_since(t0) / kRounds;
  t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < kRounds; ++i) lqr = replay_lqr(rec, config);
  const double lqr_s = seconds_since(t0) / kRounds;

  std::printf(
      "{\"benchmark\": \"bench_replay\", \"file_messages\": %zu, "
      "\"decode_msgs_per_s\": %.0f, "
      "\"estimator_inputs\": %zu, \"estimator_outputs\": %zu, \"estimator_inputs_per_s\": %.0f, "
      "\"lqr_inputs\": %zu, \"lqr_outputs\": %zu, \"lqr_inputs_per_s\": %.0f, "
      "\"reproduced\": %s}\n",
      messages, messages / load_s, est.inputs, est.outputs, est.inputs / est_s, lqr.inputs,
      lqr.outputs, lqr.inputs / lqr_s, est.ok() && lqr.ok() ? "true" : "false");
  return est.ok() && lqr.ok() ? 0 : 1;
}
