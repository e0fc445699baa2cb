// replay_check: replays a closed-loop recording into the component cores (no DDS) and compares
// every output with the recorded one (test/replay/README.md): the estimator and the LQR always,
// the jump, recovery and supervisor cores when the recording holds their outputs.
//
//   replay_check FILE.mcap [--config FILE]... [-p section.key=value]...
// Without --config: the files the recorded deployments give the nodes, robot.yaml,
// controllers.yaml, jump.yaml and recovery.yaml of the source tree's config folder. Prints one
// JSON object. Exit status 0 when every core reproduces every recorded output bit for bit, 1 at
// the first difference (named on stderr), 2 for a bad command line, an unreadable or damaged
// file or a bad parameter.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "replay_check.hpp"

namespace {

std::string json_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      o += ' ';
      continue;
    }
    o += c;
  }
  return o;
}

std::string json(const ascento::replay::CoreReport& r) {
  std::string s = "{\"inputs\": " + std::to_string(r.inputs) +
                  ", \"outputs\": " + std::to_string(r.outputs) +
                  ", \"recorded\": " + std::to_string(r.recorded) +
                  ", \"matched\": " + std::to_string(r.matched);
  if (r.steps != 0) {
    s += ", \"steps\": " + std::to_string(r.steps) +
         ", \"covered_steps\": " + std::to_string(r.covered_steps);
  }
  s += ", \"matched_per_topic\": {";
  for (std::size_t i = 0; i < r.topics.size(); ++i) {
    s += (i ? ", \"" : "\"") + r.topics[i].topic + "\": " + std::to_string(r.topics[i].matched);
  }
  s += "}, \"first_difference\": ";
  s += r.first_difference ? "\"" + json_escape(to_string(*r.first_difference)) + "\"" : "null";
  return s + "}";
}

}  // namespace

int main(int argc, char** argv) {
  std::string file;
  std::vector<std::string> configs, overrides;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--config" || a == "-p") && i + 1 < argc) {
      (a == "-p" ? overrides : configs).emplace_back(argv[++i]);
    } else if (a == "-h" || a == "--help") {
      std::printf("usage: replay_check FILE.mcap [--config FILE]... [-p section.key=value]...\n");
      return 0;
    } else if (!a.empty() && a[0] != '-' && file.empty()) {
      file = a;
    } else {
      std::fprintf(stderr, "replay_check: unexpected argument '%s' (see --help)\n", a.c_str());
      return 2;
    }
  }
  if (file.empty()) {
    std::fprintf(stderr,
                 "usage: replay_check FILE.mcap [--config FILE]... [-p section.key=value]...\n");
    return 2;
  }
  if (configs.empty()) {
    for (const char* f : {"robot.yaml", "controllers.yaml", "jump.yaml", "recovery.yaml"}) {
      configs.push_back(std::string(ASCENTO_CONFIG_DIR) + "/" + f);
    }
  }
  std::vector<ascento::replay::CoreReport> reports;
  try {
    using namespace ascento::replay;
    const auto config = load_stack_config(configs, overrides);
    const auto rec = load_recording(file);
    reports.push_back(replay_estimator(rec, config));
    reports.push_back(replay_lqr(rec, config));
    if (!rec.jump.empty()) reports.push_back(replay_jump(rec, config));
    if (!rec.recovery.empty()) reports.push_back(replay_recovery(rec, config));
    if (!rec.command.empty()) reports.push_back(replay_supervisor(rec, config));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "replay_check: %s\n", e.what());
    return 2;
  }
  std::string out = "{\"file\": \"" + json_escape(file) + "\"";
  for (const auto& r : reports) out += ", \"" + r.core + "\": " + json(r);
  std::printf("%s}\n", out.c_str());
  bool ok = true;
  for (const auto& r : reports) {
    if (r.first_difference) {
      std::fprintf(stderr, "replay_check: %s differs: %s\n", r.core.c_str(),
                   to_string(*r.first_difference).c_str());
    }
    ok = ok && r.ok();
  }
  return ok ? 0 : 1;
}
