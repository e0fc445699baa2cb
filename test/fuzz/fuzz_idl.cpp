// IDL text (idl/*.idl, and the `omgidl` schemas recordings carry) through the parser the tools
// decode every message with; then a zero sample of every struct it accepts encoded and decoded.
// Invariants: bad IDL is refused with idl::IdlError and nothing else; every accepted struct's
// zero sample encodes within max_cdr_size and decodes back.
#include <cstdint>
#include <exception>
#include <string>
#include <typeinfo>

#include "ascento/idl/parser.hpp"
#include "ascento/record/cdr.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace idl = ascento::idl;
  namespace cdr = ascento::cdr;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const idl::Schema schema = idl::Schema::parse(text, "fuzz.idl");
    for (const idl::Struct& s : schema.structs()) {
      const std::size_t bound = idl::max_cdr_size(s);
      // A struct too large to be a message (the parser bounds it) is not encoded here.
      if (bound > (1u << 20)) continue;
      const auto bytes = cdr::encode(s, YAML::Node(YAML::NodeType::Map));
      ASCENTO_FUZZ_CHECK(bytes.size() <= bound + 4, "%s: %zu bytes encoded, bound %zu + 4",
                         s.name.c_str(), bytes.size(), bound);
      (void)cdr::decode(s, bytes);
    }
  } catch (const idl::IdlError&) {
  } catch (const std::exception& e) {
    ASCENTO_FUZZ_CHECK(false, "%s escaped instead of an IdlError: %s", typeid(e).name(), e.what());
  }
  return 0;
}
