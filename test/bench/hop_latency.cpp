// Hop latency through the framework beside raw Fast DDS and Cyclone DDS, in one run on one machine:
// two-process ping-pong round trips, Imu out and StateEstimate back, p50 / p99 / max.
// The configurations are interleaved over several rounds (so a burst of load hits all of them
// alike) and each figure is the median over the rounds. Prints one JSON object.
//
//   bench_hop_latency [round_trips per run, default 5000] [rounds, default 3]
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "ascento/testing/process.hpp"

using ascento::testing::bin_path;
using ascento::testing::ChildProcess;

namespace {

struct Figures {
  double p50 = NAN, p99 = NAN, max = NAN;
};

double field(const std::string& text, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(text, m, std::regex("\"" + key + "\": ([-0-9.]+)"))) return NAN;
  return std::stod(m[1]);
}

struct Config {
  std::string name;
  std::string description;
  // framework: env for ascento_ping/pong; raw: participant/writer/reader profiles; cyclone.
  enum Kind { kFramework, kRaw, kCyclone } kind;
  std::vector<std::string> env;
  std::vector<std::string> profiles;
};

int g_domain = 0;

Figures run(const Config& c, int count) {
  const int warmup = std::max(100, count / 20);
  const std::string domain = std::to_string(g_domain);
  const std::string xml = ascento::testing::source_path("config/dds_profiles.xml");
  std::optional<ChildProcess> pong;
  std::vector<std::string> ping_argv;
  switch (c.kind) {
    case Config::kFramework:
      pong = ChildProcess::spawn({bin_path("ascento_pong"), "--domain", domain}, c.env);
      ping_argv = {bin_path("ascento_ping"),
                   "--domain",
                   domain,
                   "-p",
                   "ping.count=" + std::to_string(count),
                   "-p",
                   "ping.warmup=" + std::to_string(warmup)};
      break;
    case Config::kRaw:
      pong = ChildProcess::spawn(
          {std::string(std::getenv("ASCENTO_BUILD_DIR")) + "/bench/bench_raw_pingpong", "pong",
           domain, xml, c.profiles[0], c.profiles[1], c.profiles[2]});
      ping_argv = {std::string(std::getenv("ASCENTO_BUILD_DIR")) + "/bench/bench_raw_pingpong",
                   "ping",
                   domain,
                   xml,
                   c.profiles[0],
                   c.profiles[1],
                   c.profiles[2],
                   std::to_string(count),
                   std::to_string(warmup)};
      break;
    case Config::kCyclone: {
      pong = ChildProcess::spawn({"/usr/bin/ddsperf", "-i", domain, "-T", "OU", "pong"});
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
      // ddsperf runs for a duration and prints statistics once a second; 3 s, the last line.
      auto ping =
          ChildProcess::spawn({"/usr/bin/ddsperf", "-i", domain, "-T", "OU", "-D", "4", "ping"});
      ping.wait_for_exit(30);
      pong->send_signal(SIGINT);
      pong->wait_for_exit(5);
      const std::string out = ping.stdout_text();
      std::smatch m;
      Figures f;
      const std::regex re(R"(50% ([0-9.]+)us 90% [0-9.]+us 99% ([0-9.]+)us max ([0-9.]+)us)");
      for (auto it = std::sregex_iterator(out.begin(), out.end(), re); it != std::sregex_iterator();
           ++it) {
        f = {std::stod((*it)[1]), std::stod((*it)[2]), std::stod((*it)[3])};
      }
      return f;
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  auto ping = ChildProcess::spawn(ping_argv, c.env);
  ping.wait_for_exit(120);
  pong->send_signal(SIGINT);
  pong->wait_for_exit(10);
  const std::string out = ping.stdout_text();
  return {field(out, "rtt_p50_us"), field(out, "rtt_p99_us"), field(out, "rtt_max_us")};
}

double median(std::vector<double> v) {
  std::erase_if(v, [](double x) { return std::isnan(x); });
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  const int count = argc > 1 ? std::atoi(argv[1]) : 5000;
  const int rounds = argc > 2 ? std::atoi(argv[2]) : 3;
  const char* d = std::getenv("ASCENTO_DOMAIN_ID");
  g_domain = d ? std::atoi(d) : 150;
  const bool have_cyclone = access("/usr/bin/ddsperf", X_OK) == 0;

  std::vector<Config> configs = {
      {"framework", "framework, default profiles (UDPv4, best effort)", Config::kFramework, {}, {}},
      {"raw_fastdds",
       "raw Fast DDS, same profiles",
       Config::kRaw,
       {},
       {"ascento.participant", "control.writer", "control.reader"}},
      {"framework_shm",
       "framework, shared-memory transport",
       Config::kFramework,
       {"ASCENTO_PARTICIPANT_PROFILE=ascento.participant.shm"},
       {}},
      {"raw_fastdds_shm",
       "raw Fast DDS, shared-memory transport",
       Config::kRaw,
       {},
       {"ascento.participant.shm", "control.writer", "control.reader"}},
      {"framework_datasharing",
       "framework, data-sharing",
       Config::kFramework,
       {"ASCENTO_PARTICIPANT_PROFILE=ascento.participant.shm", "ASCENTO_QOS_VARIANT=ds"},
       {}},
      {"framework_reliable",
       "framework, reliable control path",
       Config::kFramework,
       {"ASCENTO_QOS_VARIANT=reliable"},
       {}},
      {"raw_fastdds_reliable",
       "raw Fast DDS, reliable",
       Config::kRaw,
       {},
       {"ascento.participant", "control.reliable.writer", "control.reliable.reader"}},
  };
  if (have_cyclone)
    configs.push_back(
        {"cyclone_ddsperf", "Cyclone DDS ddsperf -T OU ping/pong", Config::kCyclone, {}, {}});
  // DDS Security (authenticated, access-controlled, discovery encrypted): the data encrypted
  // (AES-GCM, as the stack's commands always are), or access control alone. Both with
  // credentials made here by `ascento security init`.
  const std::string tmp = ascento::testing::make_temp_dir("hop-security");
  for (const char* protection : {"encrypt", "none"}) {
    const std::string dir = tmp + "/" + protection;
    auto init = ChildProcess::spawn({bin_path("ascento"), "security", "init", dir, "--identity",
                                     "bench", "--days", "1", "--data-protection", protection});
    if (init.wait_for_exit(60).value_or(-1) != 0) {
      std::fprintf(stderr, "ascento security init failed: %s\n", init.stderr_text().c_str());
      return 1;
    }
    configs.push_back({std::string("framework_secure_") + protection,
                       std::string("framework, DDS Security, data protection ") + protection,
                       Config::kFramework,
                       {"ASCENTO_SECURITY_DIR=" + dir, "ASCENTO_SECURITY_IDENTITY=bench"},
                       {}});
  }

  std::map<std::string, std::vector<Figures>> results;
  for (int r = 0; r < rounds; ++r) {
    for (const auto& c : configs) {
      results[c.name].push_back(run(c, count));
      std::fprintf(stderr, "round %d %-22s p50 %7.1f us  p99 %7.1f us\n", r + 1, c.name.c_str(),
                   results[c.name].back().p50, results[c.name].back().p99);
    }
  }
  std::printf("{\"benchmark\": \"hop_latency\", \"round_trips_per_run\": %d, \"rounds\": %d", count,
              rounds);
  std::map<std::string, Figures> med;
  for (const auto& c : configs) {
    std::vector<double> a, b, m;
    for (const auto& f : results[c.name]) {
      a.push_back(f.p50);
      b.push_back(f.p99);
      m.push_back(f.max);
    }
    med[c.name] = {median(a), median(b), median(m)};
    std::printf(", \"%s_rtt_p50_us\": %.2f, \"%s_rtt_p99_us\": %.2f, \"%s_rtt_max_us\": %.2f",
                c.name.c_str(), med[c.name].p50, c.name.c_str(), med[c.name].p99, c.name.c_str(),
                med[c.name].max);
  }
  std::printf(", \"framework_over_raw_p50\": %.3f, \"framework_over_raw_p99\": %.3f",
              med["framework"].p50 / med["raw_fastdds"].p50,
              med["framework"].p99 / med["raw_fastdds"].p99);
  std::printf(
      ", \"secure_encrypt_over_framework_p50\": %.3f, "
      "\"secure_encrypt_over_framework_p99\": %.3f, \"secure_none_over_framework_p50\": %.3f",
      med["framework_secure_encrypt"].p50 / med["framework"].p50,
      med["framework_secure_encrypt"].p99 / med["framework"].p99,
      med["framework_secure_none"].p50 / med["framework"].p50);
  if (have_cyclone) {
    std::printf(", \"framework_over_cyclone_p50\": %.3f",
                med["framework"].p50 / med["cyclone_ddsperf"].p50);
  }
  std::printf("}\n");
  return 0;
}
