// A plain Fast DDS ping-pong with no framework in between: the baseline for the framework's hop
// latency. Same message types (Imu out, StateEstimate back), same QoS as the `control` profile
// (the same XML profiles, created by name with the plain DDS API), listener delivery.
//
//   bench_raw_pingpong pong DOMAIN XML PARTICIPANT_PROFILE WRITER_PROFILE READER_PROFILE
//   bench_raw_pingpong ping DOMAIN XML PARTICIPANT_PROFILE WRITER_PROFILE READER_PROFILE COUNT
//   WARMUP
//     -> one JSON object on stdout
#include <signal.h>
#include <time.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "ascento/msg/estimatePubSubTypes.h"
#include "ascento/msg/sensorsPubSubTypes.h"
#include "ascento/topics.hpp"

namespace fdds = eprosima::fastdds::dds;
using ascento::msg::Imu;
using ascento::msg::StateEstimate;

namespace {
std::int64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec * 1'000'000'000LL + ts.tv_nsec;
}

struct Entities {
  fdds::DomainParticipant* p = nullptr;
  fdds::Publisher* pub = nullptr;
  fdds::Subscriber* sub = nullptr;
  fdds::DataWriter* w = nullptr;
  fdds::DataReader* r = nullptr;
};

struct Profiles {
  std::string participant, writer, reader;
};

template <class OutT, class InT>
Entities make(int domain, const char* out_topic, const char* in_topic, const Profiles& prof,
              fdds::DataReaderListener* listener) {
  Entities e;
  e.p = fdds::DomainParticipantFactory::get_instance()->create_participant_with_profile(
      domain, prof.participant);
  fdds::TypeSupport out_t(new OutT());
  fdds::TypeSupport in_t(new InT());
  out_t.register_type(e.p);
  in_t.register_type(e.p);
  auto* to = e.p->create_topic(out_topic, out_t.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  auto* ti = e.p->create_topic(in_topic, in_t.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  e.pub = e.p->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  e.sub = e.p->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  e.w = e.pub->create_datawriter_with_profile(to, prof.writer);
  e.r = e.sub->create_datareader_with_profile(ti, prof.reader, listener);
  if (!e.p || !e.w || !e.r) {
    std::fprintf(stderr, "could not create the entities (profiles %s %s %s)\n",
                 prof.participant.c_str(), prof.writer.c_str(), prof.reader.c_str());
    std::exit(1);
  }
  return e;
}

void destroy(Entities& e) {
  e.p->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(e.p);
}

struct PongListener : fdds::DataReaderListener {
  fdds::DataWriter* w = nullptr;
  Imu in;
  StateEstimate out;
  void on_data_available(fdds::DataReader* r) override {
    fdds::SampleInfo info;
    while (r->take_next_sample(&in, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      out.header().stamp_ns(in.header().stamp_ns());
      out.theta_rad(in.angular_velocity_rad_s()[0]);
      w->write(&out);
    }
  }
};

struct PingListener : fdds::DataReaderListener {
  fdds::DataWriter* w = nullptr;
  StateEstimate in;
  Imu out;
  int total = 0, warmup = 0;
  std::atomic<int> answered{0};
  std::vector<std::int64_t> rtt;
  void send(int i) {
    out.header().stamp_ns(now_ns());
    out.sample_counter(static_cast<std::uint32_t>(i));
    out.angular_velocity_rad_s()[0] = i;
    w->write(&out);
  }
  void on_data_available(fdds::DataReader* r) override {
    fdds::SampleInfo info;
    while (r->take_next_sample(&in, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const auto t = now_ns();
      const int n = answered.fetch_add(1) + 1;
      if (n > warmup) rtt.push_back(t - in.header().stamp_ns());
      if (n < total) send(n);
    }
  }
};
}  // namespace

int main(int argc, char** argv) {
  if (argc < 7 || (std::string(argv[1]) == "ping" && argc < 9)) {
    std::fprintf(stderr,
                 "usage: %s pong|ping DOMAIN XML PARTICIPANT WRITER READER [COUNT WARMUP]\n",
                 argv[0]);
    return 64;
  }
  const std::string mode = argv[1];
  const int domain = std::atoi(argv[2]);
  if (fdds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(argv[3]) !=
      ReturnCode_t::RETCODE_OK) {
    std::fprintf(stderr, "cannot load %s\n", argv[3]);
    return 1;
  }
  const Profiles prof{argv[4], argv[5], argv[6]};
  if (mode == "pong") {
    sigset_t s;
    sigemptyset(&s);
    sigaddset(&s, SIGINT);
    sigaddset(&s, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &s, nullptr);
    PongListener l;
    auto e = make<ascento::msg::StateEstimatePubSubType, ascento::msg::ImuPubSubType>(
        domain, ascento::topics::kStateEstimate.dds_name.data(),
        ascento::topics::kImu.dds_name.data(), prof, &l);
    l.w = e.w;
    int sig = 0;
    sigwait(&s, &sig);
    e.r->set_listener(nullptr);
    destroy(e);
    return 0;
  }
  PingListener l;
  l.total = std::atoi(argv[7]) + std::atoi(argv[8]);
  l.warmup = std::atoi(argv[8]);
  l.rtt.reserve(static_cast<std::size_t>(l.total));
  auto e = make<ascento::msg::ImuPubSubType, ascento::msg::StateEstimatePubSubType>(
      domain, ascento::topics::kImu.dds_name.data(),
      ascento::topics::kStateEstimate.dds_name.data(), prof, &l);
  l.w = e.w;
  const auto start = now_ns();
  fdds::PublicationMatchedStatus st;
  do {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    e.w->get_publication_matched_status(st);
  } while (st.current_count < 1 && now_ns() - start < 20'000'000'000LL);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  l.send(0);
  const auto t0 = now_ns();
  while (l.answered.load() < l.total && now_ns() - t0 < 60'000'000'000LL) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  e.r->set_listener(nullptr);
  std::vector<std::int64_t> v = l.rtt;
  std::sort(v.begin(), v.end());
  auto pct = [&](double q) {
    return v.empty() ? 0.0
                     : v[std::min(v.size() - 1, static_cast<std::size_t>(q * v.size()))] / 1e3;
  };
  std::printf(
      "{\"round_trips\": %zu, \"rtt_p50_us\": %.2f, \"rtt_p90_us\": %.2f, \"rtt_p99_us\": %.2f, "
      "\"rtt_max_us\": %.2f}\n",
      v.size(), pct(0.5), pct(0.9), pct(0.99), v.empty() ? 0.0 : v.back() / 1e3);
  destroy(e);
  return l.answered.load() >= l.total ? 0 : 1;
}
