// Child processes: the one way the launcher, the scenario runner, `ascento graph` and the
// functional tests start, wait for and read from another executable. No DDS.
//
// `spawn` forks and execs. Between the two the child only makes async-signal-safe calls: it
// clears the signal mask, redirects its standard streams, optionally leads its own process group,
// dies with its parent and applies CPU affinity and SCHED_FIFO; what fails there (and exec itself)
// is written to a close-on-exec status pipe that `spawn` reads until exec closes it, so a binary
// that cannot be started is an error of `spawn`, not a mysterious exit code 127 later.
#pragma once

#include <sys/types.h>

#include <optional>
#include <string>
#include <vector>

namespace ascento::process {

// Where a child's stdout or stderr goes.
struct Stream {
  enum class Kind { kInherit, kFile, kPipe, kNull };
  Kind kind = Kind::kInherit;
  std::string path;  // kFile: created or truncated, mode 0644

  static Stream inherit() { return {}; }
  static Stream file(std::string p) { return {Kind::kFile, std::move(p)}; }
  static Stream pipe() { return {Kind::kPipe, {}}; }
  static Stream null() { return {Kind::kNull, {}}; }
};

struct SpawnSpec {
  std::vector<std::string> argv;  // argv[0] is the path of the executable (no PATH search)
  // The child's environment: this process's, with `env` entries ("NAME=value") replacing or
  // adding to it; or exactly `env` when `inherit_env` is false.
  std::vector<std::string> env;
  bool inherit_env = true;
  Stream out;
  Stream err;
  bool err_to_out = false;       // stderr is the same file or pipe as stdout
  bool stdin_null = false;       // stdin reads /dev/null instead of this process's stdin
  bool own_group = false;        // the child leads a process group of its own (setpgid(0, 0))
  bool die_with_parent = false;  // PR_SET_PDEATHSIG SIGKILL: no orphans if the parent dies
  std::vector<int> cpus;         // CPU affinity; empty: unchanged
  int fifo_priority = 0;         // > 0: SCHED_FIFO at this priority
};

struct Spawned {
  pid_t pid = -1;   // -1: not started; `error` says why
  int out_fd = -1;  // read ends of Stream::pipe() streams (close-on-exec); the caller closes them
  int err_fd = -1;
  std::string error;  // fork or exec failure, with the executable's path
  // What the child reported before exec without failing (affinity or SCHED_FIFO not applied):
  // the child runs, but not as asked.
  std::vector<std::string> warnings;
  bool started() const { return pid > 0; }
};

Spawned spawn(const SpawnSpec& spec);

// A wait status as one number: the exit code, or 128 + the signal that ended the process.
int exit_code(int wait_status);

// Waits for `pid` to end, polling every 5 ms, at most `timeout_s` (0: just look). Returns its
// `exit_code`, or nullopt while it runs.
std::optional<int> wait_for_exit(pid_t pid, double timeout_s);

// The environment `spawn` gives a child: this process's, with `overrides` ("NAME=value") applied.
std::vector<std::string> environment_with(const std::vector<std::string>& overrides);

// A fresh directory under $TMPDIR (or /tmp): /tmp/ascento-<tag>-XXXXXX. Throws if it cannot be
// made.
std::string make_temp_dir(const std::string& tag);

// A child whose stdout and stderr go to files of its own (under a fresh temporary folder), for
// tools and tests that read what it printed once it ended.
class ChildProcess {
 public:
  // Starts argv[0] (a path) with this process's environment plus `extra_env` ("NAME=value").
  // Throws std::runtime_error if it cannot be started.
  static ChildProcess spawn(const std::vector<std::string>& argv,
                            const std::vector<std::string>& extra_env = {});
  ChildProcess(ChildProcess&& other) noexcept;
  ChildProcess& operator=(ChildProcess&& other) noexcept;
  ~ChildProcess();  // SIGKILLs and reaps a child still running

  pid_t pid() const { return pid_; }
  void send_signal(int sig) const;
  // The exit status (128 + signal number if killed by a signal), or nullopt on time-out.
  std::optional<int> wait_for_exit(double timeout_s);
  bool running();
  std::string stdout_text() const;
  std::string stderr_text() const;

 private:
  ChildProcess() = default;
  pid_t pid_ = -1;
  std::optional<int> status_;
  std::string out_path_, err_path_;
};

// A whole file as text; empty if it cannot be read (a log not written yet).
std::string read_text_file(const std::string& path);

}  // namespace ascento::process
