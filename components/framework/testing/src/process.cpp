#include "ascento/testing/process.hpp"

#include <cstdlib>
#include <stdexcept>

#include "ascento/framework/process.hpp"

namespace ascento::testing {

std::string bin_path(const std::string& name) {
  const char* b = std::getenv("ASCENTO_BUILD_DIR");
  if (!b) throw std::runtime_error("ASCENTO_BUILD_DIR is not set (run the test through ctest)");
  return std::string(b) + "/bin/" + name;
}

std::string source_path(const std::string& relative) {
  const char* s = std::getenv("ASCENTO_SOURCE_DIR");
  if (!s) throw std::runtime_error("ASCENTO_SOURCE_DIR is not set (run the test through ctest)");
  return std::string(s) + "/" + relative;
}

}  // namespace ascento::testing
