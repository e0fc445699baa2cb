// `ascento record`: the recorder node behind a short command line. Options become the node's
// parameters (-p recorder.KEY=VALUE); the framework's own options pass through.
#include <iostream>
#include <string>
#include <vector>

#include "ascento/framework/cli.hpp"
#include "ascento/framework/runtime.hpp"

namespace {

const char* kSummary = "record DDS topics into an MCAP file";

void help() {
  std::cout << R"(usage: ascento record [-o FILE] [-t NAMES] [-x NAMES] [options]
)" << kSummary
            << R"( (raw CDR payloads, schema omgidl, log time = sample stamp).

  -o, --output FILE         file to write (default recording.mcap)
  -t, --topics LIST         comma-separated names or globs (imu,ctrl/*); default all
  -x, --exclude LIST        names or globs to leave out
      --telemetry           also record the tm/ telemetry copies
      --compression C       zstd (default), lz4 or none
      --chunk-kb N          chunk size [KiB] (default 1024)
      --split-size MB       start a new file every MB MiB
      --split-duration S    start a new file every S seconds of log time
      --duration S          stop after S seconds (default: on SIGINT/SIGTERM)
      --queue N             samples buffered for the writer thread (default 16384)
      --domain N            DDS domain (default $ASCENTO_DOMAIN_ID or 0)
Framework options (--config, -p, --qos, --participant-profile, --name) pass through.
Prints "[recorder] ready: ..." once its readers exist, and a JSON summary at the end
(received, written, dds_lost, seq_gaps, queue_drops, lost_total), also stored in the
file's metadata record "ascento.recorder_summary".
Exit status: 0 done, 1 runtime error, 2 configuration error, 64 usage.
)";
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args = {argv[0], "--node", "recorder:recorder"};
  auto to_param = [&](const char* key) {
    return [&args, key](const std::string& v) {
      args.emplace_back("-p");
      args.push_back(std::string("recorder.") + key + "=" + v);
    };
  };
  ascento::cli::Parser cli("ascento record", kSummary, help);
  cli.flag({"--telemetry"}, [&] { to_param("telemetry")("true"); })
      .value({"-o", "--output"}, "FILE", to_param("output"))
      .value({"-t", "--topics"}, "LIST", to_param("include"))
      .value({"-x", "--exclude"}, "LIST", to_param("exclude"))
      .value({"--compression"}, "zstd|lz4|none", to_param("compression"))
      .value({"--chunk-kb"}, "N", to_param("chunk_kb"))
      .value({"--split-size"}, "MB", to_param("split_size_mb"))
      .value({"--split-duration"}, "S", to_param("split_duration_s"))
      .value({"--duration"}, "S", to_param("duration_s"))
      .value({"--queue"}, "N", to_param("queue_capacity"))
      .value({"--ready-topics"}, "LIST", to_param("ready_topics"))
      .value({"--ready-timeout"}, "S", to_param("ready_timeout_s"))
      .pass_through([&](const std::string& a) { args.push_back(a); },
                    ascento::fw::options_with_value());
  if (const int rc = cli.parse(argc, argv); rc >= 0) return rc;
  auto cargs = ascento::cli::c_argv(args);
  return ascento::fw::run_main(static_cast<int>(cargs.size() - 1), cargs.data(), "recorder");
}
