// Recordings (MCAP) through the reader `ascento info`, `ascento play` and the replay tests use:
// indexed and linear, every message in both orders, each decoded through its channel's
// `omgidl` schema as `ascento topic echo` would.
// Invariants: opening bytes never throws (damage is a Problem); messages in log-time order come
// in ascending log time unless the reader has reported damage; a schema or payload that does
// not decode is refused with idl::IdlError or cdr::CdrError, nothing else.
#include <cstdint>
#include <cstring>
#include <exception>
#include <map>
#include <memory>
#include <string>
#include <typeinfo>
#include <vector>

#include "ascento/idl/parser.hpp"
#include "ascento/mcap/reader.hpp"
#include "ascento/record/cdr.hpp"
#include "fuzz_input.hpp"

namespace {

void read_all(const std::vector<std::byte>& bytes, bool use_summary) {
  namespace mcap = ascento::mcap;
  mcap::ReaderOptions o;
  o.use_summary = use_summary;
  std::unique_ptr<mcap::Reader> reader;
  try {
    reader = std::make_unique<mcap::Reader>(mcap::Reader::from_bytes(bytes, o));
  } catch (const std::exception& e) {
    ASCENTO_FUZZ_CHECK(false, "from_bytes threw %s: %s", typeid(e).name(), e.what());
  }
  (void)mcap::format_info(reader->info());
  (void)reader->metadata();
  // Schemas parsed once each; a message's decode needs its struct by the schema's name.
  std::map<std::uint16_t, std::unique_ptr<ascento::idl::Schema>> parsed;
  for (const auto order : {mcap::ReadOrder::kLogTime, mcap::ReadOrder::kFile}) {
    mcap::ReadFilter f;
    f.order = order;
    auto it = reader->messages(f);
    std::uint64_t last = 0;
    int n = 0;
    while (const mcap::MessageView* m = it.next()) {
      if (order == mcap::ReadOrder::kLogTime) {
        ASCENTO_FUZZ_CHECK(m->log_time_ns >= last || !reader->problems().empty(),
                           "log time %llu after %llu with no problem reported",
                           static_cast<unsigned long long>(m->log_time_ns),
                           static_cast<unsigned long long>(last));
        last = m->log_time_ns;
      }
      if (++n > 64 || !m->schema || m->schema->encoding != "omgidl") continue;
      try {
        auto& s = parsed[m->schema->id];
        if (!s) {
          const std::string text(reinterpret_cast<const char*>(m->schema->data.data()),
                                 m->schema->data.size());
          s = std::make_unique<ascento::idl::Schema>(
              ascento::idl::Schema::parse(text, m->schema->name));
        }
        if (const auto* type = s->find(m->schema->name)) (void)ascento::cdr::decode(*type, m->data);
      } catch (const ascento::idl::IdlError&) {
      } catch (const ascento::cdr::CdrError&) {
      } catch (const std::exception& e) {
        ASCENTO_FUZZ_CHECK(false, "decoding a message: %s escaped: %s", typeid(e).name(), e.what());
      }
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::byte> bytes(size);
  if (size > 0) std::memcpy(bytes.data(), data, size);
  read_all(bytes, true);
  read_all(bytes, false);
  return 0;
}
