// `ascento bridge`: the stack's DDS topics over the Foxglove WebSocket protocol
// (foxglove.websocket.v1), so Foxglove or a browser can watch the robot and, when allowed,
// command it. Samples are forwarded as the CDR bytes DDS delivered (RawType), never decoded on
// the way; each channel carries its flattened IDL as an omgidl schema so the client decodes.
//
// Threads: Fast DDS listener threads take samples and append frames to the bounded queues of
// the clients subscribed to them; one io_context thread (main) does all socket I/O, the JSON
// protocol and the client publishing.
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>

// Boost 1.74's Asio uses std::exchange without including <utility> (fails with g++ 12).
#include <utility>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <climits>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <deque>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "ascento/framework/cli.hpp"
#include "ascento/framework/context.hpp"
#include "ascento/framework/node.hpp"
#include "ascento/framework/process.hpp"
#include "ascento/record/cdr.hpp"
#include "ascento/record/raw_dds.hpp"
#include "client_messages.hpp"
#include "foxglove_map.hpp"
#include "foxglove_scene.hpp"

namespace {

namespace fdds = eprosima::fastdds::dds;
namespace fw = ascento::fw;
namespace cli = ascento::cli;
namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using json = nlohmann::json;
using ascento::record::RawSample;
using ascento::record::RawType;
using ascento::record::TypeCatalog;

const char* kSummary = "serve the DDS topics to Foxglove over WebSocket (foxglove.websocket.v1)";
const char* kSubprotocol = "foxglove.websocket.v1";

using ascento::bridge::kCommandTopics;

// Per client: frames waiting for the socket. Beyond either bound the oldest message-data
// frames are dropped (a slow client loses samples, never the bridge's memory).
constexpr std::size_t kMaxQueuedFrames = 1024;
constexpr std::size_t kMaxQueuedBytes = 8u << 20;
// Control frames (JSON replies) are never dropped; a client that makes this many of them pile
// up without reading is disconnected.
constexpr std::size_t kMaxQueuedControlFrames = 4096;
// Time frames (sim clock): at most one per this much sim time.
constexpr std::int64_t kTimeFramePeriodNs = 10'000'000;

void help() {
  std::cout
      << "usage: ascento bridge [--bind ADDR] [--port N] [--full-rate] [--domain N]\n"
      << "                      [--allow-commands --token T] [--max-message-bytes N]\n"
      << kSummary << ".\n\n"
      << "One HTTP and WebSocket port: GET / is the operator console (GET /channels lists the\n"
      << "channels); a WebSocket client\n"
      << "(Foxglove: Open connection, Foxglove WebSocket, ws://ADDR:PORT) gets one channel per\n"
      << "manifest topic, encoding cdr, schema the flattened IDL (omgidl).\n"
      << "  --bind ADDR        address to listen on (default $ASCENTO_BRIDGE_BIND, else\n"
      << "                     127.0.0.1: this machine only)\n"
      << "  --port N           port (default $ASCENTO_BRIDGE_PORT, else 8765; 0: any free port)\n"
      << "  --full-rate        read the full-rate topics (rt/...) instead of the telemetry\n"
      << "                     copies (tm/...) where the manifest has them\n"
      << "  --allow-commands   let clients publish (clientPublish) on operator_command,\n"
      << "                     jump_params and goal; needs --token\n"
      << "  --token T          the secret clients give as ws://ADDR:PORT/?token=T (else 401);\n"
      << "                     default $ASCENTO_BRIDGE_TOKEN (not visible to ps)\n"
      << "  --max-message-bytes N  largest client message (default 65536)\n"
      << "  --web-root DIR     the console's files (default: share/ascento/console beside bin/)\n"
      << "  --record-dir DIR   where operators' recordings go (POST /api/record/start; default\n"
      << "                     log/bridge)\n"
      << "  --domain N, --qos FILE, --participant-profile P: the DDS side, as other tools\n"
      << "Prints 'ascento bridge: listening on ADDR:PORT' once listening. SIGINT/SIGTERM stop.\n"
      << "Exit status: 0 ok, 1 runtime error, 64 usage.\n";
}

struct Options {
  cli::DdsOptions dds;
  std::string bind = "127.0.0.1";
  int port = 8765;
  bool full_rate = false, allow_commands = false;
  std::string token;
  std::size_t max_message_bytes = 64 * 1024;
  std::string web_root;  // the console's files; empty: beside the executable (default_web_root)
  std::string record_dir = "log/bridge";  // where operators' recordings go
};

// build/bin/ascento-bridge serves build/share/ascento/console (the console page the build
// bundles), an installed bin/ascento-bridge serves share/ascento/console.
std::string default_web_root() {
  return (std::filesystem::path(cli::executable_dir()).parent_path() / "share" / "ascento" /
          "console")
      .string();
}

int parse(int argc, char** argv, Options& o) {
  cli::Parser p("ascento bridge", kSummary, help);
  p.dds_options(o.dds)
      .value({"--bind"}, "ADDR", [&](const std::string& v) { o.bind = v; })
      .value({"--port"}, "N",
             [&](const std::string& v) {
               o.port = static_cast<int>(cli::to_integer(v, "--port", 0, 65535));
             })
      .flag({"--full-rate"}, [&] { o.full_rate = true; })
      .flag({"--allow-commands"}, [&] { o.allow_commands = true; })
      .value({"--token"}, "T", [&](const std::string& v) { o.token = v; })
      .value({"--web-root"}, "DIR", [&](const std::string& v) { o.web_root = v; })
      .value({"--record-dir"}, "DIR", [&](const std::string& v) { o.record_dir = v; })
      .value({"--max-message-bytes"}, "N", [&](const std::string& v) {
        o.max_message_bytes =
            static_cast<std::size_t>(cli::to_integer(v, "--max-message-bytes", 16, 64 << 20));
      });
  // Defaults from the environment (a deployment file sets them per machine), the command line
  // wins.
  if (const char* env = std::getenv("ASCENTO_BRIDGE_BIND"); env && *env) o.bind = env;
  if (const char* env = std::getenv("ASCENTO_BRIDGE_PORT"); env && *env) {
    try {
      o.port = static_cast<int>(cli::to_integer(env, "$ASCENTO_BRIDGE_PORT", 0, 65535));
    } catch (const std::exception& e) {
      return p.usage_error(e.what());
    }
  }
  if (const int rc = p.parse(argc, argv); rc >= 0) return rc;
  // A command line is visible to every user of the machine (ps); the environment is not.
  if (const char* env = std::getenv("ASCENTO_BRIDGE_TOKEN"); o.token.empty() && env && *env)
    o.token = env;
  if (o.allow_commands && o.token.empty())
    return p.usage_error("--allow-commands needs --token T (clients must present it)");
  if (!o.allow_commands && !o.token.empty())
    return p.usage_error("--token is only used with --allow-commands");
  if (o.web_root.empty()) {
    o.web_root = default_web_root();
  } else if (!std::filesystem::is_regular_file(std::filesystem::path(o.web_root) / "index.html")) {
    return p.usage_error("--web-root " + o.web_root + ": no index.html there");
  }
  return -1;
}

std::int64_t realtime_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

void put_u32(std::string& s, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
void put_u64(std::string& s, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else
      out += c;
  }
  return out;
}

// The value of `key` in the query of an HTTP target ("/?token=abc&x=1"), percent-decoded.
std::optional<std::string> query_param(std::string_view target, const std::string& key) {
  const auto q = target.find('?');
  if (q == std::string_view::npos) return std::nullopt;
  std::string_view rest = target.substr(q + 1);
  while (!rest.empty()) {
    const auto amp = rest.find('&');
    const std::string_view kv = rest.substr(0, amp);
    rest = amp == std::string_view::npos ? std::string_view{} : rest.substr(amp + 1);
    const auto eq = kv.find('=');
    if (kv.substr(0, eq) != key) continue;
    const std::string_view raw = eq == std::string_view::npos ? "" : kv.substr(eq + 1);
    std::string v;
    for (std::size_t i = 0; i < raw.size(); ++i) {
      if (raw[i] == '%' && i + 2 < raw.size() && std::isxdigit(raw[i + 1]) &&
          std::isxdigit(raw[i + 2])) {
        v.push_back(static_cast<char>(std::stoi(std::string(raw.substr(i + 1, 2)), nullptr, 16)));
        i += 2;
      } else {
        v.push_back(raw[i] == '+' ? ' ' : raw[i]);
      }
    }
    return v;
  }
  return std::nullopt;
}

// Compares without an early exit, so the time taken says nothing about the token.
bool same_secret(const std::string& a, const std::string& b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < a.size(); ++i)
    diff |= static_cast<unsigned char>(a[i] ^ (i < b.size() ? b[i] : 0));
  return diff == 0;
}

// A channel is a DDS topic forwarded as its CDR, or a Foxglove-native one (JSON) the bridge
// derives from such a topic (foxglove_scene.hpp).
enum class Derived { kNone, kTransforms, kScene, kGrid, kPlannerPose, kPath };

struct Channel {
  std::uint32_t id = 0;
  const fw::TopicInfo* info = nullptr;  // the DDS topic (derived: the one it is derived from)
  std::string dds_name, family;
  const TypeCatalog::Entry* entry = nullptr;
  bool is_clock = false;
  Derived derived = Derived::kNone;
  std::string topic;                      // derived: the channel's own topic name
  bool truth = false;                     // derived from ground_truth (else state_estimate)
  std::uint64_t forwarded = 0;            // derived: source samples seen (the scene is decimated)
  std::int64_t last_sent_ns = INT64_MIN;  // the grid: when it went out last
  std::size_t last_subscribers = 0;       // the grid: to how many clients
};

// Foxglove-native channels: the frame tree and the robot's shape, from the estimate and, in a
// simulation, from the ground truth.
struct DerivedSpec {
  const char* topic;
  const char* source;
  Derived kind;
};
constexpr DerivedSpec kDerived[] = {
    {"foxglove/tf", "state_estimate", Derived::kTransforms},
    {"foxglove/scene", "state_estimate", Derived::kScene},
    {"foxglove/tf_truth", "ground_truth", Derived::kTransforms},
    {"foxglove/scene_truth", "ground_truth", Derived::kScene},
    {"foxglove/map", "map", Derived::kGrid},
    {"foxglove/tf_map", "navigation_status", Derived::kPlannerPose},
    {"foxglove/path", "path", Derived::kPath},
};
// The whole map goes out at most once a second (sim time in a simulation), when it changed or a
// client subscribed since: tiles arrive at 2 Hz and more, and the map is up to 100 KB.
constexpr std::int64_t kGridPeriodNs = 1'000'000'000;

const char* schema_name(Derived d) {
  switch (d) {
    case Derived::kTransforms:
    case Derived::kPlannerPose:
      return "foxglove.FrameTransforms";
    case Derived::kScene:
    case Derived::kPath:
      return "foxglove.SceneUpdate";
    case Derived::kGrid:
      return "foxglove.Grid";
    case Derived::kNone:
      break;
  }
  return "";
}
const std::string& schema_of(Derived d) {
  switch (d) {
    case Derived::kTransforms:
    case Derived::kPlannerPose:
      return ascento::bridge::frame_transforms_schema();
    case Derived::kGrid:
      return ascento::bridge::grid_schema();
    default:
      return ascento::bridge::scene_update_schema();
  }
}
// The scene changes with the leg height only: one update per this many source samples.
constexpr std::uint64_t kSceneDecimation = 5;

struct Frame {
  bool binary = false;
  bool droppable = false;  // message data: dropped first when the queue is full
  std::string data;
};

// An operator's recording: `ascento record` (the project's recorder, a child process) on the
// topics the bridge serves, started and stopped over HTTP (POST /api/record/start|stop with the
// token). One at a time. io thread only.
class Recording {
 public:
  explicit Recording(const Options& o) : o_(o) {}
  ~Recording() { stop(5.0); }

  bool running() {
    if (pid_ > 0) {
      if (const auto code = ascento::process::wait_for_exit(pid_, 0)) {
        pid_ = -1;
        last_status_ = *code;
      }
    }
    return pid_ > 0;
  }
  nlohmann::json status() {
    const bool on = running();
    json j = {{"recording", on}, {"file", file_}};
    if (!on && last_status_) j["exit_status"] = *last_status_;
    return j;
  }
  // The recorder started on a new file, or why not.
  std::string start(int domain) {
    if (running()) return "a recording is running already: " + file_;
    std::error_code ec;
    std::filesystem::create_directories(o_.record_dir, ec);
    if (ec) return "cannot create " + o_.record_dir + ": " + ec.message();
    char stamp[32];
    const std::time_t now = std::time(nullptr);
    std::tm tm{};
    localtime_r(&now, &tm);
    std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &tm);
    file_ = (std::filesystem::path(o_.record_dir) / ("console-" + std::string(stamp) + ".mcap"))
                .string();
    ascento::process::SpawnSpec spec;
    spec.argv = {cli::executable_dir() + "/ascento-record", "-o", file_, "--domain",
                 std::to_string(domain)};
    if (!o_.full_rate) {
      // What the bridge serves by default: the telemetry copies and the slow topics.
      spec.argv.insert(spec.argv.end(), {"-t",
                                         "tm/*,robot_mode,maneuver_status,heartbeat,"
                                         "operator_command,jump_params,goal,path,disturbance",
                                         "--telemetry"});
    }
    if (!o_.dds.qos_file.empty()) spec.argv.insert(spec.argv.end(), {"--qos", o_.dds.qos_file});
    spec.out = ascento::process::Stream::file(file_ + ".log");
    spec.err_to_out = true;
    spec.stdin_null = true;
    spec.die_with_parent = true;
    const auto spawned = ascento::process::spawn(spec);
    if (!spawned.started()) return "cannot start the recorder: " + spawned.error;
    pid_ = spawned.pid;
    last_status_.reset();
    std::cerr << "ascento bridge: recording to " << file_ << " (pid " << pid_ << ")\n";
    return "";
  }
  // Asks the recorder to finish (SIGINT: it writes its summary and closes the file); `stopped`
  // then says when it has, killing it once `timeout_s` has passed. Never blocks: the io thread
  // carries every client's commands.
  void request_stop(double timeout_s) {
    if (!running()) return;
    ::kill(pid_, SIGINT);
    stop_deadline_ns_ = fw::monotonic_ns() + static_cast<std::int64_t>(timeout_s * 1e9);
  }
  bool stopped() {
    if (!running()) return true;
    if (fw::monotonic_ns() > stop_deadline_ns_) stop(1.0);
    return !running();
  }
  // The same, waiting (at shutdown).
  void stop(double timeout_s) {
    if (!running()) return;
    ::kill(pid_, SIGINT);
    auto code = ascento::process::wait_for_exit(pid_, timeout_s);
    if (!code) {
      ::kill(pid_, SIGKILL);
      code = ascento::process::wait_for_exit(pid_, 1.0);
    }
    last_status_ = code.value_or(-1);
    std::cerr << "ascento bridge: recording " << file_ << " ended with status " << *last_status_
              << "\n";
    pid_ = -1;
  }

 private:
  const Options& o_;
  pid_t pid_ = -1;
  std::string file_;
  std::optional<int> last_status_;
  std::int64_t stop_deadline_ns_ = 0;
};

class Server;

// One WebSocket client. Its subscriptions and send queue are shared with the DDS threads under
// `m_`; everything else is the io thread's.
class Session : public std::enable_shared_from_this<Session>, ascento::bridge::ClientHost {
 public:
  // `may_publish`: the client gave the bridge's token (an operator); else it only watches.
  Session(Server& server, tcp::socket socket, std::uint32_t source_id, bool may_publish);
  void start(const http::request<http::string_body>& req);
  // Any thread: queue a frame and make sure the io thread sends it.
  void enqueue(Frame f);
  // DDS threads: the subscription of `channel`, if any.
  std::optional<std::uint32_t> subscription_of(std::uint32_t channel) {
    return messages_.subscription_of(channel);
  }
  void close();
  std::uint64_t dropped() const { return dropped_.load(); }

 private:
  void read();
  void write_next();
  // ClientHost: what the client's messages act on (client_messages.hpp).
  bool has_channel(std::uint32_t id) const override;
  void status(int level, const std::string& message) override;
  bool publish(const std::string& topic, const RawSample& sample) override;
  std::int64_t stamp_now() override;
  std::uint32_t next_seq(const std::string& topic) override;

  Server& server_;
  websocket::stream<beast::tcp_stream> ws_;
  // header.source_id of everything this client publishes: the bridge, not the client, says who
  // sent a command (the supervisor's one-source-in-control rule tells the bridge's clients apart).
  std::uint32_t source_id_;
  bool may_publish_;
  beast::flat_buffer buffer_;
  ascento::bridge::ClientMessages messages_;
  std::mutex m_;  // the send queue
  std::deque<Frame> queue_;
  std::size_t queued_bytes_ = 0, queued_control_ = 0;
  std::atomic<bool> write_posted_{false};
  bool writing_ = false, closed_ = false;
  Frame current_;
  std::atomic<std::uint64_t> dropped_{0};
};

class Server {
 public:
  Server(fw::Context& ctx, asio::io_context& ioc, const Options& o)
      : ctx_(ctx), ioc_(ioc), o_(o), acceptor_(ioc) {
    for (const auto& t : ctx.manifest().topics()) {
      Channel c;
      c.id = static_cast<std::uint32_t>(channels_.size() + 1);
      c.info = &t;
      const bool telemetry = !o.full_rate && !t.telemetry_dds_name.empty();
      c.dds_name = telemetry ? t.telemetry_dds_name : t.dds_name;
      c.family = telemetry ? "telemetry" : t.qos;
      c.entry = &TypeCatalog::embedded().at(t.type);
      c.is_clock = t.name == "clock";
      channels_.push_back(c);
    }
    raw_channels_ = channels_.size();
    for (const auto& d : kDerived) {
      const auto source = std::find_if(channels_.begin(), channels_.begin() + raw_channels_,
                                       [&](const Channel& c) { return c.info->name == d.source; });
      if (source == channels_.begin() + static_cast<std::ptrdiff_t>(raw_channels_)) continue;
      Channel c = *source;
      c.id = static_cast<std::uint32_t>(channels_.size() + 1);
      c.is_clock = false;
      c.derived = d.kind;
      c.topic = d.topic;
      c.truth = std::string(d.source) == "ground_truth";
      channels_.push_back(c);
    }
    for (std::size_t i = 0; i < raw_channels_; ++i) {
      for (std::size_t j = raw_channels_; j < channels_.size(); ++j) {
        if (channels_[j].info == channels_[i].info) derived_of_[i].push_back(j);
      }
    }
    if (o.allow_commands) {
      publisher_ = ctx.participant()->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
      for (const std::string& name : kCommandTopics) {
        const fw::TopicInfo& t = ctx.manifest().at(name);
        const auto& entry = TypeCatalog::embedded().at(t.type);
        fdds::DataWriter* w = publisher_->create_datawriter_with_profile(
            ctx.topic(t.dds_name, fdds::TypeSupport(new RawType(t.dds_type, entry.max_payload))),
            ctx.writer_profile(t.qos));
        if (!w) throw std::runtime_error("could not create a writer on " + t.dds_name);
        writers_[name] = w;
      }
    }
  }
  ~Server() { stop_dds(); }

  // Readers last: a sample may reach a client as soon as they exist.
  void start_readers() {
    subscriber_ = ctx_.participant()->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    for (std::size_t i = 0; i < raw_channels_; ++i) {
      Channel& c = channels_[i];
      auto l = std::make_unique<ReaderListener>();
      l->server = this;
      l->channel = &c;
      fdds::DataReader* r = subscriber_->create_datareader_with_profile(
          ctx_.topic(c.dds_name,
                     fdds::TypeSupport(new RawType(c.info->dds_type, c.entry->max_payload))),
          ctx_.reader_profile(c.family), l.get(), fdds::StatusMask::data_available());
      if (!r) throw std::runtime_error("could not create a reader on " + c.dds_name);
      readers_.push_back(r);
      listeners_.push_back(std::move(l));
    }
  }

  void stop_dds() {
    for (auto* r : readers_) {
      r->set_listener(nullptr);
      subscriber_->delete_datareader(r);
    }
    readers_.clear();
    if (subscriber_) ctx_.participant()->delete_subscriber(subscriber_);
    subscriber_ = nullptr;
    for (auto& [name, w] : writers_) publisher_->delete_datawriter(w);
    writers_.clear();
    if (publisher_) ctx_.participant()->delete_publisher(publisher_);
    publisher_ = nullptr;
  }

  void listen() {
    const tcp::endpoint ep(asio::ip::make_address(o_.bind), static_cast<unsigned short>(o_.port));
    acceptor_.open(ep.protocol());
    acceptor_.set_option(asio::socket_base::reuse_address(true));
    acceptor_.bind(ep);
    acceptor_.listen(asio::socket_base::max_listen_connections);
    const auto local = acceptor_.local_endpoint();
    std::cout << "ascento bridge: listening on " << local.address().to_string() << ":"
              << local.port() << std::endl;
    accept();
  }

  // io thread: close the port and every client; run() returns once their handlers are done.
  void stop() {
    recording_.stop(5.0);
    beast::error_code ec;
    acceptor_.close(ec);
    std::vector<std::shared_ptr<Session>> all;
    {
      std::lock_guard<std::mutex> l(sessions_m_);
      all.swap(sessions_);
    }
    for (auto& s : all) s->close();
  }

  void add(const std::shared_ptr<Session>& s) {
    std::lock_guard<std::mutex> l(sessions_m_);
    sessions_.push_back(s);
  }
  void remove(const Session* s) {
    std::lock_guard<std::mutex> l(sessions_m_);
    std::erase_if(sessions_, [&](const auto& p) { return p.get() == s; });
  }

  json server_info(std::uint32_t source_id, bool may_publish) const {
    json caps = json::array();
    if (may_publish) caps.push_back("clientPublish");
    if (sim_time_ns_.load() != INT64_MIN) caps.push_back("time");
    return {{"op", "serverInfo"},
            {"name", "ascento bridge"},
            {"capabilities", caps},
            {"supportedEncodings", json::array({"cdr"})},
            {"metadata",
             {{"domain", std::to_string(ctx_.participant()->get_domain_id())},
              // This client's header.source_id in what the bridge publishes for it (RobotMode's
              // control_source names the client in control).
              {"source_id", std::to_string(source_id)},
              // operator: may publish commands (gave the token); observer: watches only.
              {"role", may_publish ? "operator" : "observer"}}},
            {"sessionId", std::to_string(realtime_ns())}};
  }
  json advertise() const {
    json list = json::array();
    for (const auto& c : channels_) {
      if (c.derived != Derived::kNone) {
        list.push_back({{"id", c.id},
                        {"topic", c.topic},
                        {"encoding", "json"},
                        {"schemaName", schema_name(c.derived)},
                        {"schema", schema_of(c.derived)},
                        {"schemaEncoding", "jsonschema"}});
        continue;
      }
      list.push_back({{"id", c.id},
                      {"topic", c.dds_name},
                      {"encoding", "cdr"},
                      {"schemaName", c.entry->idl_name},
                      {"schema", c.entry->flattened},
                      {"schemaEncoding", "omgidl"}});
    }
    return {{"op", "advertise"}, {"channels", list}};
  }
  std::string page() const {
    std::string s =
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>ascento bridge</title>"
        "</head><body>\n<h1>ascento bridge</h1>\n<p>Foxglove WebSocket protocol (" +
        std::string(kSubprotocol) +
        ") on this port: in Foxglove, open a Foxglove WebSocket connection to this address.</p>\n"
        "<table><tr><th>id</th><th>topic</th><th>schema</th></tr>\n";
    for (const auto& c : channels_) {
      const bool derived = c.derived != Derived::kNone;
      const std::string schema =
          !derived ? c.entry->idl_name
                   : std::string(schema_name(c.derived)) + " (from " + c.dds_name + ")";
      s += "<tr><td>" + std::to_string(c.id) + "</td><td>" +
           html_escape(derived ? c.topic : c.dds_name) + "</td><td>" + html_escape(schema) +
           "</td></tr>\n";
    }
    return s + "</table>\n</body></html>\n";
  }

  const Channel* channel(std::uint32_t id) const {
    return id >= 1 && id <= channels_.size() ? &channels_[id - 1] : nullptr;
  }
  const Options& options() const { return o_; }
  // header.seq of the next sample on `topic`'s writer (io thread): one sequence per DDS writer
  // whatever the clients write.
  std::uint32_t next_seq(const std::string& topic) { return next_seq_[topic]++; }
  fdds::DataWriter* writer(const std::string& topic) const {
    const auto it = writers_.find(topic);
    return it == writers_.end() ? nullptr : it->second;
  }
  // The stamp a client's sample gets: the sim clock when one is heard, else CLOCK_MONOTONIC
  // (the stack's time base either way).
  std::int64_t stamp_now() const {
    const std::int64_t sim = sim_time_ns_.load();
    return sim != INT64_MIN ? sim : fw::monotonic_ns();
  }
  fw::TopicManifest const& manifest() const { return ctx_.manifest(); }
  asio::io_context& ioc() { return ioc_; }

 private:
  struct ReaderListener : fdds::DataReaderListener {
    Server* server = nullptr;
    const Channel* channel = nullptr;
    std::mutex m;
    RawSample s;
    void on_data_available(fdds::DataReader* reader) override {
      std::lock_guard<std::mutex> l(m);
      fdds::SampleInfo info;
      while (reader->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
        if (info.valid_data) server->forward(*channel, s, info.source_timestamp.to_ns());
      }
    }
  };

  // DDS thread: one sample to every client subscribed to its channel.
  // `written_ns`: the DDS source timestamp, the writer's wall clock at write().
  void forward(const Channel& c, const RawSample& s, std::int64_t written_ns) {
    std::int64_t sim = sim_time_ns_.load();
    if (c.is_clock) {
      if (const auto h = ascento::cdr::read_header(s.bytes)) {
        sim = h->stamp_ns;
        sim_time_ns_.store(sim);
        if (sim - last_time_frame_ns_ >= kTimeFramePeriodNs || sim < last_time_frame_ns_) {
          last_time_frame_ns_ = sim;
          Frame t{true, true, {}};
          t.data.push_back(0x02);
          put_u64(t.data, static_cast<std::uint64_t>(sim));
          broadcast(t);
        }
      }
    }
    // The message's time in the clock the client is told about: sim time when a simulation runs
    // ("time" capability), else the wall clock Foxglove shows: when the writer wrote it, so a
    // client on the same clock reads the whole way's latency off it.
    const std::int64_t stamp = sim != INT64_MIN ? sim : written_ns;
    std::vector<std::shared_ptr<Session>> targets;
    {
      std::lock_guard<std::mutex> l(sessions_m_);
      targets = sessions_;
    }
    for (auto& session : targets) {
      const auto sub = session->subscription_of(c.id);
      if (!sub) continue;
      Frame f{true, true, {}};
      f.data.reserve(13 + s.bytes.size());
      f.data.push_back(0x01);
      put_u32(f.data, *sub);
      put_u64(f.data, static_cast<std::uint64_t>(stamp));
      f.data.append(reinterpret_cast<const char*>(s.bytes.data()), s.bytes.size());
      session->enqueue(std::move(f));
    }
    if (const auto d = derived_of_.find(c.id - 1); d != derived_of_.end())
      forward_derived(d->second, c, s, stamp, targets);
  }

  // DDS thread of the source topic: the Foxglove-native channels derived from one sample, for the
  // clients subscribed to them (decoded only then).
  void forward_derived(const std::vector<std::size_t>& derived, const Channel& source,
                       const RawSample& s, std::int64_t stamp,
                       const std::vector<std::shared_ptr<Session>>& targets) {
    std::optional<YAML::Node> decoded;
    for (const std::size_t j : derived) {
      Channel& c = channels_[j];
      const bool scene = c.derived == Derived::kScene;
      if (scene && c.forwarded++ % kSceneDecimation != 0) continue;
      if (c.derived == Derived::kGrid) {
        // Every tile goes into the map, whoever listens: a client that subscribes later gets
        // the whole map.
        try {
          if (!decoded) decoded = ascento::cdr::decode(*source.entry->type, s.bytes);
          if (!map_.add(*decoded) && !map_error_reported_.exchange(true))
            std::cerr << "ascento bridge: a map tile that does not fit the map was left out\n";
        } catch (const std::exception& e) {
          if (!derive_error_reported_.exchange(true))
            std::cerr << "ascento bridge: " << c.topic << " not derived from a sample of "
                      << source.dds_name << ": " << e.what() << "\n";
          return;
        }
        std::size_t subscribers = 0;
        for (auto& session : targets) subscribers += session->subscription_of(c.id) ? 1 : 0;
        const bool more = subscribers > c.last_subscribers;
        c.last_subscribers = subscribers;
        if (subscribers == 0 || !(map_.changed() || more) ||
            (!more && c.last_sent_ns != INT64_MIN && stamp - c.last_sent_ns < kGridPeriodNs &&
             stamp >= c.last_sent_ns))
          continue;
        c.last_sent_ns = stamp;
      }
      std::string text;
      for (auto& session : targets) {
        const auto sub = session->subscription_of(c.id);
        if (!sub) continue;
        if (text.empty()) {
          try {
            if (!decoded) decoded = ascento::cdr::decode(*source.entry->type, s.bytes);
            switch (c.derived) {
              case Derived::kScene:
                text = ascento::bridge::scene_update(*decoded, c.truth, stamp).dump();
                break;
              case Derived::kGrid:
                text = map_.grid(stamp).dump();
                break;
              case Derived::kPlannerPose:
                text = ascento::bridge::planner_pose_transform(*decoded, stamp).dump();
                break;
              case Derived::kPath:
                text = ascento::bridge::path_scene(*decoded, stamp).dump();
                break;
              default:
                text = ascento::bridge::frame_transforms(*decoded, c.truth, stamp).dump();
            }
          } catch (const std::exception& e) {
            if (!derive_error_reported_.exchange(true))
              std::cerr << "ascento bridge: " << c.topic << " not derived from a sample of "
                        << source.dds_name << ": " << e.what() << "\n";
            return;
          }
        }
        Frame f{true, true, {}};
        f.data.reserve(13 + text.size());
        f.data.push_back(0x01);
        put_u32(f.data, *sub);
        put_u64(f.data, static_cast<std::uint64_t>(stamp));
        f.data += text;
        session->enqueue(std::move(f));
      }
    }
  }
  void broadcast(const Frame& f) {
    std::lock_guard<std::mutex> l(sessions_m_);
    for (auto& session : sessions_) session->enqueue(f);
  }

  void accept() {
    acceptor_.async_accept([this](beast::error_code ec, tcp::socket socket) {
      if (ec) return;  // closed by stop()
      handle_http(std::make_shared<beast::tcp_stream>(std::move(socket)));
      accept();
    });
  }

  // Reads one request: a WebSocket upgrade becomes a Session; GET / gets the page.
  void handle_http(const std::shared_ptr<beast::tcp_stream>& stream) {
    auto buffer = std::make_shared<beast::flat_buffer>();
    auto req = std::make_shared<http::request<http::string_body>>();
    stream->expires_after(std::chrono::seconds(30));
    http::async_read(*stream, *buffer, *req,
                     [this, stream, buffer, req](beast::error_code ec, std::size_t) {
                       if (ec) return;
                       on_request(stream, *req);
                     });
  }

  void on_request(const std::shared_ptr<beast::tcp_stream>& stream,
                  const http::request<http::string_body>& req) {
    auto reply = [stream](http::status status, const std::string& type, std::string body) {
      auto res = std::make_shared<http::response<http::string_body>>(status, 11);
      res->set(http::field::server, "ascento bridge");
      res->set(http::field::content_type, type);
      res->body() = std::move(body);
      res->keep_alive(false);
      res->prepare_payload();
      http::async_write(*stream, *res, [stream, res](beast::error_code, std::size_t) {
        beast::error_code ignored;
        stream->socket().shutdown(tcp::socket::shutdown_send, ignored);
      });
    };
    if (websocket::is_upgrade(req)) {
      // Without a token a client watches (an observer); with the right one it may publish
      // commands (an operator, --allow-commands only); a wrong one is refused outright.
      bool may_publish = false;
      const auto token =
          query_param(std::string_view(req.target().data(), req.target().size()), "token");
      if (token && !token->empty()) {
        if (!o_.allow_commands || !same_secret(*token, o_.token)) {
          beast::error_code ec;
          const auto peer = stream->socket().remote_endpoint(ec);
          std::cerr << "ascento bridge: refused a WebSocket client from "
                    << (ec ? std::string("?") : peer.address().to_string())
                    << (o_.allow_commands ? ": wrong token\n" : ": token given, commands off\n");
          return reply(http::status::unauthorized, "text/plain",
                       o_.allow_commands ? "wrong token\n"
                                         : "this bridge does not accept commands: connect "
                                           "without a token to watch\n");
        }
        may_publish = true;
      }
      const std::string offered(req[http::field::sec_websocket_protocol]);
      if (offered.find(kSubprotocol) == std::string::npos) {
        return reply(http::status::bad_request, "text/plain",
                     std::string("WebSocket subprotocol ") + kSubprotocol + " required\n");
      }
      stream->expires_never();
      const std::uint32_t source_id =
          fw::source_id_of("bridge client " + std::to_string(++clients_));
      auto session =
          std::make_shared<Session>(*this, stream->release_socket(), source_id, may_publish);
      session->start(req);
      return;
    }
    const std::string path(req.target().substr(0, req.target().find('?')));
    if (path.rfind("/api/record", 0) == 0) return on_record_request(req, path, reply);
    if (req.method() != http::verb::get)
      return reply(http::status::method_not_allowed, "text/plain", "GET only\n");
    if (path == "/channels") return reply(http::status::ok, "text/html; charset=utf-8", page());
    if (auto file = static_file(path)) return reply(http::status::ok, file->type, file->body);
    if (path == "/" || path == "/index.html")  // no console built: the channel list
      return reply(http::status::ok, "text/html; charset=utf-8", page());
    return reply(http::status::not_found, "text/plain", "not found: " + path + "\n");
  }

  // GET /api/record: the recording's state, for anyone. POST /api/record/start and
  // /api/record/stop: operators only (the token, commands allowed).
  template <class Reply>
  void on_record_request(const http::request<http::string_body>& req, const std::string& path,
                         Reply& reply) {
    const auto answer = [&](http::status st, const json& body) {
      reply(st, "application/json", body.dump() + "\n");
    };
    if (req.method() == http::verb::get && path == "/api/record")
      return answer(http::status::ok, recording_.status());
    if (req.method() != http::verb::post ||
        (path != "/api/record/start" && path != "/api/record/stop"))
      return answer(http::status::not_found, {{"error",
                                               "GET /api/record, POST /api/record/start "
                                               "or /api/record/stop"}});
    const auto token =
        query_param(std::string_view(req.target().data(), req.target().size()), "token");
    if (!o_.allow_commands)
      return answer(http::status::forbidden, {{"error", "this bridge does not accept commands"}});
    if (!token || !same_secret(*token, o_.token))
      return answer(http::status::unauthorized, {{"error", token ? "wrong token" : "no token"}});
    if (path == "/api/record/start") {
      if (const std::string why = recording_.start(ctx_.participant()->get_domain_id());
          !why.empty())
        return answer(http::status::conflict, {{"error", why}});
      return answer(http::status::ok, recording_.status());
    }
    // Answered once the recorder has closed its file (well under a second), without holding up
    // the io thread meanwhile.
    recording_.request_stop(10.0);
    auto timer = std::make_shared<asio::steady_timer>(ioc_);
    auto poll = std::make_shared<std::function<void()>>();
    *poll = [this, timer, poll, reply]() mutable {
      if (recording_.stopped()) {
        reply(http::status::ok, "application/json", recording_.status().dump() + "\n");
        asio::post(ioc_, [poll] { *poll = nullptr; });  // breaks the cycle, once this returned
        return;
      }
      timer->expires_after(std::chrono::milliseconds(20));
      timer->async_wait([poll](beast::error_code ec) {
        if (!ec && *poll) (*poll)();
      });
    };
    (*poll)();
  }

  struct StaticFile {
    std::string type, body;
  };
  // A file of the web root: plain names below it only (no "..", no hidden files), read at each
  // request (the console is a few files, and a rebuilt bundle is served without a restart).
  std::optional<StaticFile> static_file(std::string path) const {
    if (o_.web_root.empty()) return std::nullopt;
    if (path == "/") path = "/index.html";
    if (path.find("/.") != std::string::npos || path.find('\\') != std::string::npos ||
        path.find('\0') != std::string::npos)
      return std::nullopt;
    static const std::map<std::string, std::string> kTypes = {
        {".html", "text/html; charset=utf-8"},
        {".js", "text/javascript; charset=utf-8"},
        {".css", "text/css; charset=utf-8"},
        {".json", "application/json"},
        {".map", "application/json"},
        {".svg", "image/svg+xml"},
        {".png", "image/png"},
        {".woff2", "font/woff2"}};
    const std::filesystem::path file = std::filesystem::path(o_.web_root) / path.substr(1);
    const auto type = kTypes.find(file.extension().string());
    if (type == kTypes.end() || !std::filesystem::is_regular_file(file)) return std::nullopt;
    std::ifstream in(file, std::ios::binary);
    std::ostringstream body;
    body << in.rdbuf();
    if (!in && !in.eof()) return std::nullopt;
    return StaticFile{type->second, body.str()};
  }

  fw::Context& ctx_;
  asio::io_context& ioc_;
  const Options& o_;
  tcp::acceptor acceptor_;
  Recording recording_{o_};
  std::vector<Channel> channels_;
  std::size_t raw_channels_ = 0;                                // channels_[0, raw): DDS topics
  std::map<std::size_t, std::vector<std::size_t>> derived_of_;  // raw index -> derived indices
  std::atomic<bool> derive_error_reported_{false};
  std::atomic<bool> map_error_reported_{false};
  ascento::bridge::MapAssembler map_;  // the `map` topic's DDS thread only
  fdds::Subscriber* subscriber_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  std::vector<fdds::DataReader*> readers_;
  std::vector<std::unique_ptr<ReaderListener>> listeners_;
  std::map<std::string, fdds::DataWriter*> writers_;
  std::map<std::string, std::uint32_t> next_seq_;  // per writer: header.seq of its next sample
  std::uint64_t clients_ = 0;                      // connections so far (io thread)
  std::mutex sessions_m_;
  std::vector<std::shared_ptr<Session>> sessions_;
  std::atomic<std::int64_t> sim_time_ns_{INT64_MIN};
  std::int64_t last_time_frame_ns_ = INT64_MIN / 2;  // the clock reader's thread only
};

void Session::start(const http::request<http::string_body>& req) {
  ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
  ws_.set_option(websocket::stream_base::decorator([](websocket::response_type& res) {
    res.set(http::field::sec_websocket_protocol, kSubprotocol);
    res.set(http::field::server, "ascento bridge");
  }));
  // Beast refuses larger messages by closing; up to this bound the bridge reads them and answers
  // with a status naming the limit.
  ws_.read_message_max(server_.options().max_message_bytes * 4 + 4096);
  ws_.async_accept(req, [self = shared_from_this()](beast::error_code ec) {
    if (ec) return;
    self->server_.add(self);
    self->enqueue(
        {false, false, self->server_.server_info(self->source_id_, self->may_publish_).dump()});
    self->enqueue({false, false, self->server_.advertise().dump()});
    self->read();
  });
}

void Session::close() {
  asio::post(ws_.get_executor(), [self = shared_from_this()] {
    self->closed_ = true;
    beast::error_code ec;
    beast::get_lowest_layer(self->ws_).socket().shutdown(tcp::socket::shutdown_both, ec);
    beast::get_lowest_layer(self->ws_).close();
  });
}

void Session::enqueue(Frame f) {
  {
    std::lock_guard<std::mutex> l(m_);
    if (!f.droppable) ++queued_control_;
    queued_bytes_ += f.data.size();
    queue_.push_back(std::move(f));
    // Beyond the bounds, drop the oldest samples; control frames stay.
    while (queue_.size() > kMaxQueuedFrames || queued_bytes_ > kMaxQueuedBytes) {
      auto it =
          std::find_if(queue_.begin(), queue_.end(), [](const Frame& x) { return x.droppable; });
      if (it == queue_.end()) break;
      queued_bytes_ -= it->data.size();
      queue_.erase(it);
      dropped_.fetch_add(1);
    }
  }
  if (!write_posted_.exchange(true))
    asio::post(ws_.get_executor(), [self = shared_from_this()] { self->write_next(); });
}

void Session::write_next() {
  write_posted_.store(false);
  if (writing_ || closed_) return;
  {
    std::lock_guard<std::mutex> l(m_);
    if (queued_control_ > kMaxQueuedControlFrames) {
      std::cerr << "ascento bridge: disconnecting a client that does not read its replies\n";
      closed_ = true;
    }
    if (queue_.empty() || closed_) {
      if (closed_) beast::get_lowest_layer(ws_).close();
      return;
    }
    current_ = std::move(queue_.front());
    queue_.pop_front();
    queued_bytes_ -= current_.data.size();
    if (!current_.droppable) --queued_control_;
  }
  writing_ = true;
  ws_.binary(current_.binary);
  ws_.async_write(asio::buffer(current_.data),
                  [self = shared_from_this()](beast::error_code ec, std::size_t) {
                    self->writing_ = false;
                    if (ec) {
                      self->closed_ = true;
                      return;
                    }
                    self->write_next();
                  });
}

void Session::read() {
  ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t n) {
    if (ec) {
      // Gone (closed, reset, or a message over Beast's own bound): forget the client.
      if (ec != websocket::error::closed && ec != asio::error::operation_aborted &&
          ec != asio::error::eof)
        std::cerr << "ascento bridge: client connection ended: " << ec.message() << "\n";
      self->closed_ = true;
      self->server_.remove(self.get());
      const std::uint64_t d = self->dropped();
      if (d > 0) std::cerr << "ascento bridge: a client closed; " << d << " frame(s) dropped\n";
      return;
    }
    const auto data = self->buffer_.cdata();
    const auto* p = static_cast<const std::uint8_t*>(data.data());
    const std::size_t limit = self->server_.options().max_message_bytes;
    if (n > limit) {
      self->status(2, "message of " + std::to_string(n) +
                          " bytes refused: over --max-message-bytes " + std::to_string(limit));
    } else if (self->ws_.got_text()) {
      self->messages_.on_text(std::string(reinterpret_cast<const char*>(p), n));
    } else {
      self->messages_.on_binary(p, n, fw::monotonic_ns());
    }
    self->buffer_.consume(self->buffer_.size());
    self->read();
  });
}

void Session::status(int level, const std::string& message) {
  enqueue({false, false, json{{"op", "status"}, {"level", level}, {"message", message}}.dump()});
}

Session::Session(Server& server, tcp::socket socket, std::uint32_t source_id, bool may_publish)
    : server_(server),
      ws_(std::move(socket)),
      source_id_(source_id),
      may_publish_(may_publish),
      messages_(server.manifest(), {server.options().allow_commands, may_publish, source_id},
                *this) {}

bool Session::has_channel(std::uint32_t id) const { return server_.channel(id) != nullptr; }

bool Session::publish(const std::string& topic, const RawSample& sample) {
  fdds::DataWriter* w = server_.writer(topic);
  return w && w->write(const_cast<RawSample*>(&sample));
}

std::int64_t Session::stamp_now() { return server_.stamp_now(); }

std::uint32_t Session::next_seq(const std::string& topic) { return server_.next_seq(topic); }

}  // namespace

int main(int argc, char** argv) {
  try {
    Options o;
    if (const int rc = parse(argc, argv, o); rc >= 0) return rc;
    fw::ContextOptions c;
    c.process_name = "bridge";
    c.domain_id = o.dds.domain >= 0 ? o.dds.domain : fw::resolve_domain_id(0);
    c.qos_file = o.dds.qos_file;
    c.participant_profile = o.dds.participant_profile;
    fw::Context ctx(c);
    asio::io_context ioc(1);
    asio::signal_set signals(ioc, SIGINT, SIGTERM);
    Server server(ctx, ioc, o);
    server.listen();
    server.start_readers();
    // Clients close at once; a half-read HTTP request would hold run() for its time-out, so
    // the loop ends after a grace period whatever is still pending.
    asio::steady_timer grace(ioc);
    signals.async_wait([&](beast::error_code ec, int) {
      if (ec) return;
      server.stop();
      grace.expires_after(std::chrono::seconds(1));
      grace.async_wait([&](beast::error_code) { ioc.stop(); });
    });
    ioc.run();
    server.stop_dds();
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "ascento bridge: " << e.what() << "\n";
    return 1;
  }
}
