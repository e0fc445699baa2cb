// `ascento timeline DIR|FILE...`: where a step's wall time goes, from the traces a run's
// processes wrote with ASCENTO_TRACE=DIR (ascento/framework/trace.hpp, timeline.hpp).
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "ascento/framework/cli.hpp"
#include "ascento/framework/timeline.hpp"

namespace fs = std::filesystem;
using namespace ascento;

namespace {
const char* kSummary = "where a lockstep step's wall time goes, from a run's traces";

void help() {
  std::cout
      << "usage: ascento timeline [--json] [--chrome FILE] [--skip N] [--rows N] DIR|FILE...\n"
      << kSummary << ".\n\n"
      << "Record a run with ASCENTO_TRACE=DIR in its environment (every process of the stack\n"
      << "writes DIR/PROCESS-PID.trace at its end), for example\n"
      << "  mkdir -p /tmp/t && ASCENTO_TRACE=/tmp/t ascento scenario run test/scenarios/turn.yaml\n"
      << "  ascento timeline /tmp/t\n"
      << "then read per step: the wall time of a step (between the simulator's physics spans),\n"
      << "each node's callbacks, publishes, lock waits and spans by exclusive time, and the\n"
      << "latency of every hop (write start to the reader's take, across processes).\n\n"
      << "  --json         the summary as one JSON object instead of the table\n"
      << "  --chrome FILE  also write every event as Chrome trace-event JSON (Perfetto,\n"
      << "                 chrome://tracing)\n"
      << "  --skip N       leave out the first N steps (start-up; default 10)\n"
      << "  --rows N       rows per table (default 25)\n"
      << "Exit status: 0, 1 unreadable trace, 64 usage.\n";
}
}  // namespace

int main(int argc, char** argv) {
  return cli::guarded_main("ascento timeline", [&] {
    std::vector<std::string> paths;
    std::string chrome;
    bool as_json = false;
    long long skip = 10, rows = 25;
    cli::Parser p("ascento timeline", kSummary, help);
    p.flag({"--json"}, [&] { as_json = true; })
        .value({"--chrome"}, "FILE", [&](const std::string& v) { chrome = v; })
        .value({"--skip"}, "N",
               [&](const std::string& v) { skip = cli::to_integer(v, "--skip", 0, 1LL << 40); })
        .value({"--rows"}, "N",
               [&](const std::string& v) { rows = cli::to_integer(v, "--rows", 1, 100000); })
        .positional(
            "DIR|FILE", [&](const std::string& v) { paths.push_back(v); }, 1, 0);
    if (const int rc = p.parse(argc, argv); rc >= 0) return rc;
    std::vector<fw::trace::File> files;
    for (const auto& path : paths) {
      if (fs::is_directory(path)) {
        std::vector<std::string> found;
        for (const auto& e : fs::directory_iterator(path))
          if (e.path().extension() == ".trace") found.push_back(e.path().string());
        if (found.empty()) {
          std::cerr << "ascento timeline: " << path << ": no .trace files (was ASCENTO_TRACE set "
                    << "to it for the run?)\n";
          return 1;
        }
        std::sort(found.begin(), found.end());
        for (const auto& f : found) files.push_back(fw::trace::read(f));
      } else {
        files.push_back(fw::trace::read(path));
      }
    }
    const auto summary = fw::timeline::analyse(files, static_cast<std::size_t>(skip));
    if (as_json)
      std::cout << fw::timeline::json(summary) << "\n";
    else
      std::cout << fw::timeline::text(summary, static_cast<std::size_t>(rows));
    if (!chrome.empty()) {
      std::ofstream out(chrome);
      out << fw::timeline::chrome_trace(files);
      if (!out) {
        std::cerr << "ascento timeline: cannot write " << chrome << "\n";
        return 1;
      }
    }
    return 0;
  });
}
