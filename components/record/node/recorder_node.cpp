// The recorder node: every selected manifest topic into an MCAP file, payloads as received.
//
// Samples are taken as raw bytes (RawType) on the DDS receive thread and copied into a bounded
// ring of preallocated slots; one writer thread drains the ring into the MCAP writer. A full
// ring drops the sample and counts it: the DDS thread never waits for the disk.
//
// The raw readers live on a participant of their own: the framework's participant registers the
// generated type support under the same type names (heartbeats), and one participant holds one
// type support per name.
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <sstream>
#include <thread>

#include "ascento/framework/registry.hpp"
#include "ascento/mcap/writer.hpp"
#include "ascento/msg/idl_info.hpp"
#include "ascento/record/cdr.hpp"
#include "ascento/record/raw_dds.hpp"
#include "ascento/record/selection.hpp"

namespace ascento::record {
namespace {

namespace fdds = eprosima::fastdds::dds;

mcap::Compression compression_of(const std::string& s) {
  if (s == "zstd") return mcap::Compression::kZstd;
  if (s == "lz4") return mcap::Compression::kLz4;
  return mcap::Compression::kNone;
}

class RecorderNode;

struct TopicReader final : fdds::DataReaderListener {
  RecorderNode* owner = nullptr;
  std::uint16_t channel = 0;
  std::string name;      // manifest name
  std::string dds_name;  // channel topic
  bool telemetry = false;
  fdds::DataReader* reader = nullptr;
  fdds::Topic* topic = nullptr;
  std::mutex take_mutex;
  RawSample sample;
  std::atomic<int> matched{0};
  std::atomic<std::uint64_t> received{0};
  std::atomic<std::uint64_t> dds_lost{0};

  void on_data_available(fdds::DataReader* r) override;
  void on_sample_lost(fdds::DataReader*, const fdds::SampleLostStatus& s) override {
    dds_lost.store(static_cast<std::uint64_t>(s.total_count));
  }
  void on_subscription_matched(fdds::DataReader*,
                               const fdds::SubscriptionMatchedStatus& s) override {
    matched.store(s.current_count);
  }
};

class RecorderNode final : public fw::Node {
 public:
  struct Params {
    std::string output = "recording.mcap";  // path; with splitting, <stem>_000<ext>, ...
    std::string include;                    // comma-separated names or globs; empty = all
    std::string exclude;
    bool telemetry = false;            // also record the tm/ copies
    std::string compression = "zstd";  // zstd | lz4 | none
    int compression_level = 1;         // zstd 1..19 (1: fastest)
    int chunk_kb = 1024;               // chunk size [KiB], 1..65536
    double chunk_max_s = 0.5;          // chunk duration bound [s], 0 = none
    double split_size_mb = 0;          // [MiB], 0 = one file
    double split_duration_s = 0;       // [s], 0 = one file
    int queue_capacity = 16384;        // samples between the DDS threads and the writer
    int history_depth = 64;            // reader history per topic (KEEP_LAST)
    double duration_s = 0;             // stop after this long [s] (0 = until a signal)
    // On a stop, samples already on their way are still written: the readers stay until none
    // has come for 50 ms, at most this long [s] (0: stop at once).
    double drain_s = 1.0;
    // Report ready only once each of these topics (comma-separated manifest names) has a
    // matched writer, at most ready_timeout_s (then exit 1): a lockstep harness that starts the
    // sim first then knows the recorder hears it.
    std::string ready_topics;
    double ready_timeout_s = 10;
  };

  static Params load_params(const params::Tree& tree, const std::string& name) {
    const auto n = tree.optional_section(name);
    Params p;
    p.output = n.get<std::string>("output", p.output,
                                  [](const std::string& s) -> std::optional<std::string> {
                                    if (s.empty()) return "must not be empty";
                                    return std::nullopt;
                                  });
    p.include = n.get<std::string>("include", p.include);
    p.exclude = n.get<std::string>("exclude", p.exclude);
    p.telemetry = n.get<bool>("telemetry", p.telemetry);
    p.compression = n.get<std::string>("compression", p.compression,
                                       [](const std::string& s) -> std::optional<std::string> {
                                         if (s == "zstd" || s == "lz4" || s == "none")
                                           return std::nullopt;
                                         return "must be zstd, lz4 or none (got '" + s + "')";
                                       });
    p.compression_level =
        n.get<int>("compression_level", p.compression_level, params::int_in_range(1, 19));
    p.chunk_kb = n.get<int>("chunk_kb", p.chunk_kb, params::int_in_range(1, 65536));
    p.chunk_max_s = n.get<double>("chunk_max_s", p.chunk_max_s, params::in_range(0, 3600));
    p.split_size_mb = n.get<double>("split_size_mb", p.split_size_mb, params::in_range(0, 1e6));
    p.split_duration_s =
        n.get<double>("split_duration_s", p.split_duration_s, params::in_range(0, 1e7));
    p.queue_capacity =
        n.get<int>("queue_capacity", p.queue_capacity, params::int_in_range(16, 1 << 22));
    p.history_depth = n.get<int>("history_depth", p.history_depth, params::int_in_range(1, 100000));
    p.duration_s = n.get<double>("duration_s", p.duration_s, params::in_range(0, 1e7));
    p.drain_s = n.get<double>("drain_s", p.drain_s, params::in_range(0, 60));
    p.ready_topics = n.get<std::string>("ready_topics", p.ready_topics);
    p.ready_timeout_s =
        n.get<double>("ready_timeout_s", p.ready_timeout_s, params::in_range(0, 3600));
    n.reject_unknown_keys();
    return p;
  }

  RecorderNode(fw::Context& ctx, std::string name, const Params& p)
      : Node(ctx, std::move(name)), p_(p) {
    selection_.include = split_list(p_.include);
    selection_.exclude = split_list(p_.exclude);
    selection_.telemetry = p_.telemetry;
    mcap::WriterOptions o;
    o.compression = compression_of(p_.compression);
    o.compression_level = p_.compression_level;
    o.chunk_size_bytes = static_cast<std::uint64_t>(p_.chunk_kb) * 1024;
    o.chunk_max_duration_ns = static_cast<std::uint64_t>(p_.chunk_max_s * 1e9);
    o.split_size_bytes = static_cast<std::uint64_t>(p_.split_size_mb * 1024 * 1024);
    o.split_duration_ns = static_cast<std::uint64_t>(p_.split_duration_s * 1e9);
    o.library = "ascento_recorder";
    writer_ = std::make_unique<mcap::Writer>(p_.output, o);

    // Channels first (the writer is single-threaded and its thread is not running yet).
    const auto& catalog = TypeCatalog::embedded();
    std::uint32_t max_payload = 0;
    for (const auto& t : ctx.manifest().topics()) {
      const auto& entry = catalog.at(t.type);
      for (int copy = 0; copy < 2; ++copy) {
        const bool tm = copy == 1;
        if (tm && t.telemetry_dds_name.empty()) continue;
        const std::string& dds = tm ? t.telemetry_dds_name : t.dds_name;
        if (!selection_.selects(t.name, dds, tm)) continue;
        const auto schema = writer_->add_schema(entry.idl_name, "omgidl", entry.flattened);
        auto r = std::make_unique<TopicReader>();
        r->owner = this;
        r->name = t.name;
        r->dds_name = dds;
        r->telemetry = tm;
        r->channel = writer_->add_channel(schema, dds, "cdr",
                                          {{"dds_type", t.dds_type},
                                           {"qos", tm ? "telemetry" : t.qos},
                                           {"manifest_name", t.name}});
        r->sample.bytes.reserve(entry.max_payload);
        max_payload = std::max(max_payload, entry.max_payload);
        readers_.push_back(std::move(r));
      }
    }
    if (readers_.empty()) {
      throw std::invalid_argument("recorder '" + this->name() + "': include '" + p_.include +
                                  "' / exclude '" + p_.exclude + "' select no manifest topic");
    }
    std::vector<std::string> recorded;
    for (const auto& r : readers_) recorded.push_back(r->telemetry ? r->dds_name : r->name);
    declare_raw_topics({}, recorded);
    std::ostringstream hash;
    hash << std::hex << msg::kIdlHash;
    writer_->add_metadata("ascento.recording", {{"idl_hash", hash.str()},
                                                {"include", p_.include},
                                                {"exclude", p_.exclude},
                                                {"topics", std::to_string(readers_.size())}});
    // One arena for every queued payload, allocated once and left untouched: its pages are
    // only backed as the ring reaches them (16384 reserved vectors took 0.16 s to make).
    ring_.resize(static_cast<std::size_t>(p_.queue_capacity));
    slot_bytes_ = max_payload;
    arena_.reset(new std::byte[ring_.size() * slot_bytes_]);
  }

  ~RecorderNode() override { stop_all(); }

  // DDS receive thread: copy out, never wait for the writer.
  void enqueue(TopicReader& r, const RawSample& s, const fdds::SampleInfo& info) {
    r.received.fetch_add(1, std::memory_order_relaxed);
    const auto header = cdr::read_header(s.bytes);
    const std::int64_t source_ns = info.source_timestamp.to_ns();
    bool wake = false;
    {
      std::lock_guard<std::mutex> l(queue_mutex_);
      if (!header || header->stamp_ns < 0) ++bad_headers_;
      // tm/ copies carry every n-th seq of the full-rate topic: gaps there are by design.
      if (header && !r.telemetry) {
        sequences_.observe(r.channel, fw::writer_key(info.publication_handle), header->seq);
      }
      if (count_ == ring_.size()) {
        ++queue_drops_;
      } else if (s.bytes.size() > slot_bytes_) {
        ++bad_headers_;  // larger than the type's bound: not a sample of this topic
      } else {
        const std::size_t i = (head_ + count_) % ring_.size();
        auto& slot = ring_[i];
        slot.channel_id = r.channel;
        slot.log_time_ns = static_cast<std::uint64_t>(header && header->stamp_ns >= 0
                                                          ? header->stamp_ns
                                                          : std::max<std::int64_t>(source_ns, 0));
        slot.publish_time_ns = static_cast<std::uint64_t>(std::max<std::int64_t>(source_ns, 0));
        slot.size = static_cast<std::uint32_t>(s.bytes.size());
        std::copy_n(s.bytes.begin(), slot.size, arena_.get() + i * slot_bytes_);
        ++count_;
        max_depth_ = std::max(max_depth_, count_);
        // The writer sleeps between batches (at most kWriterNap): waking it per sample cost a
        // futex call and a context switch per sample.
        wake = writer_waiting_ && count_ >= wake_batch();
      }
    }
    if (wake) queue_cv_.notify_one();
  }

 protected:
  void on_activate() override {
    auto& ctx = context();
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    fdds::DomainParticipantQos pqos;
    if (factory->get_participant_qos_from_profile(ctx.options().participant_profile, pqos) !=
        ReturnCode_t::RETCODE_OK) {
      pqos = fdds::PARTICIPANT_QOS_DEFAULT;
    }
    widen_receive_buffers(pqos);
    pqos.name(name() + ".raw");
    participant_ = factory->create_participant(ctx.participant()->get_domain_id(), pqos);
    if (!participant_) throw std::runtime_error("recorder: could not create its participant");
    subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    const auto& catalog = TypeCatalog::embedded();
    for (auto& r : readers_) {
      const auto* t = ctx.manifest().find(r->name);
      const auto& entry = catalog.at(t->type);
      fdds::TypeSupport type(new RawType(t->dds_type, entry.max_payload));
      if (!participant_->find_type(t->dds_type)) type.register_type(participant_);
      r->topic = participant_->create_topic(r->dds_name, t->dds_type, fdds::TOPIC_QOS_DEFAULT);
      const std::string family = r->telemetry ? "telemetry" : t->qos;
      fdds::DataReaderQos qos = fdds::DATAREADER_QOS_DEFAULT;
      const std::string profile = ctx.reader_profile(family);
      if (profile.empty() ||
          subscriber_->get_datareader_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
        throw std::runtime_error("recorder: no reader profile for QoS family '" + family + "'");
      }
      // Keep more than a control reader does: the listener takes at once, but a burst of
      // several writers on one topic must not overwrite samples before the take.
      if (qos.history().kind == fdds::KEEP_LAST_HISTORY_QOS) qos.history().depth = p_.history_depth;
      if (qos.resource_limits().max_samples > 0 &&
          qos.resource_limits().max_samples < p_.history_depth) {
        qos.resource_limits().max_samples = p_.history_depth;
        qos.resource_limits().max_samples_per_instance = p_.history_depth;
      }
      if (!r->topic) throw std::runtime_error("recorder: could not create topic " + r->dds_name);
      r->reader = subscriber_->create_datareader(r->topic, qos, r.get(), fdds::StatusMask::all());
      if (!r->reader)
        throw std::runtime_error("recorder: could not create a reader on " + r->dds_name);
    }
    start_ns_ = fw::monotonic_ns();
    writer_thread_ = std::thread([this] { write_loop(); });
    if (!wait_for_ready_topics()) {
      context().request_shutdown(1);
      return;
    }
    std::printf("[%s] ready: %zu topics -> %s\n", name().c_str(), readers_.size(),
                p_.output.c_str());
    std::fflush(stdout);
  }

  void on_shutdown() override { stop_all(); }

 private:
  // A recorder takes every control topic at once: after a scheduling stall of its receive
  // thread (hundreds of ms on a loaded 2-core machine) the default listening queues (512
  // shared-memory descriptors, the kernel's default UDP buffer) overflow and best-effort samples
  // are lost. Its own participant gets deeper ones; discovery settings stay the profile's.
  void widen_receive_buffers(fdds::DomainParticipantQos& q) const {
    namespace rtps = eprosima::fastdds::rtps;
    constexpr std::uint32_t kSegment = 16u << 20;
    constexpr std::uint32_t kPortQueue = 16384;
    constexpr std::uint32_t kUdpBuffer = 8u << 20;
    auto& t = q.transport();
    if (t.use_builtin_transports && t.user_transports.empty()) {
      t.use_builtin_transports = false;
      auto shm = std::make_shared<rtps::SharedMemTransportDescriptor>();
      shm->segment_size(kSegment);
      shm->port_queue_capacity(kPortQueue);
      t.user_transports.push_back(shm);
      auto udp = std::make_shared<rtps::UDPv4TransportDescriptor>();
      udp->receiveBufferSize = kUdpBuffer;
      t.user_transports.push_back(udp);
      return;
    }
    for (auto& d : t.user_transports) {
      if (auto shm = std::dynamic_pointer_cast<rtps::SharedMemTransportDescriptor>(d)) {
        shm->segment_size(std::max(shm->segment_size(), kSegment));
        shm->port_queue_capacity(std::max(shm->port_queue_capacity(), kPortQueue));
      } else if (auto udp = std::dynamic_pointer_cast<rtps::UDPv4TransportDescriptor>(d)) {
        udp->receiveBufferSize = std::max(udp->receiveBufferSize, kUdpBuffer);
      }
    }
  }

  bool wait_for_ready_topics() {
    const auto wanted = split_list(p_.ready_topics);
    const std::int64_t end =
        fw::monotonic_ns() + static_cast<std::int64_t>(p_.ready_timeout_s * 1e9);
    for (const auto& topic : wanted) {
      const TopicReader* r = nullptr;
      for (const auto& x : readers_) {
        if (x->name == topic && !x->telemetry) r = x.get();
      }
      if (!r) {
        std::fprintf(stderr, "[%s] ready_topics: '%s' is not recorded\n", name().c_str(),
                     topic.c_str());
        return false;
      }
      while (r->matched.load() < 1) {
        if (fw::monotonic_ns() > end || context().shutdown_requested()) {
          std::fprintf(stderr, "[%s] no writer of %s matched within %.1f s\n", name().c_str(),
                       topic.c_str(), p_.ready_timeout_s);
          return false;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
    }
    return true;
  }

  void write_loop() {
    while (true) {
      std::size_t first = 0, n = 0;
      {
        std::unique_lock<std::mutex> l(queue_mutex_);
        writer_waiting_ = true;
        queue_cv_.wait_for(l, kWriterNap, [&] { return count_ >= wake_batch() || stop_writer_; });
        writer_waiting_ = false;
        if (count_ == 0 && stop_writer_) return;
        first = head_;
        n = count_;
      }
      // Producers only fill slots past head_ + count_, so these are ours until released.
      for (std::size_t k = 0; k < n; ++k) {
        try {
          const std::size_t i = (first + k) % ring_.size();
          const Slot& m = ring_[i];
          writer_->write(m.channel_id, m.log_time_ns, m.publish_time_ns,
                         {arena_.get() + i * slot_bytes_, m.size});
        } catch (const std::exception& e) {
          if (!write_failed_.exchange(true)) {
            std::fprintf(stderr, "[%s] write failed: %s\n", name().c_str(), e.what());
            context().request_shutdown(1);
          }
        }
      }
      {
        std::lock_guard<std::mutex> l(queue_mutex_);
        head_ = (head_ + n) % ring_.size();
        count_ -= n;
      }
      if (p_.duration_s > 0 && !duration_reached_.load() &&
          fw::monotonic_ns() - start_ns_ > static_cast<std::int64_t>(p_.duration_s * 1e9)) {
        duration_reached_.store(true);
        context().request_shutdown(0);
      }
    }
  }

  // A stop usually comes with the run's end (a lockstep deployment brings everything down when
  // the simulator exits): the last step's samples may still be in the transport or the reader
  // history, and deleting the readers would lose them.
  void wait_until_quiet() {
    // duration_s reached: the recording ends there, not when the traffic stops.
    if (p_.drain_s <= 0 || !participant_ || duration_reached_.load()) return;
    auto received = [&] {
      std::uint64_t n = 0;
      for (const auto& r : readers_) n += r->received.load();
      return n;
    };
    const std::int64_t end = fw::monotonic_ns() + static_cast<std::int64_t>(p_.drain_s * 1e9);
    std::uint64_t last = received();
    std::int64_t last_change = fw::monotonic_ns();
    while (fw::monotonic_ns() < end) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      const std::uint64_t n = received();
      const std::int64_t now = fw::monotonic_ns();
      if (n != last) {
        last = n;
        last_change = now;
      } else if (now - last_change >= 50'000'000) {
        return;
      }
    }
  }

  void stop_all() {
    if (stopped_) return;
    stopped_ = true;
    wait_until_quiet();
    // Stop the producers first, then drain what they queued.
    if (participant_) {
      for (auto& r : readers_) {
        if (r->reader) subscriber_->delete_datareader(r->reader);
        r->reader = nullptr;
      }
    }
    {
      std::lock_guard<std::mutex> l(queue_mutex_);
      stop_writer_ = true;
    }
    queue_cv_.notify_one();
    if (writer_thread_.joinable()) writer_thread_.join();
    finish();
    if (participant_) {
      for (auto& r : readers_) {
        if (r->topic) participant_->delete_topic(r->topic);
      }
      participant_->delete_subscriber(subscriber_);
      fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
      participant_ = nullptr;
    }
  }

  void finish() {
    if (!writer_) return;
    std::uint64_t received = 0, dds_lost = 0;
    std::ostringstream per_topic;
    mcap::StringMap summary;
    for (const auto& r : readers_) {
      received += r->received.load();
      dds_lost += r->dds_lost.load();
      const auto c =
          writer_->counters().count(r->channel) ? writer_->counters().at(r->channel).messages : 0;
      summary["topic." + r->dds_name] =
          "received=" + std::to_string(r->received.load()) + " written=" + std::to_string(c) +
          " dds_lost=" + std::to_string(r->dds_lost.load()) +
          " seq_gaps=" + std::to_string(sequences_.gaps_of(r->channel));
    }
    // DDS's sample-lost count and the header sequence gaps see the same losses two ways (a
    // gap may also be a sample the writer dropped before sending): take the larger.
    const std::uint64_t lost = std::max(dds_lost, sequences_.gaps()) + queue_drops_;
    summary["received"] = std::to_string(received);
    summary["written"] = std::to_string(writer_->messages_written());
    summary["dds_lost"] = std::to_string(dds_lost);
    summary["seq_gaps"] = std::to_string(sequences_.gaps());
    summary["writer_restarts"] = std::to_string(sequences_.restarts());
    summary["queue_drops"] = std::to_string(queue_drops_);
    summary["queue_max_depth"] = std::to_string(max_depth_);
    summary["bad_headers"] = std::to_string(bad_headers_);
    summary["lost_total"] = std::to_string(lost);
    std::string files;
    try {
      writer_->add_metadata("ascento.recorder_summary", summary);
      writer_->close();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "[%s] closing %s failed: %s\n", name().c_str(), p_.output.c_str(),
                   e.what());
      context().request_shutdown(1);
    }
    for (const auto& f : writer_->files())
      files += (files.empty() ? "\"" : ", \"") + f.string() + "\"";
    std::printf(
        "{\"recorder\": \"%s\", \"files\": [%s], \"topics\": %zu, \"received\": %llu, "
        "\"written\": %llu, \"dds_lost\": %llu, \"seq_gaps\": %llu, \"queue_drops\": %llu, "
        "\"queue_max_depth\": %zu, \"bad_headers\": %llu, \"lost_total\": %llu}\n",
        name().c_str(), files.c_str(), readers_.size(), static_cast<unsigned long long>(received),
        static_cast<unsigned long long>(writer_->messages_written()),
        static_cast<unsigned long long>(dds_lost),
        static_cast<unsigned long long>(sequences_.gaps()),
        static_cast<unsigned long long>(queue_drops_), max_depth_,
        static_cast<unsigned long long>(bad_headers_), static_cast<unsigned long long>(lost));
    std::fflush(stdout);
    writer_.reset();
  }

  Params p_;
  TopicSelection selection_;
  std::unique_ptr<mcap::Writer> writer_;
  std::vector<std::unique_ptr<TopicReader>> readers_;
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;

  std::mutex queue_mutex_;
  std::condition_variable queue_cv_;
  // A queued sample: its payload is slot_bytes_ at its index in arena_.
  struct Slot {
    std::uint16_t channel_id = 0;
    std::uint32_t size = 0;
    std::uint64_t log_time_ns = 0, publish_time_ns = 0;
  };
  static constexpr std::size_t kWakeBatch = 256;
  std::size_t wake_batch() const {
    return std::min(kWakeBatch, std::max<std::size_t>(1, ring_.size() / 2));
  }
  static constexpr auto kWriterNap = std::chrono::milliseconds(20);
  std::vector<Slot> ring_;
  std::unique_ptr<std::byte[]> arena_;
  std::size_t slot_bytes_ = 0;
  std::size_t head_ = 0, count_ = 0, max_depth_ = 0;
  bool stop_writer_ = false, writer_waiting_ = false;
  std::uint64_t queue_drops_ = 0;
  std::uint64_t bad_headers_ = 0;
  SequenceTracker sequences_;

  std::thread writer_thread_;
  std::atomic<bool> write_failed_{false};
  std::atomic<bool> duration_reached_{false};
  bool stopped_ = false;
  std::int64_t start_ns_ = 0;
};

void TopicReader::on_data_available(fdds::DataReader* r) {
  std::lock_guard<std::mutex> l(take_mutex);
  fdds::SampleInfo info;
  // Read, not taken: a taken sample leaves the instance empty, and Fast DDS 2.9 allocates each
  // time an instance fills again (framework/README, "Allocation and locks").
  while (r->read_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;
    owner->enqueue(*this, sample, info);
  }
}

}  // namespace

ASCENTO_REGISTER_NODE(RecorderNode, "recorder", "records manifest topics into an MCAP file");

}  // namespace ascento::record
