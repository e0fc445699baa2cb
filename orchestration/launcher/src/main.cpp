// ascento launch: runs a deployment file (see deployment.hpp).
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "ascento/framework/cli.hpp"
#include "ascento/launch/launcher.hpp"
#include "ascento/launch/systemd.hpp"

namespace fs = std::filesystem;
using namespace ascento::launch;

namespace {
void usage() {
  std::cout << R"(usage: ascento launch FILE.yaml [options]
Starts the deployment's processes in order, waits for each to be ready (heartbeats), prefixes
their output with their names and keeps a log per process, respawns per policy, and shuts all
down on SIGINT/SIGTERM (SIGINT, SIGTERM, then SIGKILL) with no orphans.

  --domain N           DDS domain (default: the file's, then $ASCENTO_DOMAIN_ID, then 0)
  --host NAME          start only the processes of host NAME (and those without a host)
  --log-dir DIR        per-process logs (default: log/<deployment name>)
  -p deployment.K=V    override a value of the file
  --quiet              do not echo the processes' output
  --print              print the start order and command lines, start nothing
  --systemd-units DIR  write systemd units for the deployment into DIR, start nothing
Exit status: 0 after a signal or a clean end, a process's status when it ended the deployment
with one, 1 after a fatal failure, 2 for a bad deployment file.
)";
}

}  // namespace

int main(int argc, char** argv) {
  std::string file, log_dir, host, units_dir;
  std::vector<std::string> overrides;
  int domain = -1;
  bool print = false, quiet = false;
  ascento::cli::Parser cli("ascento launch",
                           "run a deployment: processes, readiness, respawn, logs, clean shutdown",
                           usage);
  cli.value({"--domain"}, "N",
            [&](const std::string& v) {
              domain = static_cast<int>(ascento::cli::to_integer(v, "--domain", 0, 232));
            })
      .value({"--host"}, "NAME", [&](const std::string& v) { host = v; })
      .value({"--log-dir"}, "DIR", [&](const std::string& v) { log_dir = v; })
      .value({"-p"}, "deployment.K=V", [&](const std::string& v) { overrides.push_back(v); })
      .flag({"--quiet"}, [&] { quiet = true; })
      .flag({"--print"}, [&] { print = true; })
      .value({"--systemd-units"}, "DIR", [&](const std::string& v) { units_dir = v; })
      .positional("deployment file", [&](const std::string& v) { file = v; });
  if (const int rc = cli.parse(argc, argv); rc >= 0) return rc;
  const std::string bin = ascento::cli::executable_dir();
  // The repository root: $ASCENTO_SOURCE_DIR, else the source tree this build came from.
  const char* src = std::getenv("ASCENTO_SOURCE_DIR");
  const std::string root = src && *src ? src : ASCENTO_SOURCE_ROOT;
  Deployment d;
  try {
    d = load_deployment(file, root, overrides);
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  for (const auto& p : d.processes) {
    const auto argv0 = command_line(p, bin)[0];
    if ((p.host.empty() || host.empty() || p.host == host) && access(argv0.c_str(), X_OK) != 0) {
      std::cerr << p.location << ": deployment.processes[" << (&p - d.processes.data())
                << "]: no such executable " << argv0 << " (process " << p.name << ")\n";
      return 2;
    }
  }
  if (print) {
    for (const auto& p : d.processes) {
      std::cout << p.name << ":";
      for (const auto& a : command_line(p, bin)) std::cout << " " << a;
      std::cout << "\n";
    }
    return 0;
  }
  if (!units_dir.empty()) {
    try {
      for (const auto& f : write_systemd_units(d, bin, units_dir)) std::cout << f << "\n";
    } catch (const std::exception& e) {
      std::cerr << "ascento launch: " << e.what() << "\n";
      return 1;
    }
    return 0;
  }
  LaunchOptions o;
  o.bin_dir = bin;
  o.log_dir = log_dir.empty() ? "log/" + d.name : log_dir;
  o.domain = domain;
  o.host = host;
  o.quiet = quiet;
  fs::create_directories(o.log_dir);
  if (d.discovery.mode != DiscoveryMode::kMulticast) {
    o.qos_file =
        write_discovery_profiles(d, fs::absolute(o.log_dir).string() + "/dds_profiles.xml");
    d.participant_profile = "ascento.deployment";
  }
  try {
    return run_deployment(d, o);
  } catch (const std::exception& e) {
    std::cerr << "ascento launch: " << e.what() << "\n";
    return 1;
  }
}
