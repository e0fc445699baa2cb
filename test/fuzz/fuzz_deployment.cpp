// Deployment files (config/deployments/*.yaml) through the launcher's loader.
// Invariant: a bad file is refused with params::ConfigError and nothing else; a file it accepts
// has every process named once and every dependency before its dependent.
#include <cstdint>
#include <exception>
#include <set>
#include <string>
#include <typeinfo>

#include "ascento/framework/params.hpp"
#include "ascento/launch/deployment.hpp"
#include "fuzz_input.hpp"
#include "fuzz_text_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string file = ascento::fuzz::input_file("deployment.yaml", data, size);
  try {
    const auto d = ascento::launch::load_deployment(file, ASCENTO_SOURCE_DIR);
    std::set<std::string> started;
    for (const auto& p : d.processes) {
      ASCENTO_FUZZ_CHECK(started.insert(p.name).second, "process %s twice", p.name.c_str());
      for (const auto& a : p.after)
        ASCENTO_FUZZ_CHECK(started.count(a) == 1, "%s starts before %s, which it is after",
                           p.name.c_str(), a.c_str());
    }
  } catch (const ascento::params::ConfigError&) {
  } catch (const std::exception& e) {
    ASCENTO_FUZZ_CHECK(false, "%s escaped instead of a ConfigError: %s", typeid(e).name(),
                       e.what());
  }
  return 0;
}
