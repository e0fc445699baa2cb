// `ascento play FILE`: the player node behind a short command line. Options become the node's
// parameters (-p player.KEY=VALUE); the framework's own options pass through.
#include <iostream>
#include <string>
#include <vector>

#include "ascento/framework/cli.hpp"
#include "ascento/framework/runtime.hpp"

namespace {

const char* kSummary = "play an MCAP recording back onto DDS (and publish its clock)";

void help() {
  std::cout << R"(usage: ascento play FILE [options]
)" << kSummary
            << R"(.

  -r, --rate F              recorded seconds per wall second (default 1)
      --fast                as fast as possible (same as --rate 0)
  -l, --loop                start again at the end, until SIGINT
  -t, --topics LIST         comma-separated names or globs; default all
  -x, --exclude LIST        names or globs to leave out
      --start-offset S      skip the first S seconds of the recording
      --no-clock            do not publish `clock` (CLOCK_MODE_REPLAY)
      --wait-readers N      first wait until every topic has N readers
      --wait-timeout S      ... at most S seconds (default 10)
      --domain N            DDS domain (default $ASCENTO_DOMAIN_ID or 0)
Components started with --sim-time follow the published clock; when looping, the
clock jumps back and a SimClock ignores it until it passes the old time again.
Exit status: 0 done, 1 runtime error or damaged file, 2 configuration error, 64 usage.
)";
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args = {argv[0], "--node", "player:player"};
  auto param = [&](const std::string& kv) {
    args.emplace_back("-p");
    args.push_back("player." + kv);
  };
  auto to_param = [&](const char* key) {
    return [&param, key](const std::string& v) { param(std::string(key) + "=" + v); };
  };
  ascento::cli::Parser cli("ascento play", kSummary, help);
  cli.flag({"--fast"}, [&] { param("rate=0"); })
      .flag({"-l", "--loop"}, [&] { param("loop=true"); })
      .flag({"--no-clock"}, [&] { param("publish_clock=false"); })
      .value({"-r", "--rate"}, "F", to_param("rate"))
      .value({"-t", "--topics"}, "LIST", to_param("include"))
      .value({"-x", "--exclude"}, "LIST", to_param("exclude"))
      .value({"--start-offset"}, "S", to_param("start_offset_s"))
      .value({"--wait-readers"}, "N", to_param("wait_for_readers"))
      .value({"--wait-timeout"}, "S", to_param("wait_timeout_s"))
      .positional("FILE", to_param("input"))
      .pass_through([&](const std::string& a) { args.push_back(a); },
                    ascento::fw::options_with_value());
  if (const int rc = cli.parse(argc, argv); rc >= 0) return rc;
  auto cargs = ascento::cli::c_argv(args);
  return ascento::fw::run_main(static_cast<int>(cargs.size() - 1), cargs.data(), "player");
}
