#include "ascento/framework/context.hpp"

#include "ascento/framework/trace.hpp"

#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <systemd/sd-daemon.h>
#include <unistd.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include <cstdlib>
#include <stdexcept>

#include "ascento/framework/node.hpp"
#include "ascento/framework/security.hpp"

namespace ascento::fw {

namespace xml = eprosima::fastrtps::xmlparser;

int resolve_domain_id(int fallback) {
  const char* env = std::getenv("ASCENTO_DOMAIN_ID");
  if (!env || !*env) return fallback;
  char* end = nullptr;
  const long v = std::strtol(env, &end, 10);
  if (*end != '\0' || v < 0 || v > 232) {
    throw std::invalid_argument(
        std::string("ASCENTO_DOMAIN_ID: expected an integer in 0..232, got '") + env + "'");
  }
  return static_cast<int>(v);
}

namespace {
std::mutex g_profiles_mutex;
std::string g_loaded_profiles;  // what this process has loaded, so a second Context reuses it
}  // namespace

Context::Context(ContextOptions options) : options_(std::move(options)) {
  // Deployments may choose profiles through the environment (the launcher sets these).
  if (const char* f = std::getenv("ASCENTO_QOS_FILE"); f && *f && options_.qos_file.empty()) {
    options_.qos_file = f;
  }
  if (const char* p = std::getenv("ASCENTO_PARTICIPANT_PROFILE"); p && *p) {
    options_.participant_profile = p;
  }
  if (options_.manifest_file.empty()) {
    manifest_ = std::make_unique<TopicManifest>(TopicManifest::embedded());
  } else {
    manifest_ = std::make_unique<TopicManifest>(TopicManifest::load_file(options_.manifest_file));
    manifest_->require_compiled_topics(options_.manifest_file);
  }
  if (options_.use_sim_time) {
    auto sc = std::make_unique<SimClock>();
    sim_clock_ = sc.get();
    clock_ = std::move(sc);
  } else {
    clock_ = std::make_unique<SteadyClock>();
  }

  auto* factory = fdds::DomainParticipantFactory::get_instance();
  {
    std::lock_guard<std::mutex> l(g_profiles_mutex);
    const std::string key = options_.qos_file.empty() ? "<embedded>" : options_.qos_file;
    if (g_loaded_profiles.empty()) {
      ReturnCode_t rc;
      if (options_.qos_file.empty()) {
        const auto xml_text = embedded_qos_profiles();
        rc = factory->load_XML_profiles_string(xml_text.data(), xml_text.size());
      } else {
        rc = factory->load_XML_profiles_file(options_.qos_file);
      }
      if (rc != ReturnCode_t::RETCODE_OK) {
        throw std::runtime_error("QoS profiles " + key + ": Fast DDS could not load them");
      }
      g_loaded_profiles = key;
    } else if (g_loaded_profiles != key) {
      throw std::runtime_error("QoS profiles " + key + ": this process already loaded " +
                               g_loaded_profiles);
    }
  }

  fdds::DomainParticipantQos pqos;
  if (factory->get_participant_qos_from_profile(options_.participant_profile, pqos) !=
      ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("participant profile '" + options_.participant_profile +
                             "' is not in the QoS profiles");
  }
  pqos.name(options_.process_name);
  // DDS Security when the deployment turns it on ($ASCENTO_SECURITY_DIR); a missing file is
  // named here, before any participant exists.
  const auto security = security_from_environment(options_.process_name);
  if (security) apply_security(pqos, *security);
  participant_ = factory->create_participant(options_.domain_id, pqos);
  if (!participant_) {
    throw std::runtime_error(
        "could not create a DDS participant on domain " + std::to_string(options_.domain_id) +
        (security ? " with DDS Security as '" + security->identity +
                        "': Fast DDS refused its certificate, key, governance or permissions "
                        "(expired, revoked, not signed by the CA, or not this identity's; its "
                        "error above says which)"
                  : ""));
  }
}

Context::~Context() {
  stop_heartbeats();
  trace::write(options_.process_name);
  if (participant_) {
    {
      std::lock_guard<std::mutex> l(topics_mutex_);
      for (auto& [name, t] : topics_) participant_->delete_topic(t);
      topics_.clear();
    }
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
    participant_ = nullptr;
  }
}

fdds::Topic* Context::topic(const std::string& dds_name, const fdds::TypeSupport& type) {
  std::lock_guard<std::mutex> l(topics_mutex_);
  auto it = topics_.find(dds_name);
  if (it != topics_.end()) {
    if (it->second->get_type_name() != type.get_type_name()) {
      throw std::runtime_error("topic " + dds_name + " already has type " +
                               it->second->get_type_name());
    }
    return it->second;
  }
  if (!participant_->find_type(type.get_type_name())) {
    if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("could not register type " + type.get_type_name());
    }
  }
  fdds::Topic* t =
      participant_->create_topic(dds_name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (!t) throw std::runtime_error("could not create topic " + dds_name);
  topics_.emplace(dds_name, t);
  return t;
}

bool Context::has_profile(const std::string& name, bool writer) const {
  if (writer) {
    eprosima::fastrtps::PublisherAttributes a;
    return xml::XMLProfileManager::fillPublisherAttributes(name, a, false) == xml::XMLP_ret::XML_OK;
  }
  eprosima::fastrtps::SubscriberAttributes a;
  return xml::XMLProfileManager::fillSubscriberAttributes(name, a, false) == xml::XMLP_ret::XML_OK;
}

std::string Context::profile(const std::string& family, bool writer) const {
  const char* end = writer ? ".writer" : ".reader";
  if (!options_.qos_variant.empty()) {
    std::string v = family + "." + options_.qos_variant + end;
    if (has_profile(v, writer)) return v;
  }
  std::string p = family + end;
  if (has_profile(p, writer)) return p;
  return {};
}

std::string Context::writer_profile(const std::string& family) const {
  return profile(family, true);
}

std::string Context::reader_profile(const std::string& family) const {
  return profile(family, false);
}

void Context::request_shutdown(int exit_code) {
  {
    std::lock_guard<std::mutex> l(shutdown_mutex_);
    if (!shutdown_.load()) exit_code_.store(exit_code);
    shutdown_.store(true);
  }
  shutdown_cv_.notify_all();
}

bool Context::wait_for_shutdown(std::int64_t timeout_ns) {
  std::unique_lock<std::mutex> l(shutdown_mutex_);
  shutdown_cv_.wait_for(l, std::chrono::nanoseconds(timeout_ns), [&] { return shutdown_.load(); });
  return shutdown_.load();
}

void Context::register_node(Node* node) {
  std::lock_guard<std::mutex> l(nodes_mutex_);
  nodes_.push_back(node);
}

void Context::unregister_node(Node* node) {
  std::lock_guard<std::mutex> l(nodes_mutex_);
  std::erase(nodes_, node);
}

void Context::start_heartbeats() {
  if (heartbeats_running_.exchange(true)) return;
  heartbeat_thread_ = std::thread([this] { heartbeat_loop(); });
}

void Context::stop_heartbeats() {
  if (!heartbeats_running_.exchange(false)) return;
  shutdown_cv_.notify_all();
  if (heartbeat_thread_.joinable()) heartbeat_thread_.join();
}

void Context::heartbeat_loop() {
  // 10 Hz on the machine's clock: heartbeats are monitoring, not control, and must keep beating
  // when sim time is paused.
  std::int64_t next = monotonic_ns();
  std::uint64_t watchdog_usec = 0;
  const bool watchdog = sd_watchdog_enabled(0, &watchdog_usec) > 0;
  while (heartbeats_running_.load()) {
    {
      // Under the callback gate, as a timer tick: the heartbeat readers of this process (the
      // supervisor's, a recorder's) get them on this thread, not on a control thread's.
      std::scoped_lock gate(callback_gate_);
      std::lock_guard<std::mutex> l(nodes_mutex_);
      for (Node* n : nodes_) n->publish_heartbeat();
    }
    if (watchdog) sd_notify(0, "WATCHDOG=1");
    next += 100'000'000;
    std::unique_lock<std::mutex> l(shutdown_mutex_);
    const auto wait = std::chrono::nanoseconds(std::max<std::int64_t>(0, next - monotonic_ns()));
    shutdown_cv_.wait_for(l, wait, [&] { return !heartbeats_running_.load(); });
  }
}

}  // namespace ascento::fw
