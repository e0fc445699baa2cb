// A node binds a component's core to topics: typed publishers and subscriptions by manifest name,
// a heartbeat, loop statistics and a lifecycle (configuring -> active -> shutting down).
//
// Samples are read, not taken: they stay in the reader's KEEP_LAST history until newer ones
// replace them. Fast DDS 2.9 allocates a map node each time a reader's instance goes from
// empty to holding data, so taking every sample cost one allocation per sample received.
//
// Delivery: a subscription's callback runs on the DDS receive thread that got the sample (the
// data-sharing or shared-memory listener thread between processes, the writer's own thread for
// intra-process delivery in a container). Nothing is queued in between: every extra thread
// wake-up costs tens of microseconds on a 2-core machine, more than the whole hop otherwise.
// Every callback of the process runs under the context's callback gate (callback_gate.hpp), so
// a core sees one input at a time even when its topics arrive on different DDS threads, and
// nodes composed in one process publish into each other without a lock-order deadlock. A sample
// that arrives while another thread holds the gate is left in its reader and read by that
// thread before it lets the gate go.
#pragma once

#include <fastdds/dds/core/status/DeadlineMissedStatus.hpp>
#include <fastdds/dds/core/status/LivelinessChangedStatus.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>

#include <atomic>
#include <climits>
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "ascento/framework/clock.hpp"
#include "ascento/framework/context.hpp"
#include "ascento/framework/latency_histogram.hpp"
#include "ascento/framework/loop_stats.hpp"
#include "ascento/framework/trace.hpp"
#include "ascento/framework/worker.hpp"
#include "ascento/msg/convert.hpp"
#include "ascento/msg/msg_traits.hpp"
#include "ascento/msg/system.h"
#include "ascento/topics.hpp"

// Present only in executables that count allocations (ascento_alloc_counter, linked into
// ascento_test_container): the calling thread's operator new calls so far.
extern "C" long ascento_thread_allocations() noexcept __attribute__((weak));

namespace ascento::fw {

// What a node's publishers and subscriptions carry: the plain structs of ascento::data, which
// cores use, or (for tools that handle the wire form) the fastddsgen types themselves.
template <class T>
struct WireType {
  using type = T;
};
template <data::Message T>
struct WireType<T> {
  using type = typename msg::WireOf<T>::type;
};
template <class T>
using wire_t = typename WireType<T>::type;

// FNV-1a 32-bit hash: a node's source_id in every header it writes.
std::uint32_t source_id_of(std::string_view node_name);
// A DDS writer's identity: FNV-1a 64-bit hash of its GUID (the instance handle of its
// publication), never 0. Unlike header.source_id, no participant can write it.
std::uint64_t writer_key(const fdds::InstanceHandle_t& handle);
// The same of the writer's participant (the GUID prefix: one per process and domain).
std::uint64_t participant_key(const fdds::InstanceHandle_t& handle);

// What DDS says about a received sample, beside the sample's own header.
struct SampleMeta {
  std::int64_t source_timestamp_ns = 0;     // writer's clock at write()
  std::int64_t reception_timestamp_ns = 0;  // reader's clock at reception
  std::uint64_t writer = 0;                 // writer_key of the DDS writer
  std::uint64_t participant = 0;            // participant_key of the writer's participant
};

struct SubscribeOptions {
  // This topic drives the node's control loop: callbacks are timed into the loop statistics
  // (heartbeat), with the manifest rate as the expected period.
  bool drives_loop = false;
  // Deadline QoS missed (real time and hardware, `rt` QoS variant): an input stopped.
  std::function<void(const std::string& topic, std::uint32_t total_missed)> on_deadline_missed;
  // Liveliness of a writer lost.
  std::function<void(const std::string& topic)> on_liveliness_lost;
  // Take "tm/<name>" (the telemetry copy) instead of the full-rate topic: remote readers.
  bool telemetry = false;
  // Hear one DDS writer only: the first whose sample arrives, for as long as it stays matched;
  // samples of any other writer are dropped before the callback and counted (rejected inputs,
  // refused_writer_samples()). What the drivers and the simulator do with actuator_command.
  bool single_writer = false;

  // The options of the topic that drives the node's loop.
  static SubscribeOptions loop_driver() {
    SubscribeOptions o;
    o.drives_loop = true;
    return o;
  }
  // One writer heard (single_writer).
  static SubscribeOptions one_writer() {
    SubscribeOptions o;
    o.single_writer = true;
    return o;
  }
};

class Node;

class PublisherBase {
 public:
  virtual ~PublisherBase() = default;
  // Readers currently matched on the full-rate topic.
  virtual int matched_readers() const = 0;
  virtual const std::string& topic() const = 0;
};

// A typed writer on a manifest topic. publish() fills header.seq and header.source_id; the
// caller sets header.stamp_ns (the sample's time). Never blocks on a slow reader (QoS profiles).
// A plain struct is converted into a wire sample the publisher keeps, so publishing allocates
// nothing.
template <class T>
class Publisher final : public PublisherBase {
 public:
  // Returns false if DDS refused the sample (logged by the caller, never thrown).
  bool publish(T& msg) {
    if constexpr (data::Message<T>) {
      msg.header.seq = seq_++;
      msg.header.source_id = source_id_;
      msg::to_wire(msg, wire_);
      return write(wire_);
    } else {
      msg.header().seq(seq_++);
      msg.header().source_id(source_id_);
      return write(msg);
    }
  }
  int matched_readers() const override {
    fdds::PublicationMatchedStatus st;
    writer_->get_publication_matched_status(st);
    return st.current_count;
  }
  const std::string& topic() const override { return topic_; }
  std::uint64_t failed_writes() const { return failed_.load(std::memory_order_relaxed); }
  std::uint32_t next_seq() const { return seq_; }

 private:
  friend class Node;
  bool write(wire_t<T>& msg) {
    const bool traced = trace::enabled();
    const std::int64_t t0 = traced ? monotonic_ns() : 0;
    const bool ok = writer_->write(&msg);
    if (traced) {
      const std::int64_t t1 = monotonic_ns();
      trace::record({.t0_ns = t0,
                     .tm_ns = t1,
                     .t1_ns = t1,
                     .stamp_ns = msg.header().stamp_ns(),
                     .seq = msg.header().seq(),
                     .source_id = msg.header().source_id(),
                     .node = trace_node_,
                     .what = trace_topic_,
                     .kind = trace::Kind::kPublish});
    }
    if (telemetry_writer_ && ++since_telemetry_ >= decimation_) {
      since_telemetry_ = 0;
      telemetry_writer_->write(&msg);
    }
    if (!ok) failed_.fetch_add(1, std::memory_order_relaxed);
    return ok;
  }
  struct Empty {};
  [[no_unique_address]] std::conditional_t<data::Message<T>, wire_t<T>, Empty> wire_{};
  std::string topic_;
  fdds::DataWriter* writer_ = nullptr;
  fdds::DataWriter* telemetry_writer_ = nullptr;
  std::uint32_t decimation_ = 1;
  std::uint32_t since_telemetry_ = 0;
  std::uint32_t seq_ = 0;
  std::uint32_t source_id_ = 0;
  std::uint16_t trace_node_ = 0, trace_topic_ = 0;
  std::atomic<std::uint64_t> failed_{0};
};

class SubscriptionBase : public fdds::DataReaderListener, public CallbackGate::Deferred {
 public:
  ~SubscriptionBase() override = default;
  int matched_writers() const { return matched_.load(); }
  // Of those, the writers of this process's participant (intra-process delivery).
  int matched_writers_in_process() const;
  const std::string& topic() const { return topic_; }
  std::uint64_t received() const { return received_.load(std::memory_order_relaxed); }
  // Write (DDS source timestamp) to the start of this node's callback, since activation
  // (heartbeat LATENCY_DELIVERY).
  const LiveLatencyHistogram& delivery_latency() const { return delivery_; }
  // With SubscribeOptions::single_writer: samples of other writers than the accepted one.
  std::uint64_t refused_writer_samples() const {
    return refused_writer_samples_.load(std::memory_order_relaxed);
  }

 protected:
  friend class Node;
  // Counts the matched writers and keeps their handles (Fast DDS 2.9 has no
  // get_matched_publications).
  void on_subscription_matched(fdds::DataReader*,
                               const fdds::SubscriptionMatchedStatus& s) override;
  // single_writer: whether a sample of `writer` is heard (latches the first writer).
  bool from_accepted_writer(std::uint64_t writer);
  // DDS events: the handlers run under the callback gate like a sample's callback (Fast DDS
  // calls these holding the reader's lock, so they must not wait for the gate either).
  void on_requested_deadline_missed(fdds::DataReader*,
                                    const fdds::RequestedDeadlineMissedStatus& s) override;
  void on_liveliness_changed(fdds::DataReader*, const fdds::LivelinessChangedStatus& s) override;
  // Reads and delivers what the reader holds (the gate held).
  void run_deferred() override { drain(); }
  virtual void drain() = 0;

  // A DDS event, handed to the gate.
  class Event final : public CallbackGate::Deferred {
   public:
    Event(SubscriptionBase& owner, bool deadline) : owner_(owner), deadline_(deadline) {}
    void run_deferred() override { owner_.run_event(deadline_); }

   private:
    SubscriptionBase& owner_;
    bool deadline_;
  };
  void run_event(bool deadline);
  Event deadline_event_{*this, true}, liveliness_event_{*this, false};
  std::atomic<std::uint32_t> deadline_total_{0};

  Node* node_ = nullptr;
  std::string topic_;
  SubscribeOptions options_;
  fdds::DataReader* reader_ = nullptr;
  std::uint16_t trace_node_ = 0, trace_topic_ = 0;
  bool control_topic_ = false;  // of the `control` QoS family: the 1 kHz path
  std::atomic<int> matched_{0};
  std::atomic<std::uint64_t> received_{0};
  LiveLatencyHistogram delivery_;
  std::atomic<std::uint64_t> latched_writer_{0};  // single_writer: writer_key, 0 for none yet
  std::atomic<std::uint64_t> refused_writer_samples_{0};
  mutable std::mutex matched_mutex_;
  std::vector<fdds::InstanceHandle_t> matched_handles_;
};

template <class T>
class Subscription final : public SubscriptionBase {
 public:
  using Callback = std::function<void(const T&, const SampleMeta&)>;

 private:
  friend class Node;
  void on_data_available(fdds::DataReader* reader) override;
  void drain() override;
  Callback callback_;
  wire_t<T> sample_{};  // taken into, so the callback path does not allocate
  struct Empty {};
  [[no_unique_address]] std::conditional_t<data::Message<T>, T, Empty> plain_{};
};

class Node {
 public:
  // Registers with the context's heartbeat; `name` is unique within the deployment.
  Node(Context& context, std::string name);
  virtual ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  const std::string& name() const { return name_; }
  std::uint32_t source_id() const { return source_id_; }
  Context& context() { return context_; }
  Clock& clock() { return context_.clock(); }
  data::NodeState state() const { return state_.load(); }
  LoopStats& loop_stats() { return loop_stats_; }
  void count_rejected_input() { loop_stats_.count_rejected_input(); }

  // Called by the runtime once every node of the process is configured. Readers are created
  // disabled and enabled here, so no writer matches them (or sends them samples) before; samples
  // that still arrive before activation are dropped (counted in dropped_before_active()).
  void activate();
  // Called by the runtime before entities are deleted: asks the workers to stop, runs
  // on_shutdown() under the callback gate, then joins the workers.
  void shutdown();
  std::uint64_t dropped_before_active() const { return dropped_inactive_.load(); }
  // Where allocations are counted (ascento_thread_allocations): those of the receive path (read
  // and callbacks) of the control topics (QoS family `control`, the 1 kHz path) for samples
  // stamped kAllocationWarmupNs or more after the first one (the simulator's warm-up is the
  // same second), printed at shutdown.
  static constexpr std::int64_t kAllocationWarmupNs = 1'000'000'000;
  void count_receive_allocations(long n, std::int64_t stamp_ns) {
    std::int64_t first = first_stamp_ns_.load(std::memory_order_relaxed);
    if (first == INT64_MIN) {
      first_stamp_ns_.compare_exchange_strong(first, stamp_ns);
      first = first_stamp_ns_.load(std::memory_order_relaxed);
    }
    if (stamp_ns - first < kAllocationWarmupNs) return;
    deliveries_.fetch_add(1, std::memory_order_relaxed);
    receive_allocations_.fetch_add(n, std::memory_order_relaxed);
  }

  // A writer on a manifest topic (ascento/topics.hpp: topics::kImu, ...), carrying its plain
  // struct. Throws std::invalid_argument (the run-time manifest lacks it) or std::runtime_error
  // (DDS refused).
  template <class T>
  Publisher<T>& create_publisher(const data::Topic<T>& topic) {
    return create_publisher<T>(topic.name);
  }

  // A reader on a manifest topic calling `callback` per valid sample.
  template <class T>
  Subscription<T>& subscribe(const data::Topic<T>& topic,
                             typename Subscription<T>::Callback callback,
                             const SubscribeOptions& options = {}) {
    return subscribe<T>(topic.name, std::move(callback), options);
  }

  // By name, for tools whose topics come from their command line: T must be the manifest's type
  // for it (a plain struct or its fastddsgen type). Throws std::invalid_argument (unknown topic,
  // wrong type) or std::runtime_error (DDS refused).
  template <class T>
  Publisher<T>& create_publisher(std::string_view topic);
  template <class T>
  Subscription<T>& subscribe(std::string_view topic, typename Subscription<T>::Callback callback,
                             const SubscribeOptions& options = {});

  // What this node asks the supervisor for (msg::NODE_REQUEST_*), carried by every heartbeat
  // from now on until changed; `reason` (at most 63 characters kept) becomes the mode detail.
  // Thread-safe.
  void set_request(data::NodeRequest request, std::string_view reason);
  data::NodeRequest request() const;

  // What this node publishes and subscribes to (manifest names; a telemetry subscription as
  // "tm/NAME"), in the order declared: its typed publishers and subscriptions, and the topics it
  // declared it handles itself (declare_raw_topics). `ascento_NODE --describe` prints these.
  std::vector<std::string> publications() const;
  std::vector<std::string> subscriptions() const;

  // This node's label in the process's trace (trace.hpp; 0 when tracing is off).
  std::uint16_t trace_label() const { return trace_label_; }

  // The heartbeat sample this node would publish now.
  data::Heartbeat make_heartbeat();
  void publish_heartbeat();

 protected:
  // Lifecycle hooks of the component.
  virtual void on_activate() {}
  // Write stop commands here (safe stop is the default): the writers still exist.
  virtual void on_shutdown() {}
  // The process's callback gate (a Lockable): lock it around code of a thread of the node's
  // own that must not run beside a callback. Callbacks and timer ticks already hold it.
  CallbackGate& callback_mutex() { return context_.callback_gate(); }
  // A thread of the node's own (worker.hpp), asked to stop before on_shutdown() and joined after
  // it (and by ~Node). Start it in on_activate().
  Worker& start_worker(const std::string& name, Worker::Body body);
  // Every `period` of wall time, `tick()` under the callback gate, so never beside a
  // subscription callback or on_shutdown(); once the node is stopping, no tick runs.
  Worker& start_wall_timer(const std::string& name, std::chrono::nanoseconds period,
                           std::function<void()> tick);
  // For a node with readers or writers of its own outside the typed API (the recorder, the
  // player): the manifest topics they carry, so the deployment graph shows them.
  void declare_raw_topics(std::vector<std::string> publishes, std::vector<std::string> subscribes);

 private:
  template <class T>
  friend class Subscription;
  const TopicInfo& checked_topic(std::string_view topic, const char* idl_name) const;
  fdds::DataWriter* make_writer(const TopicInfo& info, const std::string& dds_name,
                                const std::string& family, const fdds::TypeSupport& type);
  fdds::DataReader* make_reader(const TopicInfo& info, const std::string& dds_name,
                                const std::string& family, const fdds::TypeSupport& type,
                                fdds::DataReaderListener* listener);
  bool accepts_samples() const { return active_.load(std::memory_order_acquire); }
  void fill_latency(data::Heartbeat& hb) const;

  Context& context_;
  std::string name_;
  std::uint32_t source_id_;
  std::uint16_t trace_label_;
  std::atomic<data::NodeState> state_{data::NodeState::kConfiguring};
  std::atomic<bool> active_{false};
  std::atomic<std::uint64_t> dropped_inactive_{0};
  std::atomic<std::uint64_t> deliveries_{0};
  std::atomic<std::int64_t> first_stamp_ns_{INT64_MIN};
  std::atomic<long> receive_allocations_{0};
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::vector<std::unique_ptr<PublisherBase>> publishers_;
  std::vector<std::unique_ptr<SubscriptionBase>> subscriptions_;
  std::vector<fdds::DataWriter*> writers_;
  std::vector<std::string> raw_publications_, raw_subscriptions_;
  std::vector<std::unique_ptr<Worker>> workers_;
  LoopStats loop_stats_;
  LiveLatencyHistogram loop_callback_;  // the loop-driving callback's run time (heartbeat)
  Publisher<data::Heartbeat>* heartbeat_ = nullptr;
  std::uint32_t heartbeat_seq_ = 0;
  mutable std::mutex request_mutex_;
  data::NodeRequest request_ = data::NodeRequest::kNone;
  std::string request_reason_;
};

// ---- templates ----

template <class T>
Publisher<T>& Node::create_publisher(std::string_view topic) {
  using Traits = msg::PubSubTypeOf<wire_t<T>>;
  const TopicInfo& info = checked_topic(topic, Traits::kIdlName);
  auto pub = std::make_unique<Publisher<T>>();
  pub->topic_ = info.name;
  pub->source_id_ = source_id_;
  pub->trace_node_ = trace_label_;
  pub->trace_topic_ = trace::label(info.name);
  pub->writer_ =
      make_writer(info, info.dds_name, info.qos, fdds::TypeSupport(new typename Traits::type()));
  if (!info.telemetry_dds_name.empty()) {
    pub->telemetry_writer_ = make_writer(info, info.telemetry_dds_name, "telemetry",
                                         fdds::TypeSupport(new typename Traits::type()));
    pub->decimation_ = static_cast<std::uint32_t>(std::lround(info.rate_hz / info.telemetry_hz));
    if (pub->decimation_ == 0) pub->decimation_ = 1;
  }
  auto& ref = *pub;
  publishers_.push_back(std::move(pub));
  return ref;
}

template <class T>
Subscription<T>& Node::subscribe(std::string_view topic,
                                 typename Subscription<T>::Callback callback,
                                 const SubscribeOptions& options) {
  using Traits = msg::PubSubTypeOf<wire_t<T>>;
  const TopicInfo& info = checked_topic(topic, Traits::kIdlName);
  auto sub = std::make_unique<Subscription<T>>();
  sub->node_ = this;
  sub->topic_ = info.name;
  sub->options_ = options;
  sub->callback_ = std::move(callback);
  sub->trace_node_ = trace_label_;
  sub->control_topic_ = info.qos == "control";
  sub->trace_topic_ = trace::label(sub->options_.telemetry ? "tm/" + info.name : info.name);
  if (sub->options_.drives_loop && info.rate_hz > 0) {
    loop_stats_.set_expected_period_ns(static_cast<std::int64_t>(1e9 / info.rate_hz));
  }
  const bool tm = sub->options_.telemetry;
  if (tm && info.telemetry_dds_name.empty()) {
    throw std::invalid_argument("topic '" + info.name + "' has no telemetry copy (manifest)");
  }
  auto& ref = *sub;
  sub->reader_ =
      make_reader(info, tm ? info.telemetry_dds_name : info.dds_name, tm ? "telemetry" : info.qos,
                  fdds::TypeSupport(new typename Traits::type()), sub.get());
  subscriptions_.push_back(std::move(sub));
  return ref;
}

template <class T>
void Subscription<T>::on_data_available(fdds::DataReader*) {
  node_->context().callback_gate().run_or_defer(*this);
}

template <class T>
void Subscription<T>::drain() {
  fdds::DataReader* reader = reader_;
  if (reader == nullptr) return;
  const bool counting = control_topic_ && ascento_thread_allocations != nullptr;
  const long allocations_before = counting ? ascento_thread_allocations() : 0;
  fdds::SampleInfo info;
  while (reader->read_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;
    received_.fetch_add(1, std::memory_order_relaxed);
    if (!node_->accepts_samples()) {
      node_->dropped_inactive_.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    SampleMeta meta;
    meta.source_timestamp_ns = info.source_timestamp.to_ns();
    meta.reception_timestamp_ns = info.reception_timestamp.to_ns();
    meta.writer = writer_key(info.publication_handle);
    meta.participant = participant_key(info.publication_handle);
    if (options_.single_writer && !from_accepted_writer(meta.writer)) {
      node_->count_rejected_input();
      continue;
    }
    delivery_.record(system_ns() - meta.source_timestamp_ns);
    const bool traced = trace::enabled();
    const std::int64_t taken = traced ? monotonic_ns() : 0;
    const std::int64_t start = options_.drives_loop || traced ? monotonic_ns() : 0;
    // The header before the callback: a callback may publish on an intra-process path that
    // takes into this very sample buffer again.
    const std::int64_t stamp = traced ? sample_.header().stamp_ns() : 0;
    const std::uint32_t seq = traced ? sample_.header().seq() : 0;
    const std::uint32_t source = traced ? sample_.header().source_id() : 0;
    if constexpr (data::Message<T>) {
      msg::from_wire(sample_, plain_);
      callback_(plain_, meta);
    } else {
      callback_(sample_, meta);
    }
    const std::int64_t end = options_.drives_loop || traced ? monotonic_ns() : 0;
    if (options_.drives_loop) {
      node_->loop_stats_.record(start, end);
      node_->loop_callback_.record(end - start);
    }
    if (traced) {
      trace::record({.t0_ns = taken,
                     .tm_ns = start,
                     .t1_ns = end,
                     .stamp_ns = stamp,
                     .seq = seq,
                     .source_id = source,
                     .node = trace_node_,
                     .what = trace_topic_,
                     .kind = trace::Kind::kCallback});
    }
  }
  if (counting) {
    node_->count_receive_allocations(ascento_thread_allocations() - allocations_before,
                                     sample_.header().stamp_ns());
  }
}

}  // namespace ascento::fw
