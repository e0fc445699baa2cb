// bench_recorder: (1) the recorder at the full stack's rates: 10 topics at 1 kHz published from
// another process for a few seconds, with lost samples (must be 0) and the recorder's CPU time;
// (2) replay into a core: Imu and StateEstimate decoded from that file into the generated types
// as fast as possible [messages/s], and the IDL-driven decoder's rate for comparison.
// Prints one JSON object. Runs on $ASCENTO_DOMAIN_ID (default 211).
#include <sys/resource.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <string>

#include "ascento/framework/cli.hpp"
#include "ascento/mcap/reader.hpp"
#include "ascento/msg/estimate.h"
#include "ascento/msg/sensors.h"
#include "ascento/record/cdr.hpp"
#include "ascento/record/raw_dds.hpp"
#include "ascento/record/replay.hpp"
#include "ascento/testing/process.hpp"
#include "ascento/topics.hpp"

namespace {

using ascento::testing::ChildProcess;

double children_cpu_s() {
  rusage u{};
  getrusage(RUSAGE_CHILDREN, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

std::string field(const std::string& text, const std::string& key) {
  const auto p = text.find("\"" + key + "\": ");
  if (p == std::string::npos) return "null";
  const auto b = p + key.size() + 4;
  return text.substr(b, text.find_first_of(",}", b) - b);
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

static int run(char** argv) {
  namespace fs = std::filesystem;
  if (!std::getenv("ASCENTO_BUILD_DIR")) {
    setenv("ASCENTO_BUILD_DIR", fs::canonical(argv[0]).parent_path().parent_path().c_str(), 1);
  }
  if (!std::getenv("ASCENTO_DOMAIN_ID")) setenv("ASCENTO_DOMAIN_ID", "211", 1);
  setenv("SKIP_DEFAULT_XML_FILE", "1", 1);
  const std::string topics =
      "imu,wheel_state,hip_state,state_estimate,ctrl/lqr,ctrl/jump,ctrl/recovery,actuator_command,"
      "setpoint,ground_truth";
  constexpr int kSeconds = 5;
  const std::string dir = ascento::testing::make_temp_dir("bench_recorder");
  const std::string file = dir + "/bench.mcap";

  const auto rec_start = std::chrono::steady_clock::now();
  auto rec = ChildProcess::spawn({ascento::testing::bin_path("ascento_recorder"), "-p",
                                  "recorder.output=" + file, "-p", "recorder.include=" + topics});
  if (!ascento::testing::wait_until(
          [&] { return rec.stdout_text().find("ready") != std::string::npos; }, 20)) {
    std::fprintf(stderr, "recorder not ready: %s\n", rec.stderr_text().c_str());
    return 1;
  }
  auto pub = ChildProcess::spawn({ascento::testing::bin_path("ascento_record_test_publisher"), "-p",
                                  "record_test_publisher.topics=" + topics, "-p",
                                  "record_test_publisher.count=" + std::to_string(kSeconds * 1000),
                                  "-p", "record_test_publisher.rate_hz=1000"});
  if (pub.wait_for_exit(kSeconds + 60) != 0) {
    std::fprintf(stderr, "publisher failed: %s\n", pub.stderr_text().c_str());
    return 1;
  }
  const double cpu_before = children_cpu_s();
  rec.send_signal(SIGINT);
  if (rec.wait_for_exit(30) != 0) {
    std::fprintf(stderr, "recorder failed: %s\n", rec.stderr_text().c_str());
    return 1;
  }
  const double recorder_cpu = children_cpu_s() - cpu_before;  // over its whole life
  const double recorder_life_s = seconds_since(rec_start);
  const std::string summary = rec.stdout_text();
  const std::string pub_out = pub.stdout_text();

  // Replay into a core: generated types, as a replay test does.
  const auto reader = ascento::mcap::Reader::open(file);
  double checksum = 0;
  std::size_t n = 0;
  auto t0 = std::chrono::steady_clock::now();
  n += ascento::record::for_each<ascento::msg::Imu>(
      reader, std::string(ascento::topics::kImu.dds_name),
      [&](const ascento::msg::Imu& m, const auto&) { checksum += m.angular_velocity_rad_s()[0]; });
  n += ascento::record::for_each<ascento::msg::StateEstimate>(
      reader, std::string(ascento::topics::kStateEstimate.dds_name),
      [&](const ascento::msg::StateEstimate& s, const auto&) { checksum += s.theta_rad(); });
  const double typed_s = seconds_since(t0);
  // The same messages through the IDL-driven decoder (what `topic echo` does).
  const auto& cat = ascento::record::TypeCatalog::embedded();
  ascento::mcap::ReadFilter f;
  f.topics = {std::string(ascento::topics::kImu.dds_name),
              std::string(ascento::topics::kStateEstimate.dds_name)};
  t0 = std::chrono::steady_clock::now();
  std::size_t dynamic_n = 0;
  auto it = reader.messages(f);
  while (const auto* m = it.next()) {
    const auto v = ascento::cdr::decode(*cat.at(m->schema->name).type, m->data);
    dynamic_n += v.size() > 0;
  }
  const double dynamic_s = seconds_since(t0);
  const auto file_bytes = fs::file_size(file);
  fs::remove_all(dir);

  std::printf(
      "{\"benchmark\": \"bench_recorder\", \"topics\": 10, \"rate_hz_per_topic\": 1000, "
      "\"seconds\": %d, \"published\": %d, \"publisher_late_max_ms\": %s, \"received\": %s, "
      "\"written\": %s, \"lost_samples\": %s, \"dds_lost\": %s, \"seq_gaps\": %s, "
      "\"queue_drops\": %s, \"queue_max_depth\": %s, \"recorder_cpu_s\": %.3f, "
      "\"recorder_cpu_percent_of_one_core\": %.1f, \"file_mb\": %.2f, \"replay_messages\": %zu, "
      "\"replay_typed_msgs_per_s\": %.0f, \"replay_idl_decoder_msgs_per_s\": %.0f, "
      "\"checksum\": %.6g}\n",
      kSeconds, kSeconds * 1000 * 10, field(pub_out, "late_max_ms").c_str(),
      field(summary, "received").c_str(), field(summary, "written").c_str(),
      field(summary, "lost_total").c_str(), field(summary, "dds_lost").c_str(),
      field(summary, "seq_gaps").c_str(), field(summary, "queue_drops").c_str(),
      field(summary, "queue_max_depth").c_str(), recorder_cpu,
      100.0 * recorder_cpu / recorder_life_s, static_cast<double>(file_bytes) / 1e6, n,
      static_cast<double>(n) / typed_s, static_cast<double>(dynamic_n) / dynamic_s, checksum);
  return field(summary, "lost_total") == "0" ? 0 : 1;
}

int main(int, char** argv) {
  return ascento::cli::guarded_main("bench_recorder", [&] { return run(argv); });
}
