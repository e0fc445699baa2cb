// DDS Security on the command path, with real processes: `ascento security init` for the sim
// deployment, the real supervisor as its identity, and `ascento topic pub` as every kind of
// participant that might try to command the robot. What reached the supervisor is read from
// its own heartbeat (the delivery count of its operator_command subscription, `ascento topic
// latency`), by a participant with the observer's credentials.
#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include "ascento/testing/process.hpp"

namespace {

namespace fs = std::filesystem;
using ascento::testing::bin_path;
using ascento::testing::ChildProcess;
using ascento::testing::source_path;

// The deployment's credentials; a second CA's; a copy of the first from before a revocation.
std::string g_dir, g_rogue, g_stale;

// Runs a command to its end; its stdout and stderr.
struct Ran {
  int code = -1;
  std::string out, err;
};
Ran run(const std::vector<std::string>& argv, const std::vector<std::string>& env = {},
        double timeout_s = 60) {
  auto p = ChildProcess::spawn(argv, env);
  Ran r;
  r.code = p.wait_for_exit(timeout_s).value_or(-1);
  r.out = p.stdout_text();
  r.err = p.stderr_text();
  return r;
}

std::vector<std::string> as(const std::string& dir, const std::string& identity) {
  return {"ASCENTO_SECURITY_DIR=" + dir, "ASCENTO_SECURITY_IDENTITY=" + identity};
}

class Security : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!g_dir.empty()) return;
    g_dir = ascento::testing::make_temp_dir("security");
    g_rogue = ascento::testing::make_temp_dir("security-rogue");
    g_stale = ascento::testing::make_temp_dir("security-stale");
    const std::string ascento = bin_path("ascento");
    Ran r =
        run({ascento, "security", "init", g_dir, "--deployment",
             source_path("config/deployments/sim.yaml"), "--identity", "revoked", "--days", "2"});
    ASSERT_EQ(r.code, 0) << r.out << r.err;
    // A CA of its own, with an `operator` the robot's CA never signed.
    r = run({ascento, "security", "init", g_rogue, "--identity", "intruder", "--days", "2"});
    ASSERT_EQ(r.code, 0) << r.out << r.err;
    // A device that has not heard of the revocation yet: the files from before it.
    fs::copy(g_dir, g_stale, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
    // Revoked before the supervisor starts (a participant reads the CRL when it is created).
    r = run({ascento, "security", "revoke", g_dir, "revoked"});
    ASSERT_EQ(r.code, 0) << r.out << r.err;
  }

  void SetUp() override {
    supervisor_.emplace(ChildProcess::spawn(
        {bin_path("ascento_supervisor"), "--config", source_path("config/robot.yaml"), "--config",
         source_path("config/controllers.yaml")},
        as(g_dir, "supervisor")));
  }
  void TearDown() override {
    supervisor_->send_signal(SIGINT);
    supervisor_->wait_for_exit(10);
  }

  // Publishes 20 operator commands as `env` says; the command's result.
  static Ran command(const std::vector<std::string>& env) {
    return run({bin_path("ascento"), "topic", "pub", "operator_command", "{control: 1, v_m_s: 0.5}",
                "--rate", "50", "--count", "20", "--wait-readers", "1", "--wait-timeout", "4"},
               env);
  }

  // How many operator commands the supervisor's subscription delivered since it started, as
  // its heartbeat says; -1 if no heartbeat was heard.
  static long delivered() {
    const Ran r =
        run({bin_path("ascento"), "topic", "latency", "--wait", "4"}, as(g_dir, "observer"));
    std::smatch m;
    static const std::regex line(R"(supervisor\s+delivery\s+operator_command\s+(\d+))");
    if (!std::regex_search(r.out, m, line)) return -1;
    return std::stol(m[1]);
  }

  std::optional<ChildProcess> supervisor_;
};

TEST_F(Security, OnlyTheOperatorsCertificateCommandsTheSupervisor) {
  // No credentials at all: the secured participants never match it.
  Ran r = command({"ASCENTO_SECURITY_DIR="});
  EXPECT_NE(r.err.find("0 of 1 reader(s) matched"), std::string::npos) << r.err;
  // A certificate of this CA whose permissions do not include operator_command: its own
  // participant refuses to create the writer.
  r = command(as(g_dir, "estimator"));
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("operator_command"), std::string::npos) << r.err;
  // Another CA's certificate named like the operator's (with permissions that CA signed):
  // authentication fails.
  r = command(as(g_rogue, "operator"));
  EXPECT_NE(r.err.find("0 of 1 reader(s) matched"), std::string::npos) << r.out << r.err;
  // A revoked certificate of this CA: the supervisor refuses it, and with the current CRL
  // its own participant does not even start.
  r = command(as(g_stale, "revoked"));
  EXPECT_NE(r.err.find("0 of 1 reader(s) matched"), std::string::npos) << r.out << r.err;
  r = command(as(g_dir, "revoked"));
  EXPECT_NE(r.err.find("DDS Security as 'revoked'"), std::string::npos) << r.out << r.err;
  EXPECT_EQ(delivered(), 0) << "a command from a participant without the right reached it";
  // The operator: heard, every sample.
  r = command(as(g_dir, "operator"));
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(delivered(), 20);
}

TEST_F(Security, WithoutCredentialsNothingIsReadEither) {
  // The supervisor's heartbeats: the observer reads them; a participant without credentials
  // does not (the governance admits no unauthenticated participant).
  ASSERT_GE(delivered(), 0) << "the observer heard no heartbeat";
  Ran r = run({bin_path("ascento"), "topic", "echo", "heartbeat", "--count", "1", "--timeout", "4"},
              {"ASCENTO_SECURITY_DIR="});
  EXPECT_EQ(r.out.find("idl_hash"), std::string::npos) << r.out;
  EXPECT_NE(r.code, 0);
  // A certificate whose permissions do not cover operator_command cannot read it.
  r = run(
      {bin_path("ascento"), "topic", "echo", "operator_command", "--count", "1", "--timeout", "4"},
      as(g_dir, "launcher"));
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("operator_command"), std::string::npos) << r.err;
}

TEST_F(Security, AMissingOrExpiredCredentialStopsAProcessAtStartWithItsReason) {
  // An identity with no files: named, before any participant exists.
  Ran r = run({bin_path("ascento_supervisor"), "--config", source_path("config/robot.yaml"),
               "--config", source_path("config/controllers.yaml")},
              as(g_dir, "nobody"), 20);
  EXPECT_NE(r.code, 0);
  EXPECT_NE((r.out + r.err).find("identities/nobody/cert.pem: missing"), std::string::npos)
      << r.out << r.err;
  // A certificate that expired yesterday, signed by the right CA.
  const fs::path d = fs::path(g_dir) / "identities" / "expired";
  fs::create_directories(d);
  for (const char* f : {"key.pem", "permissions.p7s"})
    fs::copy_file(fs::path(g_dir) / "identities" / "operator" / f, d / f);
  const std::string csr = (d / "request.csr").string();
  ASSERT_EQ(run({"/usr/bin/openssl", "req", "-new", "-key", (d / "key.pem").string(), "-subj",
                 "/C=CH/O=Ascento/CN=operator", "-out", csr})
                .code,
            0);
  r = run({"/usr/bin/openssl", "ca", "-batch", "-config",
           (fs::path(g_dir) / "ca" / "openssl.cnf").string(), "-notext", "-startdate",
           "20240101000000Z", "-enddate", "20240102000000Z", "-in", csr, "-out",
           (d / "cert.pem").string()});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  r = command(as(g_dir, "expired"));
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("DDS Security as 'expired'"), std::string::npos) << r.err;
  EXPECT_EQ(delivered(), 0);
}

// The sim deployment with `security:` (every process as its identity, the launcher as its own)
// balances the robot: the observer reads robot_mode BALANCING from the secured supervisor.
// Label security_deployment (ctest -L security_deployment), not in the suite: see CMakeLists.
class SecureDeployment : public Security {
 protected:
  void SetUp() override {
    if (!std::getenv("ASCENTO_SECURITY_DEPLOYMENT"))
      GTEST_SKIP() << "run by security_deployment_test (ctest -L security_deployment)";
  }
  void TearDown() override {}
};

TEST_F(SecureDeployment, TheSimDeploymentRunsAndBalancesWithEveryProcessAuthenticated) {
  const std::string tmp = ascento::testing::make_temp_dir("secure-sim");
  std::string text = ascento::testing::read_text_file(source_path("config/deployments/sim.yaml"));
  const std::string anchor = "  name: sim\n";
  ASSERT_NE(text.find(anchor), std::string::npos);
  text.replace(text.find(anchor), anchor.size(), anchor + "  security: " + g_dir + "\n");
  // Enabled without an operator, as in the scenarios: the robot balances from the start.
  const std::string param = "        supervisor.fusion.wait_for_recovery: \"true\"\n";
  ASSERT_NE(text.find(param), std::string::npos);
  text.replace(text.find(param), param.size(),
               param + "        supervisor.setpoint.enable_on_start: \"true\"\n");
  const std::string file = tmp + "/sim-secure.yaml";
  {
    std::FILE* f = std::fopen(file.c_str(), "w");
    ASSERT_TRUE(f);
    std::fputs(text.c_str(), f);
    std::fclose(f);
  }
  auto launch =
      ChildProcess::spawn({bin_path("ascento"), "launch", file, "--log-dir", tmp + "/log"});
  ASSERT_TRUE(ascento::testing::wait_until(
      [&] {
        return launch.stdout_text().find("all processes ready") != std::string::npos ||
               !launch.running();
      },
      60))
      << launch.stdout_text() << launch.stderr_text();
  ASSERT_TRUE(launch.running()) << launch.stdout_text() << launch.stderr_text();
  // robot_mode is STARTUP until the simulator's first steps (after its peers matched, which
  // takes the authentication handshakes): read it until BALANCING, for up to 40 s.
  Ran mode;
  bool balancing = false;
  for (int i = 0; i < 8 && !balancing && launch.running(); ++i) {
    mode =
        run({bin_path("ascento"), "topic", "echo", "robot_mode", "--count", "2", "--timeout", "5"},
            as(g_dir, "observer"));
    balancing = mode.out.find("mode: 3") != std::string::npos;  // MODE_BALANCING
  }
  EXPECT_TRUE(balancing) << mode.out << mode.err << launch.stdout_text();
  launch.send_signal(SIGINT);
  EXPECT_EQ(launch.wait_for_exit(30), 0) << launch.stdout_text() << launch.stderr_text();
  EXPECT_EQ(launch.stdout_text().find("SECURITY Error"), std::string::npos);
}

}  // namespace
