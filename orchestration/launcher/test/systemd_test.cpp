// systemd integration: the generated units pass `systemd-analyze verify`, and nodes and the
// launcher speak the notification protocol (READY, WATCHDOG, STOPPING) on a socket this test
// listens on, as systemd would.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "ascento/launch/deployment.hpp"
#include "ascento/launch/systemd.hpp"
#include "ascento/testing/process.hpp"

using ascento::testing::bin_path;
using ascento::testing::ChildProcess;
using ascento::testing::read_text_file;

namespace {

int run(const std::string& cmd, std::string* out) {
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  char buf[512];
  out->clear();
  while (fgets(buf, sizeof(buf), p)) *out += buf;
  return pclose(p);
}

class NotifySocket {
 public:
  NotifySocket() {
    path_ = ascento::testing::make_temp_dir("notify") + "/notify.sock";
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::snprintf(a.sun_path, sizeof(a.sun_path), "%s", path_.c_str());
    if (bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0)
      throw std::runtime_error("bind");
    timeval tv{0, 200'000};
    setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
  }
  ~NotifySocket() { close(fd_); }
  const std::string& path() const { return path_; }
  // Messages received within `seconds`.
  std::vector<std::string> receive_for(double seconds) {
    std::vector<std::string> out;
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    char buf[1024];
    while (std::chrono::steady_clock::now() < end) {
      const ssize_t n = recv(fd_, buf, sizeof(buf), 0);
      if (n > 0) out.emplace_back(buf, static_cast<std::size_t>(n));
    }
    return out;
  }

 private:
  std::string path_;
  int fd_ = -1;
};

int count(const std::vector<std::string>& v, const std::string& what) {
  int n = 0;
  for (const auto& m : v) n += m.find(what) != std::string::npos;
  return n;
}

}  // namespace

TEST(Systemd, GeneratedUnitsPassSystemdAnalyzeVerify) {
  const std::string dir = ascento::testing::make_temp_dir("units");
  const std::string file = dir + "/robot.yaml";
  std::ofstream(file) << R"(deployment:
  name: robot
  processes:
    - {name: pong, executable: ascento_pong, realtime: {priority: 40, cpus: [1], mlockall: true},
       respawn: {policy: on_failure, max_restarts: 3, backoff_s: 0.5}, env: {NOTE: "a b"}}
    - {name: ping, executable: ascento_ping, after: [pong], params: {ping.count: "100"}}
)";
  const auto d = ascento::launch::load_deployment(file, ascento::testing::source_path(""));
  const auto written = ascento::launch::write_systemd_units(
      d, std::string(std::getenv("ASCENTO_BUILD_DIR")) + "/bin", dir + "/units");
  ASSERT_EQ(written.size(), 3u);
  const std::string pong = read_text_file(dir + "/units/ascento-robot-pong.service");
  for (const char* line : {"Type=notify", "Restart=on-failure", "RestartSec=0.5", "WatchdogSec=2",
                           "CPUSchedulingPolicy=fifo", "CPUSchedulingPriority=40", "LimitRTPRIO=40",
                           "LimitMEMLOCK=infinity", "CPUAffinity=1", "KillSignal=SIGINT",
                           "Environment=\"ASCENTO_MLOCKALL=1\"", "Environment=\"NOTE=a b\""}) {
    EXPECT_NE(pong.find(std::string(line) + "\n"), std::string::npos) << line << "\n" << pong;
  }
  const std::string ping = read_text_file(dir + "/units/ascento-robot-ping.service");
  EXPECT_NE(ping.find("Requires=ascento-robot-pong.service"), std::string::npos);
  std::string out;
  const std::string verify = "SYSTEMD_UNIT_PATH=" + dir + "/units: systemd-analyze verify " + dir +
                             "/units/*.service " + dir + "/units/*.target";
  EXPECT_EQ(run(verify, &out), 0) << out;
  EXPECT_EQ(out, "") << "systemd-analyze had remarks";
  // The check can fail: a bad setting is remarked on (and ignored by systemd), which the
  // empty-output expectation above would catch.
  std::ofstream(dir + "/units/ascento-robot-ping.service", std::ios::app)
      << "[Service]\nRestart=sometimes\n";
  run(verify, &out);
  EXPECT_NE(out.find("Failed to parse service restart specifier"), std::string::npos) << out;
}

TEST(Systemd, NodeNotifiesReadyWatchdogAndStopping) {
  NotifySocket sock;
  auto pong = ChildProcess::spawn({bin_path("ascento_pong")},
                                  {"NOTIFY_SOCKET=" + sock.path(), "WATCHDOG_USEC=1000000"});
  const auto msgs = sock.receive_for(1.5);
  EXPECT_EQ(count(msgs, "READY=1"), 1);
  // Heartbeats are 10 Hz; the watchdog rides on them.
  EXPECT_GE(count(msgs, "WATCHDOG=1"), 5);
  pong.send_signal(SIGSTOP);  // a hung process stops feeding the watchdog
  sock.receive_for(0.3);
  EXPECT_EQ(count(sock.receive_for(0.7), "WATCHDOG=1"), 0);
  pong.send_signal(SIGCONT);
  pong.send_signal(SIGINT);
  const auto tail = sock.receive_for(1.0);
  EXPECT_EQ(count(tail, "STOPPING=1"), 1);
  EXPECT_EQ(pong.wait_for_exit(10), 0);
}

TEST(Systemd, LauncherNotifiesReadyOnceEveryProcessIsReady) {
  NotifySocket sock;
  const std::string dir = ascento::testing::make_temp_dir("launchnotify");
  std::ofstream(dir + "/d.yaml")
      << "deployment:\n  name: n\n  processes:\n    - {name: pong, executable: ascento_pong}\n";
  auto l =
      ChildProcess::spawn({bin_path("ascento-launch"), dir + "/d.yaml", "--log-dir", dir + "/log"},
                          {"NOTIFY_SOCKET=" + sock.path(), "WATCHDOG_USEC=400000"});
  const auto msgs = sock.receive_for(2.0);
  EXPECT_EQ(count(msgs, "READY=1"), 1);
  EXPECT_GE(count(msgs, "WATCHDOG=1"), 3);
  // The child does not inherit the launcher's socket: every READY is the launcher's.
  EXPECT_EQ(read_text_file(dir + "/log/launch.log").find("pong is ready") <
                read_text_file(dir + "/log/launch.log").find("all processes ready"),
            true);
  l.send_signal(SIGINT);
  EXPECT_EQ(l.wait_for_exit(20), 0);
}
