// replay_check: replays a closed-loop recording into the estimator and LQR cores (no DDS) and
// compares every output with the recorded one (test/replay/README.md).
//
//   replay_check FILE.mcap [--config FILE]... [-p section.key=value]...
// Without --config: the files the recorded deployment gives both nodes, robot.yaml and
// controllers.yaml of the source tree's config folder. Prints one JSON object. Exit status 0 when
// both cores reproduce every recorded output bit for bit, 1 at the first difference (named on
// stderr), 2 for a bad command line, an unreadable or damaged file or a bad parameter.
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
                  ", \"matched\": " + std::to_string(r.matched) + ", \"first_difference\": ";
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
      (a == "-p" ? overrides : configs).push_back(argv[++i]);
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
    configs = {std::string(ASCENTO_CONFIG_DIR) + "/robot.yaml",
               std::string(ASCENTO_CONFIG_DIR) + "/controllers.yaml"};
  }
  ascento::replay::CoreReport est, lqr;
  try {
    const auto config = ascento::replay::load_stack_config(configs, overrides);
    const auto rec = ascento::replay::load_recording(file);
    est = ascento::replay::replay_estimator(rec, config);
    lqr = ascento::replay::replay_lqr(rec, config);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "replay_check: %s\n", e.what());
    return 2;
  }
  std::printf("{\"file\": \"%s\", \"estimator\": %s, \"lqr\": %s}\n", json_escape(file).c_str(),
              json(est).c_str(), json(lqr).c_str());
  for (const auto* r : {&est, &lqr}) {
    if (r->first_difference) {
      std::fprintf(stderr, "replay_check: %s differs: %s\n", r->core.c_str(),
                   to_string(*r->first_difference).c_str());
    }
  }
  return est.ok() && lqr.ok() ? 0 : 1;
}
