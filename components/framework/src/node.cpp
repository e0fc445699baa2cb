#include "ascento/framework/node.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "ascento/msg/idl_info.hpp"

namespace ascento::fw {

std::uint32_t source_id_of(std::string_view node_name) {
  std::uint32_t h = 2166136261u;
  for (const char c : node_name) {
    h ^= static_cast<std::uint8_t>(c);
    h *= 16777619u;
  }
  return h;
}

Node::Node(Context& context, std::string name)
    : context_(context),
      name_(std::move(name)),
      source_id_(source_id_of(name_)),
      trace_label_(trace::label(name_)) {
  publisher_ = context_.participant()->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  // Readers are created disabled and enabled by activate(): a writer that sees a reader matched
  // knows the node behind it takes samples (the lockstep simulator's step 0 relies on this).
  fdds::SubscriberQos sq = fdds::SUBSCRIBER_QOS_DEFAULT;
  sq.entity_factory().autoenable_created_entities = false;
  subscriber_ = context_.participant()->create_subscriber(sq);
  if (!publisher_ || !subscriber_) {
    throw std::runtime_error("node " + name_ + ": could not create DDS publisher/subscriber");
  }
  heartbeat_ = &create_publisher(topics::kHeartbeat);
  context_.register_node(this);
}

void SubscriptionBase::on_subscription_matched(fdds::DataReader*,
                                               const fdds::SubscriptionMatchedStatus& s) {
  {
    std::lock_guard<std::mutex> l(matched_mutex_);
    auto& v = matched_handles_;
    if (s.current_count_change > 0) {
      v.push_back(s.last_publication_handle);
    } else if (s.current_count_change < 0) {
      v.erase(std::remove(v.begin(), v.end(), s.last_publication_handle), v.end());
      // The accepted writer left: the next writer's first sample is accepted.
      std::uint64_t gone = writer_key(s.last_publication_handle);
      latched_writer_.compare_exchange_strong(gone, 0);
    }
  }
  matched_.store(s.current_count);
}

namespace {
// FNV-1a 64 of the first `n` bytes of a GUID (an instance handle of a publication); never 0.
std::uint64_t guid_hash(const fdds::InstanceHandle_t& handle, std::size_t n) {
  const auto& v = handle.value;  // read access only (operator[] const)
  std::uint64_t x = 0xcbf29ce484222325ULL;
  for (std::size_t i = 0; i < n; ++i) x = (x ^ static_cast<std::uint8_t>(v[i])) * 0x100000001b3ULL;
  return x == 0 ? 1 : x;  // 0 means "none"
}
}  // namespace

std::uint64_t writer_key(const fdds::InstanceHandle_t& handle) { return guid_hash(handle, 16); }
std::uint64_t participant_key(const fdds::InstanceHandle_t& handle) {
  return guid_hash(handle, 12);  // the GUID prefix
}

bool SubscriptionBase::from_accepted_writer(std::uint64_t key) {
  std::uint64_t latched = latched_writer_.load(std::memory_order_acquire);
  if (latched == 0 && latched_writer_.compare_exchange_strong(latched, key)) return true;
  if (latched == key) return true;
  if (refused_writer_samples_.fetch_add(1, std::memory_order_relaxed) == 0) {
    std::fprintf(stderr,
                 "[%s] %s: samples of a second writer refused (one writer only: the first one "
                 "heard, until it leaves)\n",
                 node_ ? node_->name().c_str() : "?", topic_.c_str());
  }
  return false;
}

int SubscriptionBase::matched_writers_in_process() const {
  if (!node_) return 0;
  const auto own = node_->context().participant()->guid().guidPrefix;
  std::lock_guard<std::mutex> l(matched_mutex_);
  int n = 0;
  for (const auto& w : matched_handles_)
    n += eprosima::fastrtps::rtps::iHandle2GUID(w).guidPrefix == own ? 1 : 0;
  return n;
}

void SubscriptionBase::on_requested_deadline_missed(fdds::DataReader*,
                                                    const fdds::RequestedDeadlineMissedStatus& s) {
  if (!options_.on_deadline_missed || !node_) return;
  deadline_total_.store(static_cast<std::uint32_t>(s.total_count), std::memory_order_relaxed);
  node_->context().callback_gate().run_or_defer(deadline_event_);
}

void SubscriptionBase::on_liveliness_changed(fdds::DataReader*,
                                             const fdds::LivelinessChangedStatus& s) {
  if (s.not_alive_count_change <= 0 || !options_.on_liveliness_lost || !node_) return;
  node_->context().callback_gate().run_or_defer(liveliness_event_);
}

void SubscriptionBase::run_event(bool deadline) {
  if (deadline) {
    options_.on_deadline_missed(topic_, deadline_total_.load(std::memory_order_relaxed));
  } else {
    options_.on_liveliness_lost(topic_);
  }
}

Node::~Node() {
  workers_.clear();  // joined before anything they may use goes
  context_.unregister_node(this);
  active_.store(false);
  // Readers first (their listeners are the subscriptions), then writers. Under the gate, so no
  // other thread is running a subscription's queued work while it goes.
  {
    std::scoped_lock gate(context_.callback_gate());
    for (auto& s : subscriptions_) {
      if (s->reader_) subscriber_->delete_datareader(s->reader_);
      s->reader_ = nullptr;
      context_.callback_gate().forget(*s);
      context_.callback_gate().forget(s->deadline_event_);
      context_.callback_gate().forget(s->liveliness_event_);
    }
  }
  subscriptions_.clear();
  for (auto* w : writers_) publisher_->delete_datawriter(w);
  writers_.clear();
  publishers_.clear();
  context_.participant()->delete_subscriber(subscriber_);
  context_.participant()->delete_publisher(publisher_);
}

void Node::activate() {
  on_activate();
  active_.store(true, std::memory_order_release);
  for (auto& s : subscriptions_) {
    if (s->reader_ && s->reader_->enable() != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("node " + name_ + ": could not enable the reader of " + s->topic_);
    }
  }
  state_.store(data::NodeState::kActive);
}

void Node::shutdown() {
  state_.store(data::NodeState::kShuttingDown);
  // Stop first, join after: a worker's last step (a timer tick waiting for the callback gate)
  // sees the stop and does nothing after on_shutdown's safe command.
  for (auto& w : workers_) w->request_stop();
  {
    std::scoped_lock lock(callback_mutex());
    active_.store(false, std::memory_order_release);
    on_shutdown();
  }
  for (auto& w : workers_) w->stop();
  publish_heartbeat();
  if (ascento_thread_allocations && deliveries_.load() > 0) {
    std::fprintf(stderr,
                 "[%s] receive path: %ld allocations in %llu control-topic deliveries after the "
                 "first %.0f s of stamps\n",
                 name_.c_str(), receive_allocations_.load(),
                 static_cast<unsigned long long>(deliveries_.load()),
                 static_cast<double>(kAllocationWarmupNs) / 1e9);
  }
}

Worker& Node::start_worker(const std::string& name, Worker::Body body) {
  workers_.push_back(std::make_unique<Worker>(name_ + "/" + name, std::move(body)));
  return *workers_.back();
}

Worker& Node::start_wall_timer(const std::string& name, std::chrono::nanoseconds period,
                               std::function<void()> tick) {
  return start_worker(name, [this, period, tick = std::move(tick)](Worker& w) {
    while (w.wait_for(period)) {
      std::scoped_lock lock(callback_mutex());
      if (w.stop_requested()) break;
      tick();
    }
  });
}

const TopicInfo& Node::checked_topic(std::string_view topic, const char* idl_name) const {
  const TopicInfo* info = context_.manifest().find(topic);
  if (!info) {
    throw std::invalid_argument("node " + name_ + ": topic '" + std::string(topic) +
                                "' is not in the topic manifest");
  }
  if (info->type != idl_name) {
    throw std::invalid_argument("node " + name_ + ": topic '" + info->name + "' carries " +
                                info->type + ", not " + idl_name);
  }
  return *info;
}

fdds::DataWriter* Node::make_writer(const TopicInfo& info, const std::string& dds_name,
                                    const std::string& family, const fdds::TypeSupport& type) {
  fdds::Topic* topic = context_.topic(dds_name, type);
  const std::string profile = context_.writer_profile(family);
  if (profile.empty()) {
    throw std::runtime_error("node " + name_ + ": no writer profile for QoS family '" + family +
                             "' (topic " + info.name + ")");
  }
  fdds::DataWriter* w = publisher_->create_datawriter_with_profile(topic, profile);
  if (!w) throw std::runtime_error("node " + name_ + ": could not create a writer on " + dds_name);
  writers_.push_back(w);
  return w;
}

fdds::DataReader* Node::make_reader(const TopicInfo& info, const std::string& dds_name,
                                    const std::string& family, const fdds::TypeSupport& type,
                                    fdds::DataReaderListener* listener) {
  fdds::Topic* topic = context_.topic(dds_name, type);
  const std::string profile = context_.reader_profile(family);
  if (profile.empty()) {
    throw std::runtime_error("node " + name_ + ": no reader profile for QoS family '" + family +
                             "' (topic " + info.name + ")");
  }
  fdds::DataReader* r = subscriber_->create_datareader_with_profile(topic, profile, listener,
                                                                    fdds::StatusMask::all());
  if (!r) throw std::runtime_error("node " + name_ + ": could not create a reader on " + dds_name);
  return r;
}

std::vector<std::string> Node::publications() const {
  std::vector<std::string> out;
  for (const auto& p : publishers_) out.push_back(p->topic());
  out.insert(out.end(), raw_publications_.begin(), raw_publications_.end());
  return out;
}

std::vector<std::string> Node::subscriptions() const {
  std::vector<std::string> out;
  for (const auto& s : subscriptions_) {
    out.push_back(
        (s->options_.telemetry ? context_.manifest().at(s->topic_).telemetry_dds_name : s->topic_));
  }
  out.insert(out.end(), raw_subscriptions_.begin(), raw_subscriptions_.end());
  return out;
}

void Node::declare_raw_topics(std::vector<std::string> publishes,
                              std::vector<std::string> subscribes) {
  raw_publications_.insert(raw_publications_.end(), publishes.begin(), publishes.end());
  raw_subscriptions_.insert(raw_subscriptions_.end(), subscribes.begin(), subscribes.end());
}

data::Heartbeat Node::make_heartbeat() {
  data::Heartbeat hb;
  hb.header.stamp_ns = clock().now_ns();
  hb.name = name_;
  char host[64] = {};
  gethostname(host, sizeof(host) - 1);
  hb.host = host;
  hb.pid = static_cast<std::uint32_t>(getpid());
  hb.state = state_.load();
  hb.idl_hash = msg::kIdlHash;
  const LoopStatsSnapshot s = loop_stats_.snapshot_and_reset();
  auto& l = hb.loop;
  l.cycles = s.cycles;
  l.period_mean_us = s.period_mean_us;
  l.period_jitter_us = s.period_jitter_us;
  l.period_max_us = s.period_max_us;
  l.exec_mean_us = s.exec_mean_us;
  l.exec_max_us = s.exec_max_us;
  l.overruns = s.overruns;
  l.rejected_inputs = s.rejected_inputs;
  {
    std::lock_guard<std::mutex> lock(request_mutex_);
    hb.request = request_;
    hb.request_reason = request_reason_;
  }
  // Subscriptions are made before activation; from then on the list no longer changes.
  if (hb.state != data::NodeState::kConfiguring) fill_latency(hb);
  return hb;
}

namespace {
// The heartbeat's bin edges (system.idl, LatencyStats.bins).
constexpr std::array<int, 13> kHeartbeatEdgesUs = {0,    10,   20,   50,    100,   200,    500,
                                                   1000, 2000, 5000, 10000, 20000, 1000000};

void fill_entry(data::LatencyStats& e, std::string_view topic, data::Latency kind,
                const LiveLatencyHistogram& h) {
  e.topic.assign(topic.substr(0, 31));
  e.kind = kind;
  e.count = h.count();
  constexpr std::array<double, 3> kP = {0.5, 0.99, 0.999};
  std::array<double, 3> q{};
  h.percentiles_us(kP, q);
  e.p50_us = static_cast<float>(q[0]);
  e.p99_us = static_cast<float>(q[1]);
  e.p999_us = static_cast<float>(q[2]);
  e.max_us = static_cast<float>(h.max_us());
  std::array<std::uint64_t, kHeartbeatEdgesUs.size() - 1> bins{};
  h.bin_counts(kHeartbeatEdgesUs, bins);
  for (std::size_t i = 0; i < bins.size(); ++i) e.bins[i] = static_cast<std::uint32_t>(bins[i]);
}
}  // namespace

void Node::fill_latency(data::Heartbeat& hb) const {
  std::size_t n = 0;
  for (const auto& s : subscriptions_) {
    if (!s->options_.drives_loop) continue;
    fill_entry(hb.latency[n++], s->topic_, data::Latency::kCallback, loop_callback_);
    break;
  }
  for (const auto& s : subscriptions_) {
    if (n == hb.latency.size()) break;
    fill_entry(hb.latency[n++], s->options_.telemetry ? "tm/" + s->topic_ : s->topic_,
               data::Latency::kDelivery, s->delivery_);
  }
  hb.latency_count = static_cast<std::uint8_t>(n);
}

void Node::set_request(data::NodeRequest request, std::string_view reason) {
  std::lock_guard<std::mutex> lock(request_mutex_);
  request_ = request;
  request_reason_.assign(reason.substr(0, 63));
}

data::NodeRequest Node::request() const {
  std::lock_guard<std::mutex> lock(request_mutex_);
  return request_;
}

void Node::publish_heartbeat() {
  if (!heartbeat_) return;
  data::Heartbeat hb = make_heartbeat();
  heartbeat_->publish(hb);
}

}  // namespace ascento::fw
