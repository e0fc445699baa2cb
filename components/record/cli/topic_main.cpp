// `ascento topic list | echo NAME | hz NAME | pub NAME YAML`: look at and talk to the stack's
// topics without knowing their types at compile time. Samples travel as raw CDR (RawType) and
// are decoded and encoded from the embedded IDL text (idl.hpp, cdr.hpp).
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>

#include <climits>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <deque>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "ascento/framework/cli.hpp"
#include "ascento/framework/context.hpp"
#include "ascento/framework/node.hpp"
#include "ascento/record/cdr.hpp"
#include "ascento/record/raw_dds.hpp"
#include "ascento/record/replay.hpp"

namespace {

namespace fdds = eprosima::fastdds::dds;
namespace fw = ascento::fw;
namespace cli = ascento::cli;
using ascento::record::RawSample;
using ascento::record::RawType;
using ascento::record::TypeCatalog;

const char* kSummary = "list, echo, measure and publish DDS topics (decoded from the IDL)";

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

void help() {
  std::cout
      << "usage: ascento topic list [--wait S]\n"
      << "       ascento topic echo NAME [--count N] [--timeout S]\n"
      << "       ascento topic hz NAME [--window N] [--count N] [--timeout S]\n"
      << "       ascento topic pub NAME YAML [--rate HZ] [--count N] [--wait-readers N]\n"
      << "       ascento topic latency [--wait S]\n"
      << kSummary << ".\n\n"
      << "NAME is a manifest name (imu, ctrl/lqr) or a DDS name (rt/imu, tm/imu).\n"
      << "  list   manifest topics (type, rate, QoS) with the writers and readers DDS discovery\n"
      << "         sees on each within --wait seconds (default 1.5), then topics seen that are\n"
      << "         not in the manifest\n"
      << "  echo   print samples as YAML documents; --count N stops after N\n"
      << "  hz     reception rate [Hz] with min/max/std of the period [ms], every second over the\n"
      << "         last --window samples (default 1000), and the rate of the samples' header\n"
      << "         stamps; --count N stops after N samples\n"
      << "  pub    encode YAML ('{angular_velocity_rad_s: [0, 0, 1]}'; missing members are 0,\n"
      << "         header.stamp_ns defaults to CLOCK_MONOTONIC, header.seq counts from 0 or the "
         "value given) and publish\n"
      << "         (with --rate, sample i is stamped stamp + i/HZ: its due time)\n"
      << "         once, or --rate HZ for --count N samples (0: until SIGINT); first waits up to\n"
      << "         --wait-timeout S (default 5) for --wait-readers readers (default 1)\n"
      << "  latency  the latency histograms every node's heartbeat carries (since its\n"
      << "         activation): its loop callback's run time, and per subscription the delivery\n"
      << "         from the writer's write() to the callback's start (DDS source timestamp, "
         "system\n"
      << "         clock); the last heartbeat of each node heard within --wait S (default 1.5)\n"
      << "Common: --domain N, --qos FILE, --participant-profile P, --timeout S (echo/hz: give up\n"
      << "after S s without a sample, exit 1).\n"
      << "Exit status: 0 ok, 1 runtime error or time-out, 64 usage.\n";
}

struct Options {
  std::string command, name, yaml;
  cli::DdsOptions dds;
  double wait_s = 1.5, timeout_s = 0, rate_hz = 0;
  long count = -1;
  int window = 1000, wait_readers = 1;
  double wait_readers_s = 5;
  double listen_s = 0;  // take_samples stops after this long (0: no limit)
};

// Reads the command line into `o`; -1 to go on, else the exit status (cli::Parser::parse).
int parse(int argc, char** argv, Options& o) {
  std::vector<std::string> positional;
  auto number = [](const std::string& v, const char* option) {
    const double d = cli::to_number(v, option);
    if (d < 0) throw std::invalid_argument(std::string(option) + " '" + v + "': expected >= 0");
    return d;
  };
  cli::Parser p("ascento topic", kSummary, help);
  p.dds_options(o.dds)
      .value({"--wait"}, "S", [&](const std::string& v) { o.wait_s = number(v, "--wait"); })
      .value({"--timeout"}, "S",
             [&](const std::string& v) { o.timeout_s = number(v, "--timeout"); })
      .value({"-r", "--rate"}, "HZ", [&](const std::string& v) { o.rate_hz = number(v, "--rate"); })
      .value({"-n", "--count"}, "N",
             [&](const std::string& v) { o.count = cli::to_integer(v, "--count", 0, LONG_MAX); })
      .value({"--window"}, "N",
             [&](const std::string& v) {
               o.window = static_cast<int>(cli::to_integer(v, "--window", 2, 1'000'000));
             })
      .value({"--wait-readers"}, "N",
             [&](const std::string& v) {
               o.wait_readers = static_cast<int>(cli::to_integer(v, "--wait-readers", 0, 1000));
             })
      .value({"--wait-timeout"}, "S",
             [&](const std::string& v) { o.wait_readers_s = number(v, "--wait-timeout"); })
      .positional(
          "command (list, echo, hz, pub, latency)",
          [&](const std::string& v) { positional.push_back(v); }, 1, 3);
  if (const int rc = p.parse(argc, argv); rc >= 0) return rc;
  o.command = positional[0];
  if (o.command == "list" || o.command == "latency") {
    if (positional.size() != 1) return p.usage_error(o.command + " takes no argument");
  } else if (o.command == "echo" || o.command == "hz") {
    if (positional.size() != 2) return p.usage_error(o.command + " takes one topic NAME");
    o.name = positional[1];
  } else if (o.command == "pub") {
    if (positional.size() != 3) return p.usage_error("pub takes a topic NAME and a YAML value");
    o.name = positional[1];
    o.yaml = positional[2];
  } else {
    return p.usage_error("unknown command '" + o.command + "'");
  }
  return -1;
}

// The manifest topic and wire name for NAME.
struct Resolved {
  const fw::TopicInfo* info = nullptr;
  std::string dds_name, family;
  const TypeCatalog::Entry* entry = nullptr;
};

Resolved resolve(const fw::TopicManifest& m, const std::string& name) {
  Resolved r;
  r.info = m.find(name);
  if (r.info) {
    r.dds_name = r.info->dds_name;
  } else {
    r.info = m.find_dds(name);
    r.dds_name = name;
  }
  if (!r.info) {
    std::string names;
    for (const auto& t : m.topics()) names += (names.empty() ? "" : ", ") + t.name;
    throw std::invalid_argument("unknown topic '" + name + "' (manifest topics: " + names + ")");
  }
  r.family = r.dds_name == r.info->telemetry_dds_name ? "telemetry" : r.info->qos;
  r.entry = &TypeCatalog::embedded().at(r.info->type);
  return r;
}

fdds::Topic* raw_topic(fw::Context& ctx, const Resolved& r) {
  return ctx.topic(r.dds_name,
                   fdds::TypeSupport(new RawType(r.info->dds_type, r.entry->max_payload)));
}

// Calls `fn(sample, reception_ns)` for every sample until it returns false, a signal, --count
// or --timeout without any sample.
template <class Fn>
int take_samples(fw::Context& ctx, const Options& o, const Resolved& r, Fn fn) {
  struct Listener : fdds::DataReaderListener {
    std::mutex m;
    RawSample s;
    Fn* fn = nullptr;
    std::atomic<long> n{0};
    std::atomic<bool> done{false};
    long limit = -1;
    void on_data_available(fdds::DataReader* reader) override {
      std::lock_guard<std::mutex> l(m);
      fdds::SampleInfo info;
      while (!done && reader->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        const long k = n.fetch_add(1) + 1;
        if (!(*fn)(s, fw::monotonic_ns()) || (limit >= 0 && k >= limit)) done = true;
      }
    }
  } listener;
  listener.fn = &fn;
  listener.limit = o.count > 0 ? o.count : -1;
  fdds::Subscriber* sub = ctx.participant()->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  fdds::DataReader* reader =
      sub->create_datareader_with_profile(raw_topic(ctx, r), ctx.reader_profile(r.family),
                                          &listener, fdds::StatusMask::data_available());
  if (!reader) throw std::runtime_error("could not create a reader on " + r.dds_name);
  const std::int64_t start = fw::monotonic_ns();
  int rc = 0;
  while (!g_stop.load() && !listener.done.load()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (o.listen_s > 0 && fw::monotonic_ns() - start > static_cast<std::int64_t>(o.listen_s * 1e9))
      break;
    if (o.timeout_s > 0 && listener.n.load() == 0 &&
        fw::monotonic_ns() - start > static_cast<std::int64_t>(o.timeout_s * 1e9)) {
      std::cerr << "ascento topic: no sample on " << r.dds_name << " within " << o.timeout_s
                << " s\n";
      rc = 1;
      break;
    }
  }
  listener.done = true;
  sub->delete_datareader(reader);
  ctx.participant()->delete_subscriber(sub);
  return rc;
}

int echo(fw::Context& ctx, const Options& o) {
  const Resolved r = resolve(ctx.manifest(), o.name);
  return take_samples(ctx, o, r, [&](const RawSample& s, std::int64_t) {
    try {
      std::cout << "---\n"
                << ascento::cdr::to_yaml_text(ascento::cdr::decode(*r.entry->type, s.bytes))
                << "\n";
    } catch (const ascento::cdr::CdrError& e) {
      std::cout << "--- # undecodable sample (" << s.bytes.size() << " bytes): " << e.what()
                << "\n";
    }
    std::cout.flush();
    return true;
  });
}

// Mean period of the differences of `t` [ns], with min, max and standard deviation [ms].
struct PeriodStats {
  double mean_ms = 0, min_ms = 0, max_ms = 0, sd_ms = 0;
};
PeriodStats period_stats(const std::deque<std::int64_t>& t) {
  PeriodStats s;
  const std::size_t n = t.size() - 1;
  s.min_ms = s.max_ms = static_cast<double>(t[1] - t[0]) * 1e-6;
  for (std::size_t i = 1; i < t.size(); ++i) {
    const double p = static_cast<double>(t[i] - t[i - 1]) * 1e-6;
    s.mean_ms += p;
    s.min_ms = std::min(s.min_ms, p);
    s.max_ms = std::max(s.max_ms, p);
  }
  s.mean_ms /= static_cast<double>(n);
  double var = 0;
  for (std::size_t i = 1; i < t.size(); ++i) {
    const double p = static_cast<double>(t[i] - t[i - 1]) * 1e-6;
    var += (p - s.mean_ms) * (p - s.mean_ms);
  }
  s.sd_ms = std::sqrt(var / static_cast<double>(n));
  return s;
}

// The reception rate (wall clock of this process) and the rate of the samples' own stamps
// (header.stamp_ns: sim time in a simulation, the sender's schedule for `topic pub --rate`).
int hz(fw::Context& ctx, const Options& o) {
  const Resolved r = resolve(ctx.manifest(), o.name);
  std::mutex m;
  std::deque<std::int64_t> times, stamps;
  std::int64_t last_print = fw::monotonic_ns();
  auto report = [&](bool final_line) {
    if (times.size() < 2) return;
    const PeriodStats rx = period_stats(times);
    std::printf(
        "%saverage rate: %.3f Hz  min: %.3f ms  max: %.3f ms  std dev: %.3f ms  window: %zu",
        final_line ? "final " : "", 1e3 / rx.mean_ms, rx.min_ms, rx.max_ms, rx.sd_ms, times.size());
    if (stamps.size() == times.size() && stamps.back() > stamps.front()) {
      std::printf("  stamp rate: %.3f Hz", 1e3 / period_stats(stamps).mean_ms);
    }
    std::printf("\n");
    std::fflush(stdout);
  };
  const int rc = take_samples(ctx, o, r, [&](const RawSample& s, std::int64_t t) {
    std::lock_guard<std::mutex> l(m);
    times.push_back(t);
    const auto h = ascento::cdr::read_header(s.bytes);
    if (h) stamps.push_back(h->stamp_ns);
    if (static_cast<int>(times.size()) > o.window) times.pop_front();
    if (static_cast<int>(stamps.size()) > o.window) stamps.pop_front();
    if (t - last_print > 1'000'000'000) {
      report(false);
      last_print = t;
    }
    return true;
  });
  std::lock_guard<std::mutex> l(m);
  report(true);
  return rc;
}

int pub(fw::Context& ctx, const Options& o) {
  const Resolved r = resolve(ctx.manifest(), o.name);
  YAML::Node value;
  try {
    value = YAML::Load(o.yaml);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument("YAML value: " + std::string(e.what()));
  }
  if (value.IsNull()) value = YAML::Node(YAML::NodeType::Map);
  // Encode once up front so a bad value fails before anything is published.
  (void)ascento::cdr::encode(*r.entry->type, value);
  const bool own_stamp = !(value["header"] && value["header"]["stamp_ns"]);
  std::uint64_t first_seq = 0;
  if (value["header"] && value["header"]["seq"])
    first_seq = value["header"]["seq"].as<std::uint32_t>();
  fdds::Publisher* publisher = ctx.participant()->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  fdds::DataWriter* writer =
      publisher->create_datawriter_with_profile(raw_topic(ctx, r), ctx.writer_profile(r.family));
  if (!writer) throw std::runtime_error("could not create a writer on " + r.dds_name);
  const std::int64_t wait_end =
      fw::monotonic_ns() + static_cast<std::int64_t>(o.wait_readers_s * 1e9);
  while (o.wait_readers > 0 && !g_stop.load() && fw::monotonic_ns() < wait_end) {
    fdds::PublicationMatchedStatus st;
    writer->get_publication_matched_status(st);
    if (st.current_count >= o.wait_readers) {
      // The writer sees the match first; give the reader's side a moment.
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (o.wait_readers > 0) {
    fdds::PublicationMatchedStatus st;
    writer->get_publication_matched_status(st);
    if (st.current_count < o.wait_readers) {
      std::cerr << "ascento topic: " << st.current_count << " of " << o.wait_readers
                << " reader(s) matched after " << o.wait_readers_s
                << " s; publishing anyway (samples may reach nobody)\n";
    }
  }
  const long count = o.rate_hz > 0 ? (o.count > 0 ? o.count : -1) : 1;  // -1: until SIGINT
  const auto period = o.rate_hz > 0 ? static_cast<std::int64_t>(1e9 / o.rate_hz) : 0;
  const std::int64_t start = fw::monotonic_ns();
  // Sample i is stamped with its due time: a stamp given in the YAML, or the start, plus i
  // periods; the stamps say the rate exactly whatever the scheduler did.
  const std::int64_t first_stamp =
      own_stamp ? start : static_cast<std::int64_t>(value["header"]["stamp_ns"].as<long long>());
  std::int64_t next = start;
  const std::uint32_t source = fw::source_id_of("ascento-topic");
  RawSample s;
  long sent = 0;
  for (long i = 0; (count < 0 || i < count) && !g_stop.load(); ++i) {
    YAML::Node v = YAML::Clone(value);
    v["header"]["stamp_ns"] = static_cast<long long>(first_stamp + i * period);
    // header.seq counts per sample, from the value given (a gap can be staged on purpose).
    v["header"]["seq"] = static_cast<unsigned>(first_seq + static_cast<std::uint64_t>(i));
    if (!(value["header"] && value["header"]["source_id"])) v["header"]["source_id"] = source;
    s.bytes = ascento::cdr::encode(*r.entry->type, v);
    if (writer->write(&s)) ++sent;
    next += period;
    if (period > 0)
      std::this_thread::sleep_for(std::chrono::nanoseconds(next - fw::monotonic_ns()));
  }
  std::cerr << "ascento topic: published " << sent << " sample(s) on " << r.dds_name << "\n";
  // Reliable topics: wait until matched readers acknowledged; best effort: let the sample leave.
  writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  publisher->delete_datawriter(writer);
  ctx.participant()->delete_publisher(publisher);
  return 0;
}

struct DiscoveryListener : fdds::DomainParticipantListener {
  std::mutex m;
  std::map<std::string, std::set<std::string>> writers, readers;  // topic -> GUIDs
  std::map<std::string, std::string> types;
  static std::string guid(const eprosima::fastrtps::rtps::GUID_t& g) {
    std::ostringstream s;
    s << g;
    return s.str();
  }
  void on_publisher_discovery(fdds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    std::lock_guard<std::mutex> l(m);
    const std::string topic = info.info.topicName().to_string();
    types[topic] = info.info.typeName().to_string();
    using S = eprosima::fastrtps::rtps::WriterDiscoveryInfo;
    if (info.status == S::DISCOVERED_WRITER) writers[topic].insert(guid(info.info.guid()));
    if (info.status == S::REMOVED_WRITER) {
      writers[topic].erase(guid(info.info.guid()));
    }
  }
  void on_subscriber_discovery(fdds::DomainParticipant*,
                               eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override {
    std::lock_guard<std::mutex> l(m);
    const std::string topic = info.info.topicName().to_string();
    types[topic] = info.info.typeName().to_string();
    using S = eprosima::fastrtps::rtps::ReaderDiscoveryInfo;
    if (info.status == S::DISCOVERED_READER) readers[topic].insert(guid(info.info.guid()));
    if (info.status == S::REMOVED_READER) {
      readers[topic].erase(guid(info.info.guid()));
    }
  }
};

int list(fw::Context& ctx, const Options& o) {
  DiscoveryListener listener;
  // A participant of its own, so the listener is in place before discovery starts.
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipant* p = factory->create_participant_with_profile(
      ctx.participant()->get_domain_id(), o.dds.participant_profile, &listener,
      fdds::StatusMask::all());
  if (!p) throw std::runtime_error("could not create a discovery participant");
  const std::int64_t end = fw::monotonic_ns() + static_cast<std::int64_t>(o.wait_s * 1e9);
  while (!g_stop.load() && fw::monotonic_ns() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  p->set_listener(nullptr);
  factory->delete_participant(p);
  std::lock_guard<std::mutex> l(listener.m);
  std::set<std::string> shown;
  std::printf("%-18s %-32s %8s %-9s %5s %5s\n", "topic", "type", "rate_hz", "qos", "pubs", "subs");
  for (const auto& t : ctx.manifest().topics()) {
    for (int copy = 0; copy < 2; ++copy) {
      const std::string& dds = copy ? t.telemetry_dds_name : t.dds_name;
      if (dds.empty()) continue;
      const std::size_t w = listener.writers.count(dds) ? listener.writers[dds].size() : 0;
      const std::size_t r = listener.readers.count(dds) ? listener.readers[dds].size() : 0;
      shown.insert(dds);
      if (copy && w == 0 && r == 0) continue;  // idle telemetry copies stay quiet
      std::printf("%-18s %-32s %8g %-9s %5zu %5zu\n", (copy ? dds : t.name).c_str(), t.type.c_str(),
                  copy ? t.telemetry_hz : t.rate_hz, copy ? "telemetry" : t.qos.c_str(), w, r);
    }
  }
  bool header = false;
  for (const auto& [topic, type] : listener.types) {
    if (shown.count(topic)) continue;
    if (!header) std::printf("not in the manifest:\n");
    header = true;
    std::printf("  %-30s %-40s pubs %zu subs %zu\n", topic.c_str(), type.c_str(),
                listener.writers[topic].size(), listener.readers[topic].size());
  }
  return 0;
}

// The latest heartbeat of every node heard within --wait, as a table of its latency histograms.
int latency(fw::Context& ctx, const Options& o) {
  Options wait = o;
  wait.count = -1;
  wait.timeout_s = o.wait_s;
  wait.listen_s = o.wait_s;
  const Resolved r = resolve(ctx.manifest(), "heartbeat");
  std::mutex m;
  std::map<std::string, ascento::data::Heartbeat> last;
  std::size_t undecodable = 0;
  const int rc = take_samples(ctx, wait, r, [&](const RawSample& s, std::int64_t) {
    std::lock_guard<std::mutex> l(m);
    ascento::msg::Heartbeat wire;
    try {
      ascento::record::deserialize_payload(s.bytes, wire, "heartbeat");
      ascento::msg::from_wire(wire, last[std::string(wire.name())]);
    } catch (const std::exception&) {
      ++undecodable;
    }
    return true;
  });
  if (rc != 0) return rc;
  std::lock_guard<std::mutex> l(m);
  if (last.empty()) {
    std::cerr << "ascento topic: no heartbeat within " << o.wait_s << " s\n";
    return 1;
  }
  std::printf("%-16s %-8s %-20s %10s %9s %9s %9s %10s\n", "node", "kind", "topic", "count",
              "p50_us", "p99_us", "p99.9_us", "max_us");
  for (const auto& [name, hb] : last) {
    if (hb.latency_count == 0) {
      std::printf("%-16s (no histograms: %s)\n", name.c_str(),
                  hb.state == ascento::data::NodeState::kActive ? "none subscribed" : "not active");
    }
    for (std::size_t i = 0; i < hb.latency_count && i < hb.latency.size(); ++i) {
      const auto& e = hb.latency[i];
      std::printf("%-16s %-8s %-20s %10llu %9.0f %9.0f %9.0f %10.1f\n", name.c_str(),
                  std::string(ascento::data::to_string(e.kind)).c_str(), e.topic.c_str(),
                  static_cast<unsigned long long>(e.count), e.p50_us, e.p99_us, e.p999_us,
                  e.max_us);
    }
  }
  if (undecodable > 0) std::printf("(%zu undecodable heartbeats)\n", undecodable);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    Options o;
    if (const int rc = parse(argc, argv, o); rc >= 0) return rc;
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    fw::ContextOptions c;
    c.process_name = "ascento-topic";
    c.domain_id = o.dds.domain >= 0 ? o.dds.domain : fw::resolve_domain_id(0);
    c.qos_file = o.dds.qos_file;
    c.participant_profile = o.dds.participant_profile;
    fw::Context ctx(c);
    if (o.command == "list") return list(ctx, o);
    if (o.command == "echo") return echo(ctx, o);
    if (o.command == "hz") return hz(ctx, o);
    if (o.command == "latency") return latency(ctx, o);
    return pub(ctx, o);
  } catch (const std::exception& e) {
    std::cerr << "ascento topic: " << e.what() << "\n";
    return 1;
  }
}
