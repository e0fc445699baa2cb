// `ascento play FILE`: the player node behind a short command line. Options become the node's
// parameters (-p player.KEY=VALUE); the framework's own options pass through.
#include <iostream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "ascento/framework/runtime.hpp"

namespace {

const char* kSummary = "play an MCAP recording back onto DDS (and publish its clock)";

void help() {
  std::cout
      << "usage: ascento play FILE [options]\n"
      << kSummary << ".\n\n"
      << "  -r, --rate F              recorded seconds per wall second (default 1)\n"
      << "      --fast                as fast as possible (same as --rate 0)\n"
      << "  -l, --loop                start again at the end, until SIGINT\n"
      << "  -t, --topics LIST         comma-separated names or globs; default all\n"
      << "  -x, --exclude LIST        names or globs to leave out\n"
      << "      --start-offset S      skip the first S seconds of the recording\n"
      << "      --no-clock            do not publish `clock` (CLOCK_MODE_REPLAY)\n"
      << "      --wait-readers N      first wait until every topic has N readers\n"
      << "      --wait-timeout S      ... at most S seconds (default 10)\n"
      << "      --domain N            DDS domain (default $ASCENTO_DOMAIN_ID or 0)\n"
      << "Components started with --sim-time follow the published clock; when looping, the\n"
      << "clock jumps back and a SimClock ignores it until it passes the old time again.\n"
      << "Exit status: 0 done, 1 runtime error or damaged file, 2 configuration error, 64 usage.\n";
}

}  // namespace

int main(int argc, char** argv) {
  const std::map<std::string, std::string> kOptions = {{"-r", "rate"},
                                                       {"--rate", "rate"},
                                                       {"-t", "include"},
                                                       {"--topics", "include"},
                                                       {"-x", "exclude"},
                                                       {"--exclude", "exclude"},
                                                       {"--start-offset", "start_offset_s"},
                                                       {"--wait-readers", "wait_for_readers"},
                                                       {"--wait-timeout", "wait_timeout_s"}};
  // Framework options that take a value (runtime.hpp), passed through with it.
  const std::set<std::string> kFrameworkValued = {
      "--config",      "-p",         "--param", "--domain", "--qos", "--participant-profile",
      "--qos-variant", "--manifest", "--name"};
  std::vector<std::string> args = {argv[0], "--node", "player:player"};
  bool have_file = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--summary") {
      std::cout << kSummary << "\n";
      return 0;
    }
    if (a == "--help" || a == "-h") {
      help();
      return 0;
    }
    auto param = [&](const std::string& kv) {
      args.push_back("-p");
      args.push_back("player." + kv);
    };
    if (a == "--fast") {
      param("rate=0");
    } else if (a == "-l" || a == "--loop") {
      param("loop=true");
    } else if (a == "--no-clock") {
      param("publish_clock=false");
    } else if (auto it = kOptions.find(a); it != kOptions.end()) {
      if (i + 1 >= argc) {
        std::cerr << "ascento play: " << a << " needs a value (see --help)\n";
        return 64;
      }
      param(it->second + "=" + argv[++i]);
    } else if (kFrameworkValued.count(a) && i + 1 < argc) {
      args.push_back(a);
      args.push_back(argv[++i]);
    } else if (!a.empty() && a[0] != '-' && !have_file) {
      param("input=" + a);
      have_file = true;
    } else {
      args.push_back(a);
    }
  }
  if (!have_file) {
    std::cerr << "ascento play: no FILE given (see --help)\n";
    return 64;
  }
  std::vector<char*> cargs;
  for (auto& s : args) cargs.push_back(s.data());
  cargs.push_back(nullptr);
  return ascento::fw::run_main(static_cast<int>(cargs.size() - 1), cargs.data(), "player");
}
