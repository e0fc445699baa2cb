// Child processes for functional tests: real executables started with posix_spawn, their stdout
// and stderr captured to files, waited for with time-outs, and killed if a test leaves them.
#pragma once

#include <sys/types.h>

#include <optional>
#include <string>
#include <vector>

namespace ascento::testing {

class ChildProcess {
 public:
  // Starts argv[0] (a path) with the test's environment plus `extra_env` ("NAME=value").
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

// $ASCENTO_BUILD_DIR/bin/<name>; throws if ASCENTO_BUILD_DIR is unset.
std::string bin_path(const std::string& name);
// $ASCENTO_SOURCE_DIR/<relative>.
std::string source_path(const std::string& relative);
// A fresh directory under $TMPDIR (or /tmp) for a test's files.
std::string make_temp_dir(const std::string& tag);
// Polls `predicate` every 10 ms until true or the time-out; returns its last value.
template <class F>
bool wait_until(F predicate, double timeout_s);

}  // namespace ascento::testing

#include <chrono>
#include <thread>

template <class F>
bool ascento::testing::wait_until(F predicate, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (predicate()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return predicate();
}
