// The launcher against real processes: order and readiness, respawn, fatal failures, shutdown
// escalation, orphans and shared memory, heartbeat stalls, real-time settings, bad files.
#include <gtest/gtest.h>
#include <sched.h>
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "ascento/launch/deployment.hpp"
#include "ascento/testing/process.hpp"

namespace fs = std::filesystem;
using namespace ascento::testing;  // child processes, their files, waits

namespace {

std::string test_bin() {
  return std::string(std::getenv("ASCENTO_BUILD_DIR")) + "/test_bin/launch_test_process";
}

struct Run {
  std::string dir;
  std::string file;
  ChildProcess launcher;
  std::string log() const { return read_text_file(dir + "/log/launch.log"); }
  std::string process_log(const std::string& name) const {
    return read_text_file(dir + "/log/" + name + ".log");
  }
};

Run launch(const std::string& tag, const std::string& yaml, std::vector<std::string> extra = {}) {
  const std::string dir = ascento::testing::make_temp_dir(tag);
  const std::string file = dir + "/deployment.yaml";
  std::ofstream(file) << yaml;
  std::vector<std::string> argv = {bin_path("ascento-launch"), file, "--log-dir", dir + "/log"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return Run{dir, file, ChildProcess::spawn(argv)};
}

bool alive(pid_t pid) { return kill(pid, 0) == 0 || errno != ESRCH; }

std::vector<pid_t> started_pids(const std::string& log, const std::string& name) {
  std::vector<pid_t> out;
  const std::regex re("started " + name + " \\(pid ([0-9]+)\\)");
  for (auto it = std::sregex_iterator(log.begin(), log.end(), re); it != std::sregex_iterator();
       ++it) {
    out.push_back(std::stoi((*it)[1]));
  }
  return out;
}

std::vector<std::string> fastdds_shm_files() {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator("/dev/shm")) {
    const auto n = e.path().filename().string();
    if (n.find("fastrtps") != std::string::npos || n.find("fast_datasharing") != std::string::npos)
      out.push_back(n);
  }
  return out;
}

}  // namespace

TEST(Launcher, StartsInOrderAfterReadinessAndEndsWithTheEndingProcess) {
  auto r = launch("order", R"(deployment:
  name: order
  processes:
    - {name: ping, executable: ascento_ping, after: [pong], ends_deployment: true, params: {ping.count: "500"}}
    - {name: pong, executable: ascento_pong}
)");
  const auto rc = r.launcher.wait_for_exit(60);
  ASSERT_TRUE(rc.has_value()) << r.log();
  EXPECT_EQ(*rc, 0) << r.log();
  const std::string log = r.log();
  const auto pong_ready = log.find("pong is ready (heartbeat)");
  const auto ping_started = log.find("started ping");
  ASSERT_NE(pong_ready, std::string::npos) << log;
  ASSERT_NE(ping_started, std::string::npos) << log;
  EXPECT_LT(pong_ready, ping_started) << "ping started before pong was ready\n" << log;
  // Output is prefixed on the launcher's stdout and kept per process.
  EXPECT_NE(r.launcher.stdout_text().find("[ping] {\"node\": \"ping\""), std::string::npos);
  EXPECT_NE(r.process_log("ping").find("\"round_trips\": 500"), std::string::npos);
  EXPECT_NE(log.find("pong (pid"), std::string::npos);
  EXPECT_NE(r.process_log("pong").find("signal 2: shutting down"), std::string::npos)
      << "pong not stopped by SIGINT";
}

TEST(Launcher, RespawnsACrashingProcessUpToItsLimitThenBringsAllDown) {
  const std::string count = ascento::testing::make_temp_dir("count") + "/starts";
  auto r = launch("respawn", R"(deployment:
  name: respawn
  processes:
    - {name: pong, executable: ascento_pong}
    - name: crasher
      executable: )" + test_bin() +
                                 R"(
      args: [crash, "100", "3", ")" +
                                 count + R"("]
      ready: started
      respawn: {policy: on_failure, max_restarts: 2, backoff_s: 0.1}
)");
  const auto rc = r.launcher.wait_for_exit(60);
  ASSERT_TRUE(rc.has_value());
  EXPECT_EQ(*rc, 1) << r.log();
  std::istringstream starts(read_text_file(count));
  int n = 0;
  for (std::string l; std::getline(starts, l);) ++n;
  EXPECT_EQ(n, 3) << "one start and two restarts\n" << r.log();
  const std::string log = r.log();
  EXPECT_NE(log.find("respawning crasher in 0.100 s (restart 1 of 2)"), std::string::npos) << log;
  EXPECT_NE(log.find("respawning crasher in 0.200 s (restart 2 of 2)"), std::string::npos) << log;
  EXPECT_NE(log.find("crasher failed after 2 restarts and is fatal"), std::string::npos) << log;
  EXPECT_NE(r.process_log("crasher").find("E crashing with status 3"), std::string::npos);
  // The rest was shut down cleanly.
  EXPECT_NE(r.process_log("pong").find("signal 2: shutting down"), std::string::npos);
  EXPECT_NE(log.find("pong (pid"), std::string::npos);
}

TEST(Launcher, NonFatalFailureLeavesTheRestRunning) {
  const std::string count = ascento::testing::make_temp_dir("count") + "/starts";
  auto r = launch("nonfatal", R"(deployment:
  name: nonfatal
  processes:
    - {name: pong, executable: ascento_pong}
    - {name: helper, executable: )" +
                                  test_bin() + R"(, args: [crash, "50", "4", ")" + count +
                                  R"("], ready: started, fatal: false}
)");
  ASSERT_TRUE(
      wait_until([&] { return r.log().find("helper failed; not fatal") != std::string::npos; }, 30))
      << r.log();
  EXPECT_TRUE(r.launcher.running());
  r.launcher.send_signal(SIGINT);
  EXPECT_EQ(r.launcher.wait_for_exit(30), 0);
}

TEST(Launcher, EscalatesToSigtermAndSigkillAndLeavesNoOrphans) {
  const std::string pidfile = ascento::testing::make_temp_dir("pid") + "/grandchild";
  auto r =
      launch("escalate", R"(deployment:
  name: escalate
  shutdown: {sigint_timeout_s: 0.5, sigterm_timeout_s: 0.5}
  processes:
    - {name: stubborn, executable: )" +
                             test_bin() + R"(, args: [stubborn], ready: started}
    - {name: parent, executable: )" +
                             test_bin() + R"(, args: [parent, ")" + pidfile + R"("], ready: started}
    - {name: pong, executable: ascento_pong}
)");
  ASSERT_TRUE(
      wait_until([&] { return r.log().find("all processes ready") != std::string::npos; }, 30))
      << r.log();
  ASSERT_TRUE(wait_until([&] { return !read_text_file(pidfile).empty(); }, 10));
  const pid_t grandchild = std::stoi(read_text_file(pidfile));
  const auto stubborn = started_pids(r.log(), "stubborn");
  const auto pong = started_pids(r.log(), "pong");
  ASSERT_EQ(stubborn.size(), 1u);
  r.launcher.send_signal(SIGTERM);
  const auto rc = r.launcher.wait_for_exit(30);
  ASSERT_TRUE(rc.has_value());
  EXPECT_EQ(*rc, 0);
  const std::string log = r.log();
  EXPECT_NE(log.find("stubborn ignored SIGINT"), std::string::npos) << log;
  EXPECT_FALSE(alive(stubborn[0]));
  EXPECT_FALSE(alive(pong[0]));
  // The grandchild was in its parent's process group, and went with it.
  EXPECT_TRUE(wait_until([&] { return !alive(grandchild); }, 5)) << "orphan " << grandchild;
}

TEST(Launcher, KilledChildrenAndLauncherLeaveNoProcessesOrSharedMemory) {
  // Shared-memory transport and data-sharing, so that a SIGKILL leaves files behind.
  auto r = launch("kill", R"(deployment:
  name: kill
  participant_profile: ascento.participant.shm
  qos_variant: ds
  processes:
    - {name: pong, executable: ascento_pong}
    - {name: pong2, executable: ascento_pong, nodes: ["pong:pong2"]}
)");
  ASSERT_TRUE(
      wait_until([&] { return r.log().find("all processes ready") != std::string::npos; }, 30))
      << r.log();
  const auto pong2 = started_pids(r.log(), "pong2");
  ASSERT_EQ(pong2.size(), 1u);
  kill(pong2[0], SIGKILL);
  ASSERT_TRUE(
      wait_until([&] { return r.log().find("exited with status 137") != std::string::npos; }, 10));
  EXPECT_NE(r.log().find("stale shared-memory files"), std::string::npos) << r.log();
  r.launcher.send_signal(SIGINT);
  EXPECT_EQ(r.launcher.wait_for_exit(30), 1) << "pong2 failed and is fatal (no respawn)\n"
                                             << r.log();
  for (pid_t p : started_pids(r.log(), "pong")) EXPECT_FALSE(alive(p));
  if (!std::getenv("ASCENTO_SHARED_SHM")) {
    std::string left;
    for (const auto& f : fastdds_shm_files()) left += f + " ";
    EXPECT_EQ(left, "");
  }

  // The launcher itself killed: its children die with it (PR_SET_PDEATHSIG).
  auto r2 = launch("kill2", R"(deployment:
  name: kill2
  processes:
    - {name: pong, executable: ascento_pong}
)");
  ASSERT_TRUE(
      wait_until([&] { return r2.log().find("all processes ready") != std::string::npos; }, 30));
  const auto p = started_pids(r2.log(), "pong");
  ASSERT_EQ(p.size(), 1u);
  r2.launcher.send_signal(SIGKILL);
  r2.launcher.wait_for_exit(10);
  EXPECT_TRUE(wait_until([&] { return !alive(p[0]); }, 5)) << "orphan pong " << p[0];
}

TEST(Launcher, ASilentNodeIsReportedAndRestarted) {
  auto r = launch("stall", R"(deployment:
  name: stall
  processes:
    - name: pong
      executable: ascento_pong
      heartbeat_timeout_s: 0.5
      respawn: {policy: on_failure, max_restarts: 1, backoff_s: 0.1}
)");
  ASSERT_TRUE(
      wait_until([&] { return r.log().find("all processes ready") != std::string::npos; }, 30))
      << r.log();
  const auto first = started_pids(r.log(), "pong");
  ASSERT_EQ(first.size(), 1u);
  kill(first[0], SIGSTOP);  // alive, but silent
  ASSERT_TRUE(wait_until([&] { return started_pids(r.log(), "pong").size() == 2; }, 20)) << r.log();
  const std::string log = r.log();
  EXPECT_NE(log.find("node pong stopped beating"), std::string::npos) << log;
  EXPECT_NE(log.find("respawning pong"), std::string::npos) << log;
  EXPECT_FALSE(alive(first[0]));
  r.launcher.send_signal(SIGINT);
  EXPECT_EQ(r.launcher.wait_for_exit(30), 0);
}

TEST(Launcher, AppliesRealtimeSettingsOrReportsThem) {
  auto r = launch("rt", R"(deployment:
  name: rt
  processes:
    - name: pong
      executable: ascento_pong
      realtime: {priority: 10, cpus: [0], mlockall: true}
)");
  ASSERT_TRUE(
      wait_until([&] { return r.log().find("all processes ready") != std::string::npos; }, 30))
      << r.log();
  const auto p = started_pids(r.log(), "pong");
  ASSERT_EQ(p.size(), 1u);
  const std::string log = r.log();
  const std::string plog = r.process_log("pong");
  cpu_set_t set;
  ASSERT_EQ(sched_getaffinity(p[0], sizeof(set), &set), 0);
  EXPECT_TRUE(CPU_ISSET(0, &set));
  EXPECT_EQ(CPU_COUNT(&set), 1);
  if (log.find("SCHED_FIFO not applied") == std::string::npos) {
    EXPECT_EQ(sched_getscheduler(p[0]), SCHED_FIFO) << log;
    sched_param sp{};
    sched_getparam(p[0], &sp);
    EXPECT_EQ(sp.sched_priority, 10);
  }
  // mlockall happens in the process; refused it says so.
  const std::string status = read_text_file("/proc/" + std::to_string(p[0]) + "/status");
  const std::regex locked("VmLck:\\s+([0-9]+) kB");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(status, m, locked));
  if (plog.find("mlockall refused") == std::string::npos) {
    EXPECT_GT(std::stoi(m[1]), 0) << status;
  }
  r.launcher.send_signal(SIGINT);
  EXPECT_EQ(r.launcher.wait_for_exit(30), 0);
}

TEST(Launcher, BadDeploymentFilesAreRefusedWithFileAndLine) {
  auto check = [](const std::string& yaml, const std::string& expected_tail) {
    auto r = launch("bad", yaml);
    const auto rc = r.launcher.wait_for_exit(20);
    ASSERT_TRUE(rc.has_value());
    EXPECT_EQ(*rc, 2);
    const std::string err = r.launcher.stderr_text();
    EXPECT_NE(err.find(r.file + ":"), std::string::npos) << err;
    EXPECT_NE(err.find(expected_tail), std::string::npos) << err;
  };
  check(
      "deployment:\n  name: x\n  processes:\n    - {name: a, executable: ascento_pong, respawn: "
      "{policy: sometimes}}\n",
      ":4: deployment.processes[0].respawn.policy: must be never or on_failure (got 'sometimes')");
  check(
      "deployment:\n  name: x\n  processes:\n    - {name: a, executable: ascento_pong, after: "
      "[b]}\n",
      ":4: deployment.processes[0].after: names no process of this deployment: 'b'");
  check(
      "deployment:\n  name: x\n  processes:\n    - {name: a, executable: ascento_pong, after: "
      "[b]}\n    - {name: b, executable: ascento_pong, after: [a]}\n",
      "dependency cycle");
  check(
      "deployment:\n  name: x\n  processes:\n    - {name: a, executable: ascento_pong, restart: "
      "always}\n",
      ":4: deployment.processes[0].restart: unknown key");
  check("deployment:\n  name: x\n  processes:\n    - {name: a, executable: no_such_program}\n",
        "deployment.processes[0]: no such executable");
}

TEST(Launcher, DiscoveryServerDeploymentFindsPeersThroughTheServer) {
  // Port from the domain, so parallel runs do not collide.
  const int port = 20000 + std::atoi(std::getenv("ASCENTO_DOMAIN_ID"));
  auto r = launch("dserver", R"(deployment:
  name: dserver
  discovery: {mode: server, server: "127.0.0.1:)" +
                                 std::to_string(port) + R"("}
  processes:
    - {name: server, executable: /usr/bin/fastdds, args: [discovery, -i, "0", -l, 127.0.0.1, -p, ")" +
                                 std::to_string(port) + R"("], ready: started}
    - {name: pong, executable: ascento_pong, after: [server]}
    - {name: ping, executable: ascento_ping, after: [pong], ends_deployment: true, params: {ping.count: "300"}}
)");
  const auto rc = r.launcher.wait_for_exit(60);
  ASSERT_TRUE(rc.has_value()) << r.log();
  EXPECT_EQ(*rc, 0) << r.log();
  EXPECT_NE(r.process_log("ping").find("\"round_trips\": 300"), std::string::npos);
  const std::string xml = read_text_file(r.dir + "/log/dds_profiles.xml");
  EXPECT_NE(xml.find("<discoveryProtocol>CLIENT</discoveryProtocol>"), std::string::npos);
}
