// The topic manifest (config/topics.yaml): name, type, rate and QoS profile of every topic.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ascento::fw {

struct TopicInfo {
  std::string name;                // manifest name, e.g. "ctrl/lqr"
  std::string type;                // IDL-qualified type, e.g. "ascento::msg::ControlProposal"
  double rate_hz = 0;              // 0: on event
  std::string qos;                 // profile family: "<qos>.writer" / "<qos>.reader" in the XML
  double telemetry_hz = 0;         // 0: no telemetry copy
  std::string dds_name;            // name on the wire, e.g. "rt/ctrl/lqr"
  std::string telemetry_dds_name;  // e.g. "tm/ctrl/lqr" (empty if no telemetry copy)
  std::string dds_type;  // registered type name, e.g. "ascento::msg::dds_::ControlProposal_"
};

class TopicManifest {
 public:
  // Parses manifest YAML; throws params::ConfigError with file:line on a malformed entry,
  // a duplicate name or an unknown QoS family.
  static TopicManifest parse(const std::string& yaml_text, const std::string& file_name);
  static TopicManifest load_file(const std::string& path);
  // The manifest embedded at build time from config/topics.yaml.
  static const TopicManifest& embedded();

  // Throws std::out_of_range naming the topic and listing the manifest's names.
  const TopicInfo& at(std::string_view name) const;
  const TopicInfo* find(std::string_view name) const;
  // Also finds a topic by its DDS name ("rt/imu" or "tm/imu").
  const TopicInfo* find_dds(std::string_view dds_name) const;
  const std::vector<TopicInfo>& topics() const { return topics_; }

  // Throws params::ConfigError (`file: manifest.topics: reason`) if this manifest drops, adds,
  // renames or retypes a topic of the one the code was built from (ascento/topics.hpp): a manifest
  // given at run time may change rates, QoS and telemetry, not names or types.
  void require_compiled_topics(const std::string& file_name) const;

 private:
  std::vector<TopicInfo> topics_;
};

// The QoS profile XML embedded at build time from config/dds_profiles.xml.
std::string_view embedded_qos_profiles();

}  // namespace ascento::fw
