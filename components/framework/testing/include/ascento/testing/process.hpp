// Child processes for functional tests: real executables started with process::spawn, their stdout
// and stderr captured to files, waited for with time-outs, and killed if a test leaves them.
#pragma once

#include <sys/types.h>

#include <optional>
#include <string>
#include <vector>

#include "ascento/framework/process.hpp"

namespace ascento::testing {

using process::ChildProcess;
using process::make_temp_dir;
using process::read_text_file;  // a child's log, a test's output file

// $ASCENTO_BUILD_DIR/bin/<name>; throws if ASCENTO_BUILD_DIR is unset.
std::string bin_path(const std::string& name);
// $ASCENTO_SOURCE_DIR/<relative>.
std::string source_path(const std::string& relative);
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
