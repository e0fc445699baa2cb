// Scenario files (test/scenarios/*.yaml) through the scenario runner's loader, variables and
// all. Invariant: a bad file is refused with params::ConfigError and nothing else.
#include <cstdint>
#include <exception>
#include <string>
#include <typeinfo>

#include "ascento/framework/params.hpp"
#include "ascento/scenario/scenario.hpp"
#include "fuzz_input.hpp"
#include "fuzz_text_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string file = ascento::fuzz::input_file("scenario.yaml", data, size);
  try {
    (void)ascento::scenario::load_scenario(file, ASCENTO_SOURCE_DIR);
  } catch (const ascento::params::ConfigError&) {
  } catch (const std::exception& e) {
    ASCENTO_FUZZ_CHECK(false, "%s escaped instead of a ConfigError: %s", typeid(e).name(),
                       e.what());
  }
  return 0;
}
