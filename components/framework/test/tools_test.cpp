// The pieces the tools share: process::spawn and cli::Parser.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "ascento/framework/cli.hpp"
#include "ascento/framework/process.hpp"

namespace process = ascento::process;
namespace cli = ascento::cli;

namespace {

process::SpawnSpec shell(const std::string& script) {
  process::SpawnSpec s;
  s.argv = {"/bin/sh", "-c", script};
  return s;
}

std::string read_all(int fd) {
  std::string out;
  char buf[256];
  ssize_t n;
  while ((n = read(fd, buf, sizeof buf)) > 0) out.append(buf, static_cast<std::size_t>(n));
  close(fd);
  return out;
}

TEST(Spawn, AnExecutableThatCannotStartIsAnErrorOfSpawn) {
  process::SpawnSpec s;
  s.argv = {"/nonexistent/ascento_x"};
  const auto r = process::spawn(s);
  EXPECT_FALSE(r.started());
  EXPECT_NE(r.error.find("/nonexistent/ascento_x"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("No such file"), std::string::npos) << r.error;
}

TEST(Spawn, ExitCodesAndSignalsAsOneNumber) {
  auto r = process::spawn(shell("exit 3"));
  ASSERT_TRUE(r.started()) << r.error;
  EXPECT_EQ(process::wait_for_exit(r.pid, 30), 3);
  r = process::spawn(shell("kill -9 $$"));
  ASSERT_TRUE(r.started()) << r.error;
  EXPECT_EQ(process::wait_for_exit(r.pid, 30), 128 + SIGKILL);
}

TEST(Spawn, PipesEnvironmentAndProcessGroup) {
  auto s = shell("echo out-$ASCENTO_X; echo err >&2; ps -o pgid= -p $$");
  s.env = {"ASCENTO_X=42"};
  s.out = process::Stream::pipe();
  s.err = process::Stream::pipe();
  s.own_group = true;
  const auto r = process::spawn(s);
  ASSERT_TRUE(r.started()) << r.error;
  const std::string out = read_all(r.out_fd);
  EXPECT_EQ(read_all(r.err_fd), "err\n");
  EXPECT_EQ(process::wait_for_exit(r.pid, 30), 0);
  EXPECT_EQ(out.substr(0, out.find('\n')), "out-42");
  EXPECT_EQ(std::stoi(out.substr(out.find('\n') + 1)), r.pid) << "the child leads its group";
}

TEST(Spawn, ExactEnvironmentAndOutputToAFile) {
  const std::string dir = process::make_temp_dir("spawn");
  auto s = shell("echo \"[$HOME][$ONLY]\"");
  s.inherit_env = false;
  s.env = {"ONLY=1"};
  s.out = process::Stream::file(dir + "/out");
  s.err_to_out = true;
  const auto r = process::spawn(s);
  ASSERT_TRUE(r.started()) << r.error;
  EXPECT_EQ(process::wait_for_exit(r.pid, 30), 0);
  EXPECT_EQ(process::read_text_file(dir + "/out"), "[][1]\n");
}

// A parser for "prog [-v] [-o FILE] [--domain N] ARG..." as the tools declare theirs.
struct Tool {
  bool verbose = false;
  std::string out;
  long long domain = -1;
  std::vector<std::string> args, passed;
  int help_calls = 0;
  int parse(std::vector<std::string> argv, int max_args = 1) {
    argv.insert(argv.begin(), "prog");
    std::vector<char*> c;
    c.reserve(argv.size());
    for (auto& a : argv) c.push_back(a.data());
    cli::Parser p("prog", "does a thing", [this] { ++help_calls; });
    p.flag({"-v", "--verbose"}, [this] { verbose = true; })
        .value({"-o"}, "FILE", [this](const std::string& v) { out = v; })
        .value({"--domain"}, "N",
               [this](const std::string& v) { domain = cli::to_integer(v, "--domain", 0, 232); })
        .positional(
            "input file", [this](const std::string& v) { args.push_back(v); }, 1, max_args);
    return p.parse(static_cast<int>(c.size()), c.data());
  }
};

TEST(CliParser, OptionsValuesAndPositionals) {
  Tool t;
  EXPECT_EQ(t.parse({"-v", "in.yaml", "-o", "x.svg", "--domain", "7"}), -1);
  EXPECT_TRUE(t.verbose);
  EXPECT_EQ(t.out, "x.svg");
  EXPECT_EQ(t.domain, 7);
  EXPECT_EQ(t.args, std::vector<std::string>{"in.yaml"});
}

TEST(CliParser, UsageErrorsExit64AndHelpExits0) {
  testing::internal::CaptureStderr();
  EXPECT_EQ(Tool().parse({}), cli::kUsageError);                        // no input file
  EXPECT_EQ(Tool().parse({"a", "b"}), cli::kUsageError);                // one only
  EXPECT_EQ(Tool().parse({"a", "-o"}), cli::kUsageError);               // -o needs a value
  EXPECT_EQ(Tool().parse({"a", "--bogus"}), cli::kUsageError);          // unknown option
  EXPECT_EQ(Tool().parse({"a", "--domain", "300"}), cli::kUsageError);  // out of range
  EXPECT_EQ(Tool().parse({"a", "--domain", "7x"}), cli::kUsageError);   // not a number
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("prog: no input file given (see --help)"), std::string::npos) << err;
  EXPECT_NE(err.find("prog: one input file only"), std::string::npos) << err;
  EXPECT_NE(err.find("prog: -o needs a value (FILE)"), std::string::npos) << err;
  EXPECT_NE(err.find("prog: unknown option '--bogus'"), std::string::npos) << err;
  EXPECT_NE(err.find("--domain '300': expected a whole number in [0, 232]"), std::string::npos)
      << err;
  Tool t;
  EXPECT_EQ(t.parse({"--help"}), 0);
  EXPECT_EQ(t.help_calls, 1);
  Tool many;
  EXPECT_EQ(many.parse({"a", "b", "c"}, 0), -1);
  EXPECT_EQ(many.args.size(), 3u);
}

TEST(CliParser, PassThroughKeepsUnknownOptionsAndTheirValues) {
  std::vector<std::string> passed;
  std::string file;
  std::vector<std::string> argv = {"prog", "--config", "a.yaml", "f.mcap", "--sim-time"};
  std::vector<char*> c;
  c.reserve(argv.size());
  for (auto& a : argv) c.push_back(a.data());
  cli::Parser p("prog", "", [] {});
  p.positional("FILE", [&](const std::string& v) {
     file = v;
   }).pass_through([&](const std::string& a) { passed.push_back(a); }, {"--config"});
  EXPECT_EQ(p.parse(static_cast<int>(c.size()), c.data()), -1);
  EXPECT_EQ(file, "f.mcap");
  EXPECT_EQ(passed, (std::vector<std::string>{"--config", "a.yaml", "--sim-time"}));
}

TEST(CliGuardedMain, ReturnsTheBodysStatusAndTurnsAnEscapingExceptionIntoOne) {
  EXPECT_EQ(cli::guarded_main("prog", [] { return 7; }), 7);
  testing::internal::CaptureStderr();
  const int rc = cli::guarded_main("prog", []() -> int { throw std::runtime_error("bad file"); });
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(rc, 1);
  EXPECT_EQ(err, "prog: bad file\n");
  testing::internal::CaptureStderr();
  EXPECT_EQ(cli::guarded_main("prog", []() -> int { throw 42; }), 1);
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "prog: unknown exception\n");
}

}  // namespace
