// Replay into the cores, in inputs per second, for both committed reference recordings:
// data/closed_loop_reference.mcap (balancing: estimator and LQR) and
// data/maneuvers_reference.mcap (a stand-up and a jump: estimator, LQR, jump, recovery and
// supervisor). Each recording is decoded from its file, then fed into each core with every output
// serialized and compared with the recorded one, as the replay tests do. Prints one JSON object;
// exits 1 if a replay does not reproduce its recording.
#include <chrono>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "replay_check.hpp"

namespace {

using namespace ascento::replay;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

using Replay = std::function<CoreReport(const Recording&, const StackConfig&)>;

struct Reference {
  const char* name;
  std::string file;
  StackConfig config;
  std::vector<std::pair<const char*, Replay>> cores;
};

std::size_t message_count(const Recording& r) {
  return r.imu.size() + r.wheel.size() + r.hip.size() + r.estimate.size() + r.setpoint.size() +
         r.mode.size() + r.lqr.size() + r.tof.size() + r.jump_params.size() + r.jump.size() +
         r.recovery.size() + r.status.size() + r.operator_command.size() + r.command.size();
}

// One reference: decode rate, then per core its inputs per second. Returns false if a core did
// not reproduce the recording.
bool run(const Reference& ref, std::string& json) {
  constexpr int kLoads = 10;
  auto t0 = std::chrono::steady_clock::now();
  Recording rec;
  for (int i = 0; i < kLoads; ++i) rec = load_recording(ref.file);
  const double load_s = seconds_since(t0) / kLoads;
  const std::size_t messages = message_count(rec);
  char buf[256];
  std::snprintf(buf, sizeof buf, "\"%s\": {\"file_messages\": %zu, \"decode_msgs_per_s\": %.0f",
                ref.name, messages, static_cast<double>(messages) / load_s);
  json += buf;
  bool ok = true;
  constexpr int kRounds = 20;
  for (const auto& [core, replay] : ref.cores) {
    CoreReport rep;
    t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < kRounds; ++i) rep = replay(rec, ref.config);
    const double s = seconds_since(t0) / kRounds;
    std::snprintf(buf, sizeof buf,
                  ", \"%s_inputs\": %zu, \"%s_outputs\": %zu, \"%s_inputs_per_s\": %.0f", core,
                  rep.inputs, core, rep.outputs, core, static_cast<double>(rep.inputs) / s);
    json += buf;
    if (!rep.ok()) {
      std::fprintf(stderr, "%s: %s\n", ref.name, summary(rep).c_str());
      ok = false;
    }
  }
  json += ok ? ", \"reproduced\": true}" : ", \"reproduced\": false}";
  return ok;
}

}  // namespace

int main() {
  const std::string dir = ASCENTO_BENCH_CONFIG_DIR;
  std::vector<Reference> refs;
  refs.push_back({"closed_loop",
                  ASCENTO_REPLAY_REFERENCE,
                  load_stack_config({dir + "/robot.yaml", dir + "/controllers.yaml"}),
                  {{"estimator", replay_estimator}, {"lqr", replay_lqr}}});
  refs.push_back({"maneuvers",
                  ASCENTO_MANEUVERS_REFERENCE,
                  load_maneuvers_config(dir),
                  {{"estimator", replay_estimator},
                   {"lqr", replay_lqr},
                   {"jump", replay_jump},
                   {"recovery", replay_recovery},
                   {"supervisor", replay_supervisor}}});
  std::string json = "{\"benchmark\": \"bench_replay\"";
  bool ok = true;
  for (const auto& r : refs) {
    json += ", ";
    ok = run(r, json) && ok;
  }
  std::printf("%s}\n", json.c_str());
  return ok ? 0 : 1;
}
