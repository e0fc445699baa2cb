// The player node: a recording back onto DDS, payloads as recorded, at the recorded pace (scaled
// by `rate`) or as fast as possible, and the `clock` topic from recorded time so components run
// with --sim-time follow it.
//
// Raw writers live on a participant of their own, for the reason the recorder's readers do (one
// type support per type name per participant; the framework's is the generated one).
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>

#include <cstdio>

#include "ascento/framework/registry.hpp"
#include "ascento/mcap/reader.hpp"
#include "ascento/msg/system.h"
#include "ascento/record/playback.hpp"
#include "ascento/record/raw_dds.hpp"
#include "ascento/record/selection.hpp"

namespace ascento::record {
namespace {

namespace fdds = eprosima::fastdds::dds;

class PlayerNode final : public fw::Node {
 public:
  struct Params {
    std::string input;    // MCAP file (required)
    double rate = 1.0;    // recorded seconds per wall second; 0 = as fast as possible
    bool loop = false;    // start again at the end (until a signal)
    std::string include;  // comma-separated names or globs; empty = all
    std::string exclude;
    double start_offset_s = 0;   // skip this much of the recording's start [s]
    bool publish_clock = true;   // `clock` from recorded time (CLOCK_MODE_REPLAY)
    int wait_for_readers = 0;    // before playing, wait until every writer has this many readers
    double wait_timeout_s = 10;  // ... at most this long [s]
  };

  static Params load_params(const params::Tree& tree, const std::string& name) {
    const auto n = tree.optional_section(name);
    Params p;
    p.input =
        n.require<std::string>("input", [](const std::string& s) -> std::optional<std::string> {
          if (s.empty()) return "must name an MCAP file";
          return std::nullopt;
        });
    p.rate = n.get<double>("rate", p.rate, params::in_range(0, 1e6));
    p.loop = n.get<bool>("loop", p.loop);
    p.include = n.get<std::string>("include", p.include);
    p.exclude = n.get<std::string>("exclude", p.exclude);
    p.start_offset_s = n.get<double>("start_offset_s", p.start_offset_s, params::in_range(0, 1e7));
    p.publish_clock = n.get<bool>("publish_clock", p.publish_clock);
    p.wait_for_readers =
        n.get<int>("wait_for_readers", p.wait_for_readers, params::int_in_range(0, 1000));
    p.wait_timeout_s = n.get<double>("wait_timeout_s", p.wait_timeout_s, params::in_range(0, 3600));
    n.reject_unknown_keys();
    return p;
  }

  PlayerNode(fw::Context& ctx, std::string name, const Params& p)
      : Node(ctx, std::move(name)), p_(p), reader_(mcap::Reader::open(p_.input)) {
    if (p_.publish_clock) clock_ = &create_publisher(topics::kClock);
    TopicSelection sel;
    sel.include = split_list(p_.include);
    sel.exclude = split_list(p_.exclude);
    sel.telemetry = true;  // a recording holds tm/ copies only if they were asked for
    for (const auto& [id, ch] : reader_.channels()) {
      const fw::TopicInfo* t = ctx.manifest().find_dds(ch.topic);
      if (!t) {
        std::fprintf(stderr, "[%s] skipping channel %u '%s': not a manifest topic\n",
                     this->name().c_str(), id, ch.topic.c_str());
        continue;
      }
      const bool tm = ch.topic == t->telemetry_dds_name;
      if (!sel.selects(t->name, ch.topic, tm)) continue;
      if (p_.publish_clock && ch.topic == t->dds_name && t->name == topics::kClock.name) {
        continue;  // the player publishes its own
      }
      Out o;
      o.topic_name = t->name;
      o.dds_name = ch.topic;
      o.dds_type = t->dds_type;
      o.family = tm ? "telemetry" : t->qos;
      outs_.emplace(id, std::move(o));
      filter_.topics.push_back(ch.topic);
    }
    if (outs_.empty()) {
      throw std::invalid_argument("player: " + p_.input + " has no selected manifest topic");
    }
    std::vector<std::string> played;
    for (const auto& [id, o] : outs_) {
      played.push_back(o.family == "telemetry" ? o.dds_name : o.topic_name);
    }
    declare_raw_topics(played, {});
  }

  ~PlayerNode() override { stop(); }

 protected:
  void on_activate() override {
    auto& ctx = context();
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    participant_ = factory->create_participant_with_profile(ctx.participant()->get_domain_id(),
                                                            ctx.options().participant_profile);
    if (!participant_) throw std::runtime_error("player: could not create its participant");
    publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    const auto& catalog = TypeCatalog::embedded();
    for (auto& [id, o] : outs_) {
      const fw::TopicInfo* t = ctx.manifest().find(o.topic_name);
      fdds::TypeSupport type(new RawType(o.dds_type, catalog.at(t->type).max_payload));
      if (!participant_->find_type(o.dds_type)) type.register_type(participant_);
      o.topic = participant_->create_topic(o.dds_name, o.dds_type, fdds::TOPIC_QOS_DEFAULT);
      if (!o.topic) throw std::runtime_error("player: could not create topic " + o.dds_name);
      const std::string profile = ctx.writer_profile(o.family);
      o.writer = publisher_->create_datawriter_with_profile(o.topic, profile);
      if (!o.writer) throw std::runtime_error("player: could not create a writer on " + o.dds_name);
    }
    player_ = &start_worker("play", [this](fw::Worker& w) { play(w); });
  }

  void on_shutdown() override { stop(); }

 private:
  struct Out {
    std::string topic_name, dds_name, dds_type, family;
    fdds::Topic* topic = nullptr;
    fdds::DataWriter* writer = nullptr;
    std::uint64_t published = 0;
  };

  bool wait_readers(fw::Worker& w) {
    if (p_.wait_for_readers <= 0) return true;
    const std::int64_t end =
        fw::monotonic_ns() + static_cast<std::int64_t>(p_.wait_timeout_s * 1e9);
    while (!w.stop_requested()) {
      bool all = true;
      for (auto& [id, o] : outs_) {
        fdds::PublicationMatchedStatus st;
        o.writer->get_publication_matched_status(st);
        all = all && st.current_count >= p_.wait_for_readers;
      }
      if (all) {
        // The writer sees the match first; give the reader's side a moment to complete.
        w.wait_for(std::chrono::milliseconds(200));
        return true;
      }
      if (fw::monotonic_ns() > end) {
        std::fprintf(stderr, "[%s] not every topic has %d reader(s) after %.1f s\n", name().c_str(),
                     p_.wait_for_readers, p_.wait_timeout_s);
        return false;
      }
      w.wait_for(std::chrono::milliseconds(5));
    }
    return false;
  }

  void play(fw::Worker& w) {
    if (!wait_readers(w)) {
      context().request_shutdown(1);
      return;
    }
    const mcap::Info info = reader_.info();
    mcap::ReadFilter f = filter_;
    f.start_ns = info.start_ns + static_cast<std::uint64_t>(p_.start_offset_s * 1e9);
    RawSample raw;
    std::uint64_t step = 0;
    std::uint64_t total = 0;
    do {
      auto it = reader_.messages(f);
      std::int64_t wall0 = 0;
      std::uint64_t log0 = 0;
      std::uint64_t last_clock = 0;
      bool first = true;
      while (const mcap::MessageView* m = it.next()) {
        if (w.stop_requested()) break;
        auto out = outs_.find(m->channel->id);
        if (out == outs_.end()) continue;
        if (first) {
          wall0 = fw::monotonic_ns();
          log0 = m->log_time_ns;
          first = false;
        }
        if (const auto due = playback_due_ns(wall0, log0, m->log_time_ns, p_.rate)) {
          const std::int64_t wait = *due - fw::monotonic_ns();
          if (wait > 0) w.wait_for(std::chrono::nanoseconds(wait));
        }
        if (clock_ && (m->log_time_ns != last_clock || step == 0)) {
          data::Clock c;
          c.header.stamp_ns = static_cast<std::int64_t>(m->log_time_ns);
          c.step = step++;
          c.mode = data::ClockMode::kReplay;
          c.real_time_factor = p_.rate;
          clock_->publish(c);
          last_clock = m->log_time_ns;
        }
        raw.bytes.assign(m->data.begin(), m->data.end());
        if (out->second.writer->write(&raw)) {
          ++out->second.published;
          ++total;
        } else {
          ++failed_;
        }
      }
    } while (p_.loop && !w.stop_requested());
    for (const auto& p : reader_.problems()) {
      std::fprintf(stderr, "[%s] %s: %s\n", name().c_str(), p_.input.c_str(), to_string(p).c_str());
    }
    std::printf(
        "{\"player\": \"%s\", \"file\": \"%s\", \"published\": %llu, \"failed\": %llu, "
        "\"problems\": %zu}\n",
        name().c_str(), p_.input.c_str(), static_cast<unsigned long long>(total),
        static_cast<unsigned long long>(failed_), reader_.problems().size());
    std::fflush(stdout);
    if (!w.stop_requested())
      context().request_shutdown(reader_.problems().empty() && failed_ == 0 ? 0 : 1);
  }

  // The playing worker first (it writes with the writers deleted below).
  void stop() {
    if (player_) player_->stop();
    if (participant_) {
      for (auto& [id, o] : outs_) {
        if (o.writer) publisher_->delete_datawriter(o.writer);
        if (o.topic) participant_->delete_topic(o.topic);
        o.writer = nullptr;
        o.topic = nullptr;
      }
      participant_->delete_publisher(publisher_);
      fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
      participant_ = nullptr;
    }
  }

  Params p_;
  mcap::Reader reader_;
  mcap::ReadFilter filter_;
  fw::Publisher<data::Clock>* clock_ = nullptr;
  std::map<std::uint16_t, Out> outs_;
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fw::Worker* player_ = nullptr;
  std::uint64_t failed_ = 0;
};

}  // namespace

ASCENTO_REGISTER_NODE(PlayerNode, "player", "plays an MCAP recording back onto DDS");

}  // namespace ascento::record
