#include "ascento/record/raw_dds.hpp"

#include <cstring>
#include <stdexcept>

#include "ascento/msg/idl_info.hpp"
#include "ascento/msg/idl_util.hpp"

namespace ascento::record {

using eprosima::fastrtps::rtps::InstanceHandle_t;
using eprosima::fastrtps::rtps::SerializedPayload_t;

RawType::RawType(const std::string& dds_type, std::uint32_t max_payload) {
  setName(dds_type.c_str());
  m_typeSize = max_payload;
  m_isGetKeyDefined = false;
}

bool RawType::serialize(void* data, SerializedPayload_t* payload) {
  const auto& s = *static_cast<RawSample*>(data);
  if (s.bytes.size() < 4 || s.bytes.size() > payload->max_size) return false;
  std::memcpy(payload->data, s.bytes.data(), s.bytes.size());
  payload->length = static_cast<std::uint32_t>(s.bytes.size());
  // The encapsulation id travels in the payload itself; Fast DDS also keeps it beside.
  payload->encapsulation = s.bytes[1] == std::byte{0} ? CDR_BE : CDR_LE;
  return true;
}

bool RawType::deserialize(SerializedPayload_t* payload, void* data) {
  auto& s = *static_cast<RawSample*>(data);
  const auto* p = reinterpret_cast<const std::byte*>(payload->data);
  // assign() reuses the vector's capacity: no allocation once it has seen the largest sample.
  s.bytes.assign(p, p + payload->length);
  return true;
}

std::function<std::uint32_t()> RawType::getSerializedSizeProvider(void* data) {
  const auto n = static_cast<std::uint32_t>(static_cast<RawSample*>(data)->bytes.size());
  return [n] { return n; };
}

bool RawType::getKey(void*, InstanceHandle_t*, bool) { return false; }

void* RawType::createData() {
  auto* s = new RawSample;
  s->bytes.reserve(m_typeSize);
  return s;
}

void RawType::deleteData(void* data) { delete static_cast<RawSample*>(data); }

TypeCatalog::TypeCatalog() {
  for (const auto& [file, text] : msg::idl_files()) {
    const std::string name(file);
    auto schema = std::make_unique<idl::Schema>(
        idl::Schema::parse(msg::flattened_idl(name), name + " (flattened)"));
    // A file's flattened text also holds its includes' structs: each type is entered from the
    // file that defines it.
    for (const auto& s : schema->structs()) {
      const auto defining = msg::idl_file_defining(s.name);
      if (!defining || *defining != name) continue;
      Entry e;
      e.idl_name = s.name;
      e.idl_file = name;
      e.flattened = msg::flattened_idl(name);
      e.type = &s;
      // Shorter strings can shift later members' padding by up to 7 bytes each; 64 covers it.
      e.max_payload = static_cast<std::uint32_t>(4 + idl::max_cdr_size(s) + 64);
      entries_.emplace(s.name, std::move(e));
    }
    schemas_.push_back(std::move(schema));
  }
}

const TypeCatalog& TypeCatalog::embedded() {
  static const TypeCatalog catalog;
  return catalog;
}

const TypeCatalog::Entry& TypeCatalog::at(const std::string& type) const {
  if (auto it = entries_.find(type); it != entries_.end()) return it->second;
  for (const auto& [name, e] : entries_) {
    if (msg::ros2_type_name(name) == type) return e;
  }
  throw std::out_of_range("type '" + type + "' is not in the embedded IDL");
}

}  // namespace ascento::record
