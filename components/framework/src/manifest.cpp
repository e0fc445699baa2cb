#include "ascento/framework/manifest.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "ascento/framework/params.hpp"
#include "ascento/topics.hpp"

namespace ascento::fw {

namespace embedded {
extern const std::string_view kTopicManifest;
extern const std::string_view kQosProfiles;
}  // namespace embedded

namespace {

std::string ros2_type(const std::string& t) {
  const auto pos = t.rfind("::");
  if (pos == std::string::npos) return t;
  return t.substr(0, pos) + "::dds_::" + t.substr(pos + 2) + "_";
}

const std::vector<std::string> kQosFamilies = {"control", "command", "state", "event", "telemetry"};

}  // namespace

TopicManifest TopicManifest::parse(const std::string& yaml_text, const std::string& file_name) {
  const auto tree = params::Tree::from_string(yaml_text, file_name);
  const auto m = tree.section("manifest");
  const auto prefix = m.get<std::string>("dds_prefix", "rt/");
  const auto tm_prefix = m.get<std::string>("telemetry_prefix", "tm/");
  TopicManifest out;
  for (const auto& t : m.require_children("topics")) {
    TopicInfo info;
    info.name = t.require<std::string>("name");
    info.type = t.require<std::string>("type");
    if (info.type.rfind("ascento::msg::", 0) != 0) {
      t.fail("type", "expected an IDL type ascento::msg::Name (got '" + info.type + "')");
    }
    info.rate_hz = t.require<double>("rate_hz", params::non_negative());
    info.qos = t.require<std::string>("qos");
    bool known = false;
    for (const auto& f : kQosFamilies) known = known || f == info.qos;
    if (!known) t.fail("qos", "unknown QoS family '" + info.qos + "'");
    info.telemetry_hz = t.get<double>("telemetry_hz", 0.0, params::non_negative());
    if (info.telemetry_hz > 0 && (info.rate_hz <= 0 || info.telemetry_hz > info.rate_hz)) {
      t.fail("telemetry_hz", "needs a rate_hz at least as high");
    }
    t.reject_unknown_keys();
    for (const auto& other : out.topics_) {
      if (other.name == info.name) t.fail("name", "duplicate topic '" + info.name + "'");
    }
    info.dds_name = prefix + info.name;
    if (info.telemetry_hz > 0) info.telemetry_dds_name = tm_prefix + info.name;
    info.dds_type = ros2_type(info.type);
    out.topics_.push_back(std::move(info));
  }
  m.reject_unknown_keys();
  return out;
}

void TopicManifest::require_compiled_topics(const std::string& file_name) const {
  for (const auto& compiled : topics::kAll) {
    const TopicInfo* t = find(compiled.name);
    if (!t) {
      throw params::ConfigError(
          file_name, "manifest.topics",
          "topic '" + std::string(compiled.name) + "' is missing (the code was built with it)");
    }
    if (t->type != compiled.idl_type) {
      throw params::ConfigError(file_name, "manifest.topics",
                                "topic '" + t->name + "' has type " + t->type +
                                    ", but the code was built with " +
                                    std::string(compiled.idl_type));
    }
  }
  for (const auto& t : topics_) {
    bool compiled = false;
    for (const auto& c : topics::kAll) compiled = compiled || c.name == t.name;
    if (!compiled) {
      throw params::ConfigError(
          file_name, "manifest.topics",
          "topic '" + t.name + "' is not one the code was built with (config/topics.yaml)");
    }
  }
}

TopicManifest TopicManifest::load_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw params::ConfigError(path, "<file>", "cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), path);
}

const TopicManifest& TopicManifest::embedded() {
  static const TopicManifest m =
      parse(std::string(embedded::kTopicManifest), "config/topics.yaml (embedded)");
  return m;
}

const TopicInfo* TopicManifest::find(std::string_view name) const {
  for (const auto& t : topics_) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

const TopicInfo* TopicManifest::find_dds(std::string_view dds_name) const {
  for (const auto& t : topics_) {
    if (t.dds_name == dds_name ||
        (!t.telemetry_dds_name.empty() && t.telemetry_dds_name == dds_name))
      return &t;
  }
  return nullptr;
}

const TopicInfo& TopicManifest::at(std::string_view name) const {
  if (const auto* t = find(name)) return *t;
  std::string names;
  for (const auto& t : topics_) names += (names.empty() ? "" : ", ") + t.name;
  throw std::out_of_range("topic '" + std::string(name) + "' is not in the manifest (" + names +
                          ")");
}

std::string_view embedded_qos_profiles() { return embedded::kQosProfiles; }

}  // namespace ascento::fw
