// `ascento record`: the recorder node behind a short command line. Options become the node's
// parameters (-p recorder.KEY=VALUE); the framework's own options pass through.
#include <cstdio>
#include <cstring>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "ascento/framework/runtime.hpp"

namespace {

const char* kSummary = "record DDS topics into an MCAP file";

void help() {
  std::cout
      << "usage: ascento record [-o FILE] [-t NAMES] [-x NAMES] [options]\n"
      << kSummary << " (raw CDR payloads, schema omgidl, log time = sample stamp).\n\n"
      << "  -o, --output FILE         file to write (default recording.mcap)\n"
      << "  -t, --topics LIST         comma-separated names or globs (imu,ctrl/*); default all\n"
      << "  -x, --exclude LIST        names or globs to leave out\n"
      << "      --telemetry           also record the tm/ telemetry copies\n"
      << "      --compression C       zstd (default), lz4 or none\n"
      << "      --chunk-kb N          chunk size [KiB] (default 1024)\n"
      << "      --split-size MB       start a new file every MB MiB\n"
      << "      --split-duration S    start a new file every S seconds of log time\n"
      << "      --duration S          stop after S seconds (default: on SIGINT/SIGTERM)\n"
      << "      --queue N             samples buffered for the writer thread (default 16384)\n"
      << "      --domain N            DDS domain (default $ASCENTO_DOMAIN_ID or 0)\n"
      << "Framework options (--config, -p, --qos, --participant-profile, --name) pass through.\n"
      << "Prints \"[recorder] ready: ...\" once its readers exist, and a JSON summary at the end\n"
      << "(received, written, dds_lost, seq_gaps, queue_drops, lost_total), also stored in the\n"
      << "file's metadata record \"ascento.recorder_summary\".\n"
      << "Exit status: 0 done, 1 runtime error, 2 configuration error, 64 usage.\n";
}

}  // namespace

int main(int argc, char** argv) {
  const std::map<std::string, std::string> kOptions = {{"-o", "output"},
                                                       {"--output", "output"},
                                                       {"-t", "include"},
                                                       {"--topics", "include"},
                                                       {"-x", "exclude"},
                                                       {"--exclude", "exclude"},
                                                       {"--compression", "compression"},
                                                       {"--chunk-kb", "chunk_kb"},
                                                       {"--split-size", "split_size_mb"},
                                                       {"--split-duration", "split_duration_s"},
                                                       {"--duration", "duration_s"},
                                                       {"--queue", "queue_capacity"},
                                                       {"--ready-topics", "ready_topics"},
                                                       {"--ready-timeout", "ready_timeout_s"}};
  std::vector<std::string> args = {argv[0], "--node", "recorder:recorder"};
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
    if (a == "--telemetry") {
      args.push_back("-p");
      args.push_back("recorder.telemetry=true");
      continue;
    }
    if (auto it = kOptions.find(a); it != kOptions.end()) {
      if (i + 1 >= argc) {
        std::cerr << "ascento record: " << a << " needs a value (see --help)\n";
        return 64;
      }
      args.push_back("-p");
      args.push_back("recorder." + it->second + "=" + argv[++i]);
      continue;
    }
    args.push_back(a);
  }
  std::vector<char*> cargs;
  for (auto& s : args) cargs.push_back(s.data());
  cargs.push_back(nullptr);
  return ascento::fw::run_main(static_cast<int>(cargs.size() - 1), cargs.data(), "recorder");
}
