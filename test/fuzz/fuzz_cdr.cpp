// Serialized samples (what DDS delivers and recordings hold) decoded by the IDL-driven CDR
// decoder `ascento topic echo`, `ascento play` and the bridge use, for every type of the stack.
// Input: two bytes choose the type, the rest is the payload.
// Invariants: a bad payload is refused with cdr::CdrError and nothing else; what decodes
// encodes again (what echo prints, pub takes) and decodes to the same values.
#include <cstdint>
#include <cstring>
#include <exception>
#include <string>
#include <typeinfo>
#include <vector>

#include "ascento/record/cdr.hpp"
#include "ascento/record/raw_dds.hpp"
#include "fuzz_input.hpp"
#include "fuzz_types.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace cdr = ascento::cdr;
  ascento::fuzz::Input in(data, size);
  const auto& entry = ascento::fuzz::take_type(in);
  const std::string rest = in.bytes(in.remaining());
  std::vector<std::byte> payload(rest.size());
  if (!rest.empty()) std::memcpy(payload.data(), rest.data(), rest.size());
  YAML::Node decoded;
  try {
    decoded = cdr::decode(*entry.type, payload);
  } catch (const cdr::CdrError&) {
    return 0;
  } catch (const std::exception& e) {
    ASCENTO_FUZZ_CHECK(false, "%s: %s escaped instead of a CdrError: %s", entry.idl_name.c_str(),
                       typeid(e).name(), e.what());
  }
  try {
    const auto again = cdr::encode(*entry.type, decoded);
    ASCENTO_FUZZ_CHECK(again.size() <= entry.max_payload, "%s: %zu bytes re-encoded, max %u",
                       entry.idl_name.c_str(), again.size(), entry.max_payload);
    const std::string a = cdr::to_yaml_text(decoded);
    const std::string b = cdr::to_yaml_text(cdr::decode(*entry.type, again));
    ASCENTO_FUZZ_CHECK(a == b, "%s: decoded, re-encoded and decoded differs:\n%s\n---\n%s",
                       entry.idl_name.c_str(), a.c_str(), b.c_str());
  } catch (const std::exception& e) {
    ASCENTO_FUZZ_CHECK(false, "%s: a decoded sample does not encode again: %s",
                       entry.idl_name.c_str(), e.what());
  }
  return 0;
}
