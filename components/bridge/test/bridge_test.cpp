// The real `ascento-bridge` process over Fast DDS with a Beast WebSocket client in this process:
// serverInfo and advertise, subscriptions fed by `ascento-topic pub`, the status errors of bad
// input, and clientPublish with its token reaching a DDS reader here.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

// Boost 1.74's Asio uses std::exchange without including <utility> (fails with g++ 12).
#include <utility>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <csignal>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "ascento/framework/context.hpp"
#include "ascento/framework/node.hpp"
#include "ascento/framework/process.hpp"
#include "ascento/record/cdr.hpp"
#include "ascento/record/raw_dds.hpp"
#include "ascento/testing/process.hpp"
#include "ascento/topics.hpp"
#include "dds_test_util.hpp"

namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace fs = std::filesystem;
namespace fw = ascento::fw;
namespace data = ascento::data;
namespace topics = ascento::topics;
using tcp = asio::ip::tcp;
using json = nlohmann::json;
using ascento::record::TypeCatalog;
using ascento::record::test::spawn_dds;
using ascento::record::test::test_domain;
using ascento::testing::bin_path;
using ascento::testing::ChildProcess;
using ascento::testing::wait_until;

constexpr double kTimeout = 30;  // [s] generous: the machine may be busy

// The bridge on test_domain() and any free port; the port is read from its first line.
struct Bridge {
  explicit Bridge(std::vector<std::string> args) {
    std::vector<std::string> argv = {bin_path("ascento-bridge"), "--port", "0"};
    argv.insert(argv.end(), args.begin(), args.end());
    process.emplace(spawn_dds(argv));
    const std::regex line("ascento bridge: listening on ([0-9.]+):([0-9]+)\n");
    std::smatch m;
    const bool up = wait_until(
        [&] {
          const std::string out = process->stdout_text();
          return std::regex_search(out, m, line) || !process->running();
        },
        kTimeout);
    const std::string out = process->stdout_text();
    if (up && std::regex_search(out, m, line)) port = static_cast<unsigned short>(std::stoi(m[2]));
  }
  ~Bridge() {
    if (process && process->running()) {
      process->send_signal(SIGINT);
      process->wait_for_exit(kTimeout);
    }
  }
  std::optional<ChildProcess> process;
  unsigned short port = 0;
};

// One HTTP request; the status and body.
std::pair<int, std::string> http_request(unsigned short port, http::verb verb,
                                         const std::string& target) {
  asio::io_context ioc;
  beast::tcp_stream s(ioc);
  s.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
  http::request<http::empty_body> req(verb, target, 11);
  req.set(http::field::host, "127.0.0.1");
  http::write(s, req);
  beast::flat_buffer b;
  http::response<http::string_body> res;
  http::read(s, b, res);
  return {static_cast<int>(res.result_int()), res.body()};
}
std::pair<int, std::string> http_get(unsigned short port, const std::string& target) {
  return http_request(port, http::verb::get, target);
}
std::pair<int, std::string> http_post(unsigned short port, const std::string& target) {
  return http_request(port, http::verb::post, target);
}

// The HTTP status a WebSocket upgrade request for `target` gets (101: upgraded).
int upgrade_status(unsigned short port, const std::string& target) {
  asio::io_context ioc;
  beast::tcp_stream s(ioc);
  s.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
  http::request<http::empty_body> req(http::verb::get, target, 11);
  req.set(http::field::host, "127.0.0.1");
  req.set(http::field::connection, "Upgrade");
  req.set(http::field::upgrade, "websocket");
  req.set(http::field::sec_websocket_key, "dGhlIHNhbXBsZSBub25jZQ==");
  req.set(http::field::sec_websocket_version, "13");
  req.set(http::field::sec_websocket_protocol, "foxglove.websocket.v1");
  http::write(s, req);
  beast::flat_buffer b;
  http::response_parser<http::empty_body> res;
  res.skip(true);  // a 101 has no body; a refusal's body is not read either
  http::read_header(s, b, res);
  return static_cast<int>(res.get().result_int());
}

struct Frame {
  bool binary = false;
  std::string data;
};

// A WebSocket client: handshake in the constructor, then its own io thread reads every frame
// into `frames` and sends what send() posts.
class Client {
 public:
  // `status` is 101 when upgraded, else 0.
  Client(unsigned short port, const std::string& target = "/",
         const std::string& subprotocol = "foxglove.websocket.v1")
      : ws_(ioc_) {
    beast::get_lowest_layer(ws_).connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
    ws_.set_option(websocket::stream_base::decorator([subprotocol](websocket::request_type& r) {
      if (!subprotocol.empty()) r.set(http::field::sec_websocket_protocol, subprotocol);
    }));
    websocket::response_type res;
    beast::error_code ec;
    ws_.handshake(res, "127.0.0.1", target, ec);
    status = ec ? 0 : static_cast<int>(res.result_int());
    subprotocol_answer = std::string(res[http::field::sec_websocket_protocol]);
    if (ec) return;
    ws_.read_message_max(64 << 20);
    read();
    thread_ = std::thread([this] { ioc_.run(); });
  }
  ~Client() {
    asio::post(ioc_, [this] {
      beast::error_code ec;
      beast::get_lowest_layer(ws_).socket().close(ec);
    });
    if (thread_.joinable()) thread_.join();
  }
  bool connected() const { return status == 101; }

  void send_text(const std::string& s) { send(false, s); }
  void send_json(const json& j) { send(false, j.dump()); }
  void send_binary(const std::string& s) { send(true, s); }

  std::size_t count() {
    std::lock_guard<std::mutex> l(m_);
    return frames_.size();
  }
  std::vector<Frame> frames() {
    std::lock_guard<std::mutex> l(m_);
    return frames_;
  }
  // The first text frame at or after `from` whose op is `op`.
  std::optional<json> wait_op(const std::string& op, std::size_t from = 0,
                              std::size_t* index = nullptr) {
    std::optional<json> found;
    wait_until(
        [&] {
          std::lock_guard<std::mutex> l(m_);
          for (std::size_t i = from; i < frames_.size(); ++i) {
            if (frames_[i].binary) continue;
            json j = json::parse(frames_[i].data, nullptr, false);
            if (j.is_object() && j.value("op", "") == op) {
              found = j;
              if (index) *index = i;
              return true;
            }
          }
          return false;
        },
        kTimeout);
    return found;
  }
  // The next status after frame `from` (so earlier ones are not mistaken for it).
  std::string next_error(std::size_t from) {
    const auto s = wait_op("status", from);
    if (!s) return "(no status)";
    EXPECT_EQ((*s)["level"], 2) << s->dump();
    return (*s)["message"];
  }

  int status = 0;
  std::string subprotocol_answer;

 private:
  void send(bool binary, std::string s) {
    asio::post(ioc_, [this, binary, s = std::move(s)]() mutable {
      outgoing_.push_back({binary, std::move(s)});
      if (outgoing_.size() == 1) write();
    });
  }
  void write() {
    ws_.binary(outgoing_.front().binary);
    ws_.async_write(asio::buffer(outgoing_.front().data),
                    [this](beast::error_code ec, std::size_t) {
                      if (ec) return;
                      outgoing_.pop_front();
                      if (!outgoing_.empty()) write();
                    });
  }
  void read() {
    ws_.async_read(buffer_, [this](beast::error_code ec, std::size_t) {
      if (ec) return;
      {
        std::lock_guard<std::mutex> l(m_);
        frames_.push_back({ws_.got_binary(), beast::buffers_to_string(buffer_.cdata())});
      }
      buffer_.consume(buffer_.size());
      read();
    });
  }

  asio::io_context ioc_;
  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer buffer_;
  std::deque<Frame> outgoing_;
  std::mutex m_;
  std::vector<Frame> frames_;
  std::thread thread_;
};

std::uint32_t u32(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = v << 8 | static_cast<std::uint8_t>(s[at + i]);
  return v;
}

// The channel id the advertise gives `topic`, or 0.
std::uint32_t channel_id(const json& advertise, const std::string& topic) {
  for (const auto& c : advertise["channels"])
    if (c["topic"] == topic) return c["id"];
  return 0;
}

// Client Message Data: opcode 0x01, uint32 LE channel id, payload.
std::string client_message(std::uint32_t channel, const std::vector<std::byte>& payload) {
  std::string s(1, '\x01');
  for (int i = 0; i < 4; ++i) s.push_back(static_cast<char>((channel >> (8 * i)) & 0xff));
  s.append(reinterpret_cast<const char*>(payload.data()), payload.size());
  return s;
}

// A client's advertisement of one operator_command channel.
json advertise_operator_command(int id) {
  return {{"op", "advertise"},
          {"channels",
           {{{"id", id},
             {"topic", "operator_command"},
             {"encoding", "cdr"},
             {"schemaName", "ascento::msg::OperatorCommand"}}}}};
}

TEST(Bridge, AnswersSummaryAndHelp) {
  auto s = ChildProcess::spawn({bin_path("ascento-bridge"), "--summary"});
  ASSERT_EQ(s.wait_for_exit(kTimeout), 0);
  const std::string out = s.stdout_text();
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  auto h = ChildProcess::spawn({bin_path("ascento-bridge"), "--help"});
  ASSERT_EQ(h.wait_for_exit(kTimeout), 0);
  EXPECT_NE(h.stdout_text().find("usage: ascento bridge"), std::string::npos);
  auto bad = ChildProcess::spawn({bin_path("ascento-bridge"), "--allow-commands"});
  EXPECT_EQ(bad.wait_for_exit(kTimeout), 64) << "--allow-commands without --token";
}

TEST(Bridge, ServesTheWebRootsFilesAndNothingBeyondIt) {
  const fs::path root = fs::path(::testing::TempDir()) / "bridge_web_root";
  fs::create_directories(root / "assets");
  std::ofstream(root / "index.html") << "<!DOCTYPE html><title>console</title>";
  std::ofstream(root / "assets" / "app.js") << "console.log(1);";
  std::ofstream(root / ".secret.js") << "hidden";
  std::ofstream(root / "notes.txt") << "no type served";
  const fs::path outside = root.parent_path() / "outside.js";
  std::ofstream(outside) << "outside";

  Bridge bridge({"--web-root", root.string()});
  ASSERT_NE(bridge.port, 0) << bridge.process->stderr_text();
  EXPECT_EQ(http_get(bridge.port, "/").second, "<!DOCTYPE html><title>console</title>");
  EXPECT_EQ(http_get(bridge.port, "/index.html?token=x").first, 200);
  EXPECT_EQ(http_get(bridge.port, "/assets/app.js").second, "console.log(1);");
  EXPECT_EQ(http_get(bridge.port, "/.secret.js").first, 404);
  EXPECT_EQ(http_get(bridge.port, "/notes.txt").first, 404) << "only known file types";
  EXPECT_EQ(http_get(bridge.port, "/../outside.js").first, 404);
  EXPECT_EQ(http_get(bridge.port, "/assets/../../outside.js").first, 404);
  EXPECT_EQ(http_get(bridge.port, "/channels").first, 200) << "the channel list stays";

  auto bad = spawn_dds(
      {bin_path("ascento-bridge"), "--port", "0", "--web-root", (root / "assets").string()});
  EXPECT_EQ(bad.wait_for_exit(kTimeout), 64);
  EXPECT_NE(bad.stderr_text().find("no index.html"), std::string::npos) << bad.stderr_text();
}

// An operator's recording: the project's recorder on what the bridge serves, started and stopped
// over HTTP with the token; its state for anyone.
TEST(Bridge, OperatorsRecordWhatTheBridgeServes) {
  Bridge watching({});
  ASSERT_NE(watching.port, 0) << watching.process->stderr_text();
  EXPECT_EQ(http_post(watching.port, "/api/record/start").first, 403) << "commands off";
  EXPECT_EQ(json::parse(http_get(watching.port, "/api/record").second)["recording"], false);

  const fs::path dir = fs::path(::testing::TempDir()) / "bridge_recordings";
  fs::remove_all(dir);
  Bridge bridge({"--allow-commands", "--token", "s3cret", "--record-dir", dir.string()});
  ASSERT_NE(bridge.port, 0) << bridge.process->stderr_text();
  EXPECT_EQ(http_post(bridge.port, "/api/record/start").first, 401) << "no token";
  EXPECT_EQ(http_post(bridge.port, "/api/record/start?token=wrong").first, 401);
  EXPECT_EQ(http_get(bridge.port, "/api/record/start?token=s3cret").first, 404) << "GET";
  const auto [code, started] = http_post(bridge.port, "/api/record/start?token=s3cret");
  ASSERT_EQ(code, 200) << started;
  const json on = json::parse(started);
  EXPECT_EQ(on["recording"], true);
  const fs::path file = on["file"].get<std::string>();
  EXPECT_EQ(file.parent_path(), dir);
  EXPECT_EQ(http_post(bridge.port, "/api/record/start?token=s3cret").first, 409) << "one at a time";
  EXPECT_EQ(json::parse(http_get(bridge.port, "/api/record").second)["recording"], true);
  // robot_mode is among the recorded topics; the recorder reports "ready" in its log first.
  ASSERT_TRUE(wait_until(
      [&] {
        return ascento::process::read_text_file(file.string() + ".log").find("ready") !=
               std::string::npos;
      },
      kTimeout))
      << ascento::process::read_text_file(file.string() + ".log");
  auto pub = spawn_dds({bin_path("ascento-topic"), "pub", "robot_mode", "{mode: 3}", "--rate", "50",
                        "--count", "25"});
  EXPECT_EQ(pub.wait_for_exit(kTimeout), 0) << pub.stderr_text();
  const auto [stop_code, stopped] = http_post(bridge.port, "/api/record/stop?token=s3cret");
  ASSERT_EQ(stop_code, 200) << stopped;
  const json off = json::parse(stopped);
  EXPECT_EQ(off["recording"], false);
  EXPECT_EQ(off["exit_status"], 0) << ascento::process::read_text_file(file.string() + ".log");
  auto info = ChildProcess::spawn({bin_path("ascento-info"), file.string()});
  ASSERT_EQ(info.wait_for_exit(kTimeout), 0) << info.stderr_text();
  EXPECT_NE(info.stdout_text().find("robot_mode"), std::string::npos) << info.stdout_text();
}

TEST(Bridge, AdvertisesEveryManifestTopicWithItsIdl) {
  Bridge bridge({});
  ASSERT_NE(bridge.port, 0) << bridge.process->stderr_text();

  const auto [code, page] = http_get(bridge.port, "/channels");
  EXPECT_EQ(code, 200);
  EXPECT_NE(page.find("tm/imu"), std::string::npos) << page;
  EXPECT_EQ(http_get(bridge.port, "/nowhere").first, 404);

  Client refused(bridge.port, "/", "");
  EXPECT_FALSE(refused.connected()) << "no foxglove.websocket.v1 subprotocol offered";

  Client c(bridge.port);
  ASSERT_TRUE(c.connected()) << c.status;
  EXPECT_EQ(c.subprotocol_answer, "foxglove.websocket.v1");
  const auto info = c.wait_op("serverInfo");
  ASSERT_TRUE(info);
  EXPECT_EQ((*info)["supportedEncodings"], json::array({"cdr"}));
  for (const auto& cap : (*info)["capabilities"]) EXPECT_NE(cap, "clientPublish");
  const auto adv = c.wait_op("advertise");
  ASSERT_TRUE(adv);
  const auto& manifest = fw::TopicManifest::embedded();
  // Every manifest topic, and the Foxglove-native channels derived from the estimate, the ground
  // truth and the planner's map, pose and path.
  ASSERT_EQ((*adv)["channels"].size(), manifest.topics().size() + 7);
  for (const auto& [topic, schema] : std::vector<std::pair<std::string, std::string>>{
           {"foxglove/tf", "foxglove.FrameTransforms"},
           {"foxglove/scene", "foxglove.SceneUpdate"},
           {"foxglove/tf_truth", "foxglove.FrameTransforms"},
           {"foxglove/scene_truth", "foxglove.SceneUpdate"},
           {"foxglove/map", "foxglove.Grid"},
           {"foxglove/tf_map", "foxglove.FrameTransforms"},
           {"foxglove/path", "foxglove.SceneUpdate"}}) {
    const std::uint32_t id = channel_id(*adv, topic);
    ASSERT_NE(id, 0u) << topic;
    for (const auto& ch : (*adv)["channels"]) {
      if (ch["id"] != id) continue;
      EXPECT_EQ(ch["encoding"], "json") << topic;
      EXPECT_EQ(ch["schemaEncoding"], "jsonschema") << topic;
      EXPECT_EQ(ch["schemaName"], schema) << topic;
      EXPECT_EQ(json::parse(ch["schema"].get<std::string>())["title"], schema) << topic;
    }
  }
  std::set<std::uint32_t> ids;
  for (const auto& t : manifest.topics()) {
    const std::string dds = t.telemetry_dds_name.empty() ? t.dds_name : t.telemetry_dds_name;
    const std::uint32_t id = channel_id(*adv, dds);
    ASSERT_NE(id, 0u) << dds << " not advertised";
    ids.insert(id);
    for (const auto& ch : (*adv)["channels"]) {
      if (ch["id"] != id) continue;
      const auto& entry = TypeCatalog::embedded().at(t.type);
      EXPECT_EQ(ch["encoding"], "cdr") << dds;
      EXPECT_EQ(ch["schemaEncoding"], "omgidl") << dds;
      EXPECT_EQ(ch["schemaName"], entry.idl_name) << dds;
      EXPECT_EQ(ch["schema"], entry.flattened) << dds;
    }
  }
  EXPECT_EQ(ids.size(), manifest.topics().size()) << "channel ids are unique";
}

TEST(Bridge, ForwardsSubscribedSamplesUntilUnsubscribed) {
  Bridge bridge({"--full-rate"});
  ASSERT_NE(bridge.port, 0) << bridge.process->stderr_text();
  Client c(bridge.port);
  ASSERT_TRUE(c.connected());
  const auto adv = c.wait_op("advertise");
  ASSERT_TRUE(adv);
  const std::uint32_t imu = channel_id(*adv, "rt/imu");
  ASSERT_NE(imu, 0u);
  c.send_json({{"op", "subscribe"}, {"subscriptions", {{{"id", 7}, {"channelId", imu}}}}});

  auto pub = spawn_dds({bin_path("ascento-topic"), "pub", "imu", "{temperature_c: 42.5}", "--rate",
                        "50", "--count", "0"});
  const auto& imu_type = *TypeCatalog::embedded().at("ascento::msg::Imu").type;
  // Message Data frames of subscription `sub` from frame `from` on.
  auto samples = [&](std::uint32_t sub, std::size_t from) {
    std::vector<std::string> out;
    const auto f = c.frames();
    for (std::size_t i = from; i < f.size(); ++i)
      if (f[i].binary && f[i].data.size() > 13 && f[i].data[0] == 0x01 && u32(f[i].data, 1) == sub)
        out.push_back(f[i].data);
    return out;
  };
  ASSERT_TRUE(wait_until([&] { return samples(7, 0).size() >= 3; }, kTimeout))
      << bridge.process->stderr_text() << pub.stderr_text();
  for (const auto& s : samples(7, 0)) {
    std::vector<std::byte> payload(s.size() - 13);
    std::memcpy(payload.data(), s.data() + 13, payload.size());
    const YAML::Node v = ascento::cdr::decode(imu_type, payload);
    EXPECT_DOUBLE_EQ(v["temperature_c"].as<double>(), 42.5);
  }

  // Unsubscribe, then subscribe again under a new id: the bridge handles a client's messages in
  // order, so once id 8's samples arrive, none of id 7 may follow the status that marks the
  // point where the unsubscribe was handled.
  c.send_json({{"op", "unsubscribe"}, {"subscriptionIds", {7}}});
  c.send_json({{"op", "no_such_op_marker"}});
  std::size_t mark = 0;
  ASSERT_TRUE(c.wait_op("status", 0, &mark));
  c.send_json({{"op", "subscribe"}, {"subscriptions", {{{"id", 8}, {"channelId", imu}}}}});
  ASSERT_TRUE(wait_until([&] { return samples(8, mark).size() >= 5; }, kTimeout));
  EXPECT_TRUE(samples(7, mark).empty());
  pub.send_signal(SIGINT);
  EXPECT_EQ(pub.wait_for_exit(kTimeout), 0);
  bridge.process->send_signal(SIGTERM);
  EXPECT_EQ(bridge.process->wait_for_exit(kTimeout), 0) << bridge.process->stderr_text();
}

// The last JSON message data frame of subscription `sub` that client `c` got, if any.
std::optional<json> latest_json(Client& c, std::uint32_t sub) {
  const auto f = c.frames();
  for (auto it = f.rbegin(); it != f.rend(); ++it)
    if (it->binary && it->data.size() > 13 && it->data[0] == 0x01 && u32(it->data, 1) == sub)
      return json::parse(it->data.substr(13));
  return std::nullopt;
}

// foxglove/tf and foxglove/scene follow the estimate: the frame tree odom -> base_link -> body
// at the estimated pose and tilt, the body box at the leg height.
TEST(Bridge, FoxgloveNativeChannelsFollowTheEstimate) {
  Bridge bridge({"--full-rate"});
  ASSERT_NE(bridge.port, 0) << bridge.process->stderr_text();
  Client c(bridge.port);
  ASSERT_TRUE(c.connected());
  const auto adv = c.wait_op("advertise");
  ASSERT_TRUE(adv);
  c.send_json({{"op", "subscribe"},
               {"subscriptions",
                {{{"id", 1}, {"channelId", channel_id(*adv, "foxglove/tf")}},
                 {{"id", 2}, {"channelId", channel_id(*adv, "foxglove/scene")}}}}});
  auto pub = spawn_dds({bin_path("ascento-topic"), "pub", "state_estimate",
                        "{theta_rad: 0.2, x_m: 1.5, y_m: -0.5, gamma_rad: 0.3, h_m: 0.45}",
                        "--rate", "50", "--count", "0"});
  auto latest = [&](std::uint32_t sub) { return latest_json(c, sub); };
  ASSERT_TRUE(wait_until([&] { return latest(1) && latest(2); }, kTimeout))
      << bridge.process->stderr_text() << pub.stderr_text();
  std::map<std::string, json> frames;
  const json tf = *latest(1);
  for (const auto& t : tf["transforms"]) frames[t["child_frame_id"].get<std::string>()] = t;
  ASSERT_TRUE(frames.count("base_link") && frames.count("body") && frames.count("wheel_left"))
      << tf.dump();
  EXPECT_EQ(frames["base_link"]["parent_frame_id"], "odom");
  EXPECT_DOUBLE_EQ(frames["base_link"]["translation"]["x"].get<double>(), 1.5);
  EXPECT_DOUBLE_EQ(frames["base_link"]["translation"]["y"].get<double>(), -0.5);
  EXPECT_NEAR(frames["base_link"]["rotation"]["z"].get<double>(), std::sin(0.15), 1e-12);
  EXPECT_EQ(frames["body"]["parent_frame_id"], "base_link");
  EXPECT_NEAR(frames["body"]["rotation"]["y"].get<double>(), std::sin(0.1), 1e-12);
  EXPECT_NEAR(frames["body"]["rotation"]["w"].get<double>(), std::cos(0.1), 1e-12);
  EXPECT_NEAR(frames["wheel_left"]["translation"]["y"].get<double>(), 0.2, 1e-12);
  const json scene = *latest(2);
  ASSERT_EQ(scene["entities"].size(), 2u);
  EXPECT_EQ(scene["entities"][0]["frame_id"], "body");
  EXPECT_NEAR(scene["entities"][0]["cubes"][0]["pose"]["position"]["z"].get<double>(), 0.45 + 0.06,
              1e-12);
  EXPECT_EQ(scene["entities"][1]["cylinders"].size(), 2u);
  pub.send_signal(SIGINT);
  EXPECT_EQ(pub.wait_for_exit(kTimeout), 0);
}

// foxglove/map assembles the planner's map tiles into one foxglove.Grid, including the tiles sent
// before the client subscribed; foxglove/tf_map places the planner's pose in frame `map`.
TEST(Bridge, FoxgloveGridFromTheMapTilesAndThePlannersPose) {
  Bridge bridge({"--full-rate"});
  ASSERT_NE(bridge.port, 0) << bridge.process->stderr_text();
  Client c(bridge.port);
  ASSERT_TRUE(c.connected());
  const auto adv = c.wait_op("advertise");
  ASSERT_TRUE(adv);
  // A 64 x 64 map at 5 cm with its corner at (-1, -2): tile (1, 0) free (cells left 0), sent
  // before anyone subscribes to the grid.
  const std::string free_tile =
      "{revision: 1, resolution_m: 0.05, origin_x_m: -1.0, origin_y_m: -2.0, width_cells: 64, "
      "height_cells: 64, tile_x: 1, tile_y: 0}";
  auto tile = spawn_dds({bin_path("ascento-topic"), "pub", "map", free_tile, "--count", "1"});
  // It exits once the bridge's reader has acknowledged the sample.
  ASSERT_EQ(tile.wait_for_exit(kTimeout), 0) << tile.stderr_text();
  c.send_json({{"op", "subscribe"},
               {"subscriptions",
                {{{"id", 1}, {"channelId", channel_id(*adv, "foxglove/map")}},
                 {{"id", 2}, {"channelId", channel_id(*adv, "foxglove/tf_map")}}}}});
  // The next tile, (0, 1), occupied (cells 100), reaches a subscribed client as the whole map.
  std::string occupied = "[";
  for (int k = 0; k < 1024; ++k) occupied += k ? ", 100" : "100";
  occupied += "]";
  auto pub = spawn_dds({bin_path("ascento-topic"), "pub", "map",
                        "{revision: 2, resolution_m: 0.05, origin_x_m: -1.0, origin_y_m: -2.0, "
                        "width_cells: 64, height_cells: 64, tile_x: 0, tile_y: 1, cells: " +
                            occupied + "}",
                        "--rate", "5", "--count", "0"});
  auto status = spawn_dds({bin_path("ascento-topic"), "pub", "navigation_status",
                           "{x_m: 2.5, y_m: -1.0, gamma_rad: 1.0}", "--rate", "5", "--count", "0"});
  auto latest = [&](std::uint32_t sub) { return latest_json(c, sub); };
  ASSERT_TRUE(wait_until([&] { return latest(1) && latest(2); }, kTimeout))
      << bridge.process->stderr_text() << pub.stderr_text();
  const json g = *latest(1);  // the first grid sent: the earlier tile was in it already
  EXPECT_EQ(g["frame_id"], "map");
  EXPECT_EQ(g["column_count"], 64);  // both tiles seen: the whole 64 x 64 map
  EXPECT_DOUBLE_EQ(g["pose"]["position"]["x"].get<double>(), -1.0);
  EXPECT_DOUBLE_EQ(g["pose"]["position"]["y"].get<double>(), -2.0);
  // base64 of 64 x 64 INT8 cells: row 0 is tiles (0, 0) unknown (-1) and (1, 0) free (0); row
  // 32 begins with tile (0, 1), occupied (100).
  const std::string data = g["data"];
  EXPECT_EQ(data.size(), (64u * 64u + 2) / 3 * 4);
  const std::string a = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  auto byte = [&](std::size_t k) {  // the k-th decoded byte, as a signed cell
    const std::size_t q = k / 3 * 4;
    const std::uint32_t v = static_cast<std::uint32_t>(a.find(data[q])) << 18 |
                            static_cast<std::uint32_t>(a.find(data[q + 1])) << 12 |
                            static_cast<std::uint32_t>(a.find(data[q + 2])) << 6 |
                            static_cast<std::uint32_t>(a.find(data[q + 3]));
    return static_cast<int>(static_cast<std::int8_t>(v >> (16 - 8 * (k % 3)) & 0xFF));
  };
  EXPECT_EQ(byte(0), -1);
  EXPECT_EQ(byte(40), 0);
  EXPECT_EQ(byte(32 * 64 + 5), 100);
  EXPECT_EQ(byte(32 * 64 + 40), -1);
  const json t = (*latest(2))["transforms"][0];
  EXPECT_EQ(t["parent_frame_id"], "map");
  EXPECT_EQ(t["child_frame_id"], "planner/base_link");
  EXPECT_DOUBLE_EQ(t["translation"]["x"].get<double>(), 2.5);
  for (auto* p : {&pub, &status}) {
    p->send_signal(SIGINT);
    EXPECT_EQ(p->wait_for_exit(kTimeout), 0);
  }
}

// The bridge's resident memory [kB] (VmRSS), 0 if unreadable.
long rss_kb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  return 0;
}

// A client that stops reading loses the oldest samples once its queue is full: the bridge's
// memory stays bounded, and a client beside it that reads keeps getting the samples (most of
// them: on a loaded machine the DDS reader itself may lose some of a 2 kHz burst).
TEST(Bridge, AClientThatStopsReadingLosesSamplesNotTheBridgesMemory) {
  Bridge bridge({"--full-rate"});
  ASSERT_NE(bridge.port, 0) << bridge.process->stderr_text();
  Client reader(bridge.port);
  ASSERT_TRUE(reader.connected());
  const auto adv = reader.wait_op("advertise");
  ASSERT_TRUE(adv);
  const std::uint32_t path = channel_id(*adv, "rt/path");
  ASSERT_NE(path, 0u);
  const std::string subscribe =
      json{{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", path}}}}}.dump();
  reader.send_text(subscribe);

  // The stalled client: subscribes, then never reads again.
  asio::io_context ioc;
  websocket::stream<tcp::socket> stalled(ioc);
  stalled.next_layer().connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), bridge.port));
  stalled.set_option(websocket::stream_base::decorator([](websocket::request_type& r) {
    r.set(http::field::sec_websocket_protocol, "foxglove.websocket.v1");
  }));
  stalled.handshake("127.0.0.1", "/");
  stalled.write(asio::buffer(subscribe));
  // The subscriptions are in once the bridge has answered a later message of the reader (one io
  // thread takes both sockets' messages as they come).
  reader.send_json({{"op", "no_such_op_marker"}});
  ASSERT_TRUE(reader.wait_op("status"));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));

  const long rss_before = rss_kb(bridge.process->pid());
  // 10,000 paths of 3 kB at 2 kHz: 31 MB, several times what the socket buffers and the queue
  // (1024 frames or 8 MiB) hold.
  auto pub = spawn_dds({bin_path("ascento-topic"), "pub", "path", "{num_points: 128}", "--rate",
                        "2000", "--count", "10000"});
  EXPECT_EQ(pub.wait_for_exit(kTimeout * 4), 0) << pub.stderr_text();
  const long rss_after = rss_kb(bridge.process->pid());
#if defined(__SANITIZE_ADDRESS__)
  // AddressSanitizer keeps freed blocks in its quarantine (256 MB): the RSS says nothing about
  // the bridge's queue in that build. The plain build checks the bound.
  constexpr bool kRssBounded = false;
#else
  constexpr bool kRssBounded = true;
#endif
  if (kRssBounded) {
    EXPECT_LT(rss_after - rss_before, 48 * 1024)
        << "kB grown: " << rss_before << " -> " << rss_after;
  }
  std::size_t got = 0;
  ASSERT_TRUE(wait_until(
      [&] {
        got = 0;
        for (const auto& f : reader.frames())
          if (f.binary && f.data.size() > 13 && f.data[0] == 0x01 && u32(f.data, 1) == 1) ++got;
        return got >= 7000;
      },
      kTimeout))
      << "the reading client got " << got << " of 10000";
  beast::error_code ec;
  stalled.next_layer().close(ec);
  const std::regex dropped("a client closed; ([0-9]+) frame\\(s\\) dropped");
  std::smatch m;
  std::string err;
  ASSERT_TRUE(wait_until(
      [&] {
        err = bridge.process->stderr_text();
        return std::regex_search(err, m, dropped);
      },
      kTimeout))
      << err;
  EXPECT_GT(std::stoll(m[1]), 1000) << err;
}

TEST(Bridge, SimClockGivesTimeFramesAndTheTimeCapability) {
  Bridge bridge({});
  ASSERT_NE(bridge.port, 0) << bridge.process->stderr_text();
  auto pub = spawn_dds({bin_path("ascento-topic"), "pub", "clock",
                        "{header: {stamp_ns: 5000000000}}", "--rate", "100", "--count", "0"});
  Client c(bridge.port);
  ASSERT_TRUE(c.connected());
  // Time frames: opcode 0x02, uint64 LE sim time [ns], from the clock's stamps (5 s onwards).
  ASSERT_TRUE(wait_until(
      [&] {
        for (const auto& f : c.frames()) {
          if (!f.binary || f.data.size() != 9 || f.data[0] != 0x02) continue;
          const std::uint64_t t = u32(f.data, 1) | std::uint64_t{u32(f.data, 5)} << 32;
          if (t >= 5'000'000'000ull) return true;
        }
        return false;
      },
      kTimeout))
      << bridge.process->stderr_text() << pub.stderr_text();
  Client later(bridge.port);
  ASSERT_TRUE(later.connected());
  const auto info = later.wait_op("serverInfo");
  ASSERT_TRUE(info);
  EXPECT_NE((*info)["capabilities"].dump().find("\"time\""), std::string::npos) << info->dump();
  pub.send_signal(SIGINT);
  EXPECT_EQ(pub.wait_for_exit(kTimeout), 0);
}

TEST(Bridge, BadInputGetsAStatusError) {
  Bridge bridge({"--max-message-bytes", "4096"});
  ASSERT_NE(bridge.port, 0) << bridge.process->stderr_text();
  Client c(bridge.port);
  ASSERT_TRUE(c.connected());
  ASSERT_TRUE(c.wait_op("advertise"));
  struct Case {
    std::function<void()> send;
    std::string expect;
  };
  const std::vector<Case> cases = {
      {[&] { c.send_text("{not json"); }, "malformed JSON"},
      {[&] { c.send_text("[1, 2]"); }, "'op'"},
      {[&] {
         c.send_json({{"op", "frobnicate"}});
       },
       "unknown op 'frobnicate'"},
      {[&] {
         c.send_json({{"op", "subscribe"}, {"subscriptions", "x"}});
       },
       "subscribe: malformed"},
      {[&] {
         c.send_json({{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", 9999}}}}});
       },
       "unknown channel id 9999"},
      {[&] {
         c.send_json({{"op", "unsubscribe"}, {"subscriptionIds", {424242}}});
       },
       "unknown subscription id 424242"},
      {[&] { c.send_json(advertise_operator_command(1)); }, "does not accept commands"},
      {[&] { c.send_binary(client_message(1, std::vector<std::byte>(40))); },
       "does not accept commands"},
      {[&] { c.send_text(std::string(5000, ' ')); }, "over --max-message-bytes 4096"},
  };
  for (const auto& k : cases) {
    const std::size_t from = c.count();
    k.send();
    EXPECT_NE(c.next_error(from).find(k.expect), std::string::npos) << k.expect;
  }
  EXPECT_TRUE(bridge.process->running()) << bridge.process->stderr_text();
}

// A reader of operator_command in this process.
struct CommandListener : fw::Node {
  explicit CommandListener(fw::Context& ctx) : fw::Node(ctx, "bridge_test_listener") {
    subscribe(topics::kOperatorCommand,
              [this](const data::OperatorCommand& c, const fw::SampleMeta&) {
                std::lock_guard<std::mutex> l(m);
                received.push_back(c);
              });
  }
  std::vector<data::OperatorCommand> commands() {
    std::lock_guard<std::mutex> l(m);
    return received;
  }
  std::mutex m;
  std::vector<data::OperatorCommand> received;
};

TEST(Bridge, ClientPublishNeedsTheTokenAndIsRestamped) {
  fw::Context ctx(ascento::record::test::context_options("bridge_test"));
  CommandListener listener(ctx);
  listener.activate();

  Bridge bridge({"--allow-commands", "--token", "s3cret", "--max-message-bytes", "4096"});
  ASSERT_NE(bridge.port, 0) << bridge.process->stderr_text();
  EXPECT_EQ(upgrade_status(bridge.port, "/?token=wrong"), 401);
  EXPECT_FALSE(Client(bridge.port, "/?token=wrong").connected());
  // Without a token a client watches: no clientPublish, its advertisements refused.
  Client observer(bridge.port, "/");
  ASSERT_TRUE(observer.connected()) << observer.status;
  const auto observer_info = observer.wait_op("serverInfo");
  ASSERT_TRUE(observer_info);
  EXPECT_EQ(observer_info->at("capabilities").dump().find("clientPublish"), std::string::npos);
  EXPECT_EQ(observer_info->at("metadata").at("role"), "observer");
  ASSERT_TRUE(observer.wait_op("advertise"));
  std::size_t observed = observer.count();
  observer.send_json(advertise_operator_command(1));
  EXPECT_NE(observer.next_error(observed).find("is an observer"), std::string::npos);
  observed = observer.count();
  observer.send_binary(client_message(1, std::vector<std::byte>(40)));
  EXPECT_NE(observer.next_error(observed).find("may not publish"), std::string::npos);
  Client c(bridge.port, "/?token=s3cret");
  ASSERT_TRUE(c.connected()) << c.status;
  const auto info = c.wait_op("serverInfo");
  ASSERT_TRUE(info);
  EXPECT_NE(info->dump().find("clientPublish"), std::string::npos) << info->dump();
  EXPECT_EQ(info->at("metadata").at("role"), "operator");
  ASSERT_TRUE(c.wait_op("advertise"));

  // Refused advertisements and messages: each a status, nothing published.
  std::size_t from = c.count();
  c.send_json(
      {{"op", "advertise"}, {"channels", {{{"id", 5}, {"topic", "imu"}, {"encoding", "cdr"}}}}});
  EXPECT_NE(c.next_error(from).find("may publish on"), std::string::npos);
  from = c.count();
  c.send_json({{"op", "advertise"},
               {"channels", {{{"id", 6}, {"topic", "operator_command"}, {"encoding", "json"}}}}});
  EXPECT_NE(c.next_error(from).find("expected cdr"), std::string::npos);
  c.send_json(advertise_operator_command(1));
  const auto& type = TypeCatalog::embedded().at("ascento::msg::OperatorCommand");
  from = c.count();
  c.send_binary(client_message(99, std::vector<std::byte>(40)));
  EXPECT_NE(c.next_error(from).find("unknown client channel id 99"), std::string::npos);
  from = c.count();
  c.send_binary(client_message(1, std::vector<std::byte>(type.max_payload + 1)));
  EXPECT_NE(c.next_error(from).find("at most"), std::string::npos);
  from = c.count();
  c.send_binary(client_message(
      1, {std::byte{0}, std::byte{1}, std::byte{0}, std::byte{0}, std::byte{1}, std::byte{2}}));
  EXPECT_NE(c.next_error(from).find("not a ascento::msg::OperatorCommand"), std::string::npos);
  from = c.count();
  c.send_binary(client_message(1, ascento::cdr::encode(*type.type, YAML::Load("{v_m_s: .nan}"))));
  EXPECT_NE(c.next_error(from).find("v_m_s is not a finite number"), std::string::npos);
  from = c.count();
  c.send_binary(
      client_message(1, ascento::cdr::encode(*type.type, YAML::Load("{omega_rad_s: -.inf}"))));
  EXPECT_NE(c.next_error(from).find("omega_rad_s is not a finite number"), std::string::npos);
  from = c.count();
  c.send_binary(std::string("\x07\x01\x00\x00\x00", 5));
  EXPECT_NE(c.next_error(from).find("unknown opcode 7"), std::string::npos);

  // A good one, stamped by the bridge on this machine's monotonic clock. The bridge's writer may
  // not have discovered this reader yet (samples written before that reach nobody): send until
  // one arrives.
  const std::int64_t before = fw::monotonic_ns();
  const auto good = client_message(
      1,
      ascento::cdr::encode(*type.type, YAML::Load("{header: {stamp_ns: 1, seq: 3}, v_m_s: 0.25}")));
  ASSERT_TRUE(wait_until(
      [&] {
        if (!listener.commands().empty()) return true;
        c.send_binary(good);
        return wait_until([&] { return !listener.commands().empty(); }, 0.5);
      },
      kTimeout))
      << bridge.process->stderr_text();
  const std::int64_t after = fw::monotonic_ns();
  // The header is the bridge's: its stamp, its sequence for the writer, and the source id it gave
  // this client (serverInfo's metadata), whatever the client wrote there.
  const std::string source_id = info->at("metadata").at("source_id").get<std::string>();
  std::int64_t last_seq = -1;
  for (const auto& got : listener.commands()) {
    EXPECT_DOUBLE_EQ(got.v_m_s, 0.25) << "only the good sample is published";
    EXPECT_EQ(std::to_string(got.header.source_id), source_id);
    EXPECT_GT(static_cast<std::int64_t>(got.header.seq), last_seq);
    last_seq = got.header.seq;
    EXPECT_GE(got.header.stamp_ns, before);
    EXPECT_LE(got.header.stamp_ns, after);
  }
  // Another client is another source.
  Client other(bridge.port, "/?token=s3cret");
  ASSERT_TRUE(other.connected()) << other.status;
  const auto other_info = other.wait_op("serverInfo");
  ASSERT_TRUE(other_info);
  EXPECT_NE(other_info->at("metadata").at("source_id").get<std::string>(), source_id);
  listener.shutdown();
}

}  // namespace
