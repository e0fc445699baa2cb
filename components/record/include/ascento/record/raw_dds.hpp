// Untyped DDS access for the recorder, the player and `ascento topic`: a TopicDataType that
// carries a sample's serialized bytes (encapsulation header included) as they are, registered
// under the manifest's DDS type name so it matches the typed readers and writers of the nodes;
// and the catalogue of the embedded IDL (parsed schemas, flattened texts, maximum sizes).
#pragma once

#include <fastdds/dds/topic/TopicDataType.hpp>

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "ascento/idl/parser.hpp"

namespace ascento::record {

// One sample as bytes on the wire: the 4-byte encapsulation header, then the CDR body.
struct RawSample {
  std::vector<std::byte> bytes;
};

class RawType final : public eprosima::fastdds::dds::TopicDataType {
 public:
  // `dds_type`: the registered name ("ascento::msg::dds_::Imu_"); `max_payload`: the largest
  // sample [bytes], encapsulation included.
  RawType(const std::string& dds_type, std::uint32_t max_payload);
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override;
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override;
  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override;
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle,
              bool force_md5 = false) override;
  void* createData() override;
  void deleteData(void* data) override;
};

// The IDL embedded in the build (idl/*.idl), parsed once per file with its includes flattened.
class TypeCatalog {
 public:
  static const TypeCatalog& embedded();

  struct Entry {
    std::string idl_name;   // "ascento::msg::Imu"
    std::string idl_file;   // "sensors.idl"
    std::string flattened;  // MCAP schema data
    const idl::Struct* type = nullptr;
    std::uint32_t max_payload = 0;  // encapsulation + largest body + margin [bytes]
  };
  // By IDL name or ROS 2 DDS name. Throws std::out_of_range naming the type.
  const Entry& at(const std::string& type) const;
  const std::map<std::string, Entry>& entries() const { return entries_; }

 private:
  TypeCatalog();
  std::vector<std::unique_ptr<idl::Schema>> schemas_;
  std::map<std::string, Entry> entries_;
};

}  // namespace ascento::record
