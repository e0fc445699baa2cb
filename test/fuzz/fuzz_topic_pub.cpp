// The YAML value of `ascento topic pub NAME YAML` (components/record/cli/topic_main.cpp): read
// as the command reads it, encoded for the topic's type, then stamped per sample as it is sent.
// Input: two bytes choose the type, the rest is the YAML text.
// Invariants: a bad value is refused with a YAML::Exception (the command reports it as the
// YAML value) or cdr::CdrError and nothing else; what encodes decodes again, and still encodes
// with the header fields the command sets.
#include <cstdint>
#include <exception>
#include <string>
#include <typeinfo>

#include "ascento/record/cdr.hpp"
#include "ascento/record/raw_dds.hpp"
#include "fuzz_input.hpp"
#include "fuzz_types.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace cdr = ascento::cdr;
  ascento::fuzz::Input in(data, size);
  const auto& entry = ascento::fuzz::take_type(in);
  // Topics' types only: every topic's message starts with its header (idl/header.idl).
  if (entry.type->fields.empty() || entry.type->fields[0].name != "header") return 0;
  const std::string text = in.bytes(in.remaining());
  YAML::Node value;
  try {
    value = YAML::Load(text);
  } catch (const YAML::Exception&) {
    return 0;
  }
  if (value.IsNull()) value = YAML::Node(YAML::NodeType::Map);
  try {
    (void)cdr::encode(*entry.type, value);
  } catch (const cdr::CdrError&) {
    return 0;
  } catch (const std::exception& e) {
    ASCENTO_FUZZ_CHECK(false, "%s: %s escaped instead of a CdrError: %s", entry.idl_name.c_str(),
                       typeid(e).name(), e.what());
  }
  try {
    YAML::Node v = YAML::Clone(value);
    v["header"]["stamp_ns"] = 123456789LL;
    v["header"]["seq"] = 7u;
    v["header"]["source_id"] = 42u;
    const auto bytes = cdr::encode(*entry.type, v);
    ASCENTO_FUZZ_CHECK(bytes.size() <= entry.max_payload, "%s: %zu bytes, max %u",
                       entry.idl_name.c_str(), bytes.size(), entry.max_payload);
    (void)cdr::decode(*entry.type, bytes);
  } catch (const std::exception& e) {
    ASCENTO_FUZZ_CHECK(false, "%s: an accepted value fails once stamped: %s",
                       entry.idl_name.c_str(), e.what());
  }
  return 0;
}
