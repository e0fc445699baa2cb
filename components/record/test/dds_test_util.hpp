// What the record tests that run DDS processes share: a DDS domain of their own and the
// processes started on it.
#pragma once

#include <string>
#include <vector>

#include "ascento/framework/context.hpp"
#include "ascento/testing/process.hpp"

namespace ascento::record::test {

// Other build trees' tests take DDS domains from 1 up as this one's do: move to a range of our
// own (120 + ctest's domain) so a neighbour's run never shows up in these checks.
inline int test_domain() { return 120 + ascento::fw::resolve_domain_id(0) % 100; }

// `argv` started on test_domain().
inline ascento::testing::ChildProcess spawn_dds(std::vector<std::string> argv) {
  argv.emplace_back("--domain");
  argv.push_back(std::to_string(test_domain()));
  return ascento::testing::ChildProcess::spawn(argv);
}

// A context for the test's own nodes on test_domain().
inline fw::ContextOptions context_options(const std::string& process_name) {
  fw::ContextOptions o;
  o.process_name = process_name;
  o.domain_id = test_domain();
  return o;
}

}  // namespace ascento::record::test
