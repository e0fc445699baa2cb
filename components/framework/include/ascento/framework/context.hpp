// One Context per process: the DomainParticipant every node of the process shares, the topic
// manifest, the QoS profiles, the clock and the heartbeat thread.
#pragma once

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <atomic>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "ascento/framework/callback_gate.hpp"
#include "ascento/framework/clock.hpp"
#include "ascento/framework/manifest.hpp"

namespace ascento::fw {

namespace fdds = eprosima::fastdds::dds;  // not `dds`: Fast DDS declares a global ::dds namespace

class Node;

struct ContextOptions {
  std::string process_name = "ascento";
  // DDS domain: --domain, else $ASCENTO_DOMAIN_ID, else 0 (resolve_domain_id()).
  int domain_id = 0;
  // QoS profile XML; empty: the profiles embedded from config/dds_profiles.xml.
  std::string qos_file;
  // Participant profile in that XML (discovery, transports): deployments choose e.g. one with
  // initial peers or a discovery server.
  std::string participant_profile = "ascento.participant";
  // "rt": readers take "<family>.rt.reader" where it exists (Deadline, Liveliness).
  std::string qos_variant;
  // Topic manifest YAML; empty: the manifest embedded from config/topics.yaml.
  std::string manifest_file;
  // Follow the `clock` topic instead of the machine's monotonic clock.
  bool use_sim_time = false;
};

// The domain id from the environment ($ASCENTO_DOMAIN_ID), or `fallback`. Throws
// std::invalid_argument for a value that is not an integer in 0..232.
int resolve_domain_id(int fallback = 0);

class Context {
 public:
  // Creates the participant. Throws std::runtime_error if the profiles do not load or the
  // participant cannot be created.
  explicit Context(ContextOptions options);
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  fdds::DomainParticipant* participant() { return participant_; }
  const TopicManifest& manifest() const { return *manifest_; }
  const ContextOptions& options() const { return options_; }
  Clock& clock() { return *clock_; }
  // The sim clock when use_sim_time, else nullptr.
  SimClock* sim_clock() { return sim_clock_; }
  // What every callback of every node of this process runs under (callback_gate.hpp).
  CallbackGate& callback_gate() { return callback_gate_; }

  // The DDS topic of `dds_name` with type `type` registered once per participant.
  // Throws std::runtime_error if creation fails.
  fdds::Topic* topic(const std::string& dds_name, const fdds::TypeSupport& type);
  // Profile names for a QoS family, honouring the variant; empty if the XML lacks them.
  std::string writer_profile(const std::string& family) const;
  std::string reader_profile(const std::string& family) const;

  // Ends the process's main loop (run_nodes) with `exit_code`.
  void request_shutdown(int exit_code = 0);
  bool shutdown_requested() const { return shutdown_.load(); }
  int exit_code() const { return exit_code_.load(); }
  // Blocks until request_shutdown() or the timeout; returns shutdown_requested().
  bool wait_for_shutdown(std::int64_t timeout_ns);

  // Heartbeats: every registered node publishes one at 10 Hz from one thread of the context.
  void register_node(Node* node);
  void unregister_node(Node* node);
  void start_heartbeats();
  void stop_heartbeats();

 private:
  void heartbeat_loop();
  bool has_profile(const std::string& name, bool writer) const;
  // family.VARIANT.writer (or .reader) if the QoS file has it, else family.writer, else "".
  std::string profile(const std::string& family, bool writer) const;

  ContextOptions options_;
  std::unique_ptr<TopicManifest> manifest_;
  std::unique_ptr<Clock> clock_;
  SimClock* sim_clock_ = nullptr;
  CallbackGate callback_gate_;
  fdds::DomainParticipant* participant_ = nullptr;
  std::mutex topics_mutex_;
  std::map<std::string, fdds::Topic*> topics_;

  std::atomic<bool> shutdown_{false};
  std::atomic<int> exit_code_{0};
  std::mutex shutdown_mutex_;
  std::condition_variable shutdown_cv_;

  std::mutex nodes_mutex_;
  std::vector<Node*> nodes_;
  std::thread heartbeat_thread_;
  std::atomic<bool> heartbeats_running_{false};
};

}  // namespace ascento::fw
