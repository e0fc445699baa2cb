// Replay: a sensor stream is recorded as the recorder records one (MCAP, a channel per topic
// under its DDS name with the IDL type's schema, each sample in CDR, in arrival order across
// topics), read back and fed through the synchronizer and the estimator twice. The first run's
// estimates are recorded the same way. Both runs, and the recorded estimates, must agree bit for
// bit: the estimator is deterministic for a given input stream.
#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <random>
#include <variant>
#include <vector>

#include "ascento/estimator/estimator.hpp"
#include "ascento/estimator/synchronizer.hpp"
#include "ascento/mcap/reader.hpp"
#include "ascento/mcap/writer.hpp"
#include "ascento/msg/convert.hpp"
#include "ascento/record/raw_dds.hpp"
#include "ascento/record/replay.hpp"
#include "ascento/topics.hpp"
#include "synthetic.hpp"

namespace ascento::estimator {
namespace {

// One sample as it arrived.
using Arrival = std::variant<data::Imu, data::WheelState, data::HipState>;
using Payload = std::vector<std::byte>;

// The sample as DDS puts it on the wire: the generated type support's CDR, encapsulation first.
template <class Data>
Payload to_cdr(const Data& sample) {
  typename msg::WireOf<Data>::type wire;
  msg::to_wire(sample, wire);
  typename msg::PubSubTypeOf<decltype(wire)>::type support;
  eprosima::fastrtps::rtps::SerializedPayload_t cdr(support.m_typeSize);
  if (!support.serialize(&wire, &cdr)) throw std::runtime_error("cannot serialise");
  return {reinterpret_cast<const std::byte*>(cdr.data),
          reinterpret_cast<const std::byte*>(cdr.data) + cdr.length};
}

template <class Data>
Data from_cdr(std::span<const std::byte> payload, const std::string& what) {
  typename msg::WireOf<Data>::type wire;
  record::deserialize_payload(payload, wire, what);
  Data sample;
  msg::from_wire(wire, sample);
  return sample;
}

// Writes samples the way the recorder does: a channel per topic on first use.
class Recording {
 public:
  explicit Recording(const std::filesystem::path& path) : writer_(path) {}

  template <class Data>
  void write(const data::Topic<Data>& topic, const Data& sample, std::uint64_t log_time_ns) {
    const std::string name(topic.dds_name);
    auto channel = channels_.find(name);
    if (channel == channels_.end()) {
      const auto& type = record::TypeCatalog::embedded().at(std::string(topic.idl_type()));
      const auto schema = writer_.add_schema(type.idl_name, "omgidl", type.flattened);
      channel = channels_.emplace(name, writer_.add_channel(schema, name, "cdr")).first;
    }
    writer_.write(channel->second, log_time_ns, log_time_ns, to_cdr(sample));
  }
  void close() { writer_.close(); }

 private:
  mcap::Writer writer_;
  std::map<std::string, std::uint16_t> channels_;
};

// The sensor samples of a recording in arrival order (log time: the arrival index).
std::vector<Arrival> read_sensors(const std::filesystem::path& path) {
  const auto reader = mcap::Reader::open(path);
  std::vector<Arrival> arrivals;
  auto it = reader.messages();
  while (const mcap::MessageView* m = it.next()) {
    const std::string& topic = m->channel->topic;
    if (topic == topics::kImu.dds_name) {
      arrivals.emplace_back(from_cdr<data::Imu>(m->data, topic));
    } else if (topic == topics::kWheelState.dds_name) {
      arrivals.emplace_back(from_cdr<data::WheelState>(m->data, topic));
    } else if (topic == topics::kHipState.dds_name) {
      arrivals.emplace_back(from_cdr<data::HipState>(m->data, topic));
    } else {
      throw std::runtime_error("unexpected topic " + topic);
    }
  }
  return arrivals;
}

Ready push(Synchronizer& sync, const data::Imu& m) { return sync.push_imu(m); }
Ready push(Synchronizer& sync, const data::WheelState& m) { return sync.push_wheel(m); }
Ready push(Synchronizer& sync, const data::HipState& m) { return sync.push_hip(m); }

struct Replayed {
  std::vector<Payload> estimates;  // each published estimate's CDR, in order
  double last_x_m = 0;
};

// Feeds the arrivals through the synchronizer and the estimator as the node does; records the
// estimates to `out` if given.
Replayed replay(const testing::Config& c, const std::vector<Arrival>& arrivals, Recording* out) {
  Synchronizer sync(c.estimator.sync);
  Estimator est(c.robot, c.estimator);
  Replayed run;
  for (const auto& a : arrivals) {
    const Ready r = std::visit([&](const auto& sample) { return push(sync, sample); }, a);
    for (int i = 0; i < r.count; ++i) {
      const Estimate& x = est.update(r.items[static_cast<std::size_t>(i)]);
      if (!x.valid) continue;
      const data::StateEstimate& message = x;
      run.estimates.push_back(to_cdr(message));
      run.last_x_m = x.x_m;
      if (out != nullptr) {
        out->write(topics::kStateEstimate, message, static_cast<std::uint64_t>(x.header.stamp_ns));
      }
    }
  }
  return run;
}

TEST(Replay, RecordedStreamGivesBitIdenticalEstimates) {
  const auto c = testing::load_config();
  testing::Scenario sc;
  sc.duration_s = 4;
  sc.v_ref = [](double t) { return t > 1 ? 1.2 : 0.0; };
  sc.omega_ref = [](double t) { return t > 2 ? -0.5 : 0.0; };
  testing::SensorNoise noise;
  noise.gyro_bias_rad_s = {0.003, -0.002, 0.004};
  const auto steps = testing::simulate(c, sc, noise);

  const auto dir =
      std::filesystem::temp_directory_path() / ("estimator_replay_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto sensors = dir / "sensors.mcap";

  // Arrival order shuffled across topics per step; a few wheel and hip samples lost; one NaN.
  std::mt19937 rng(21);
  std::vector<Arrival> arrivals;
  int imu_samples = 0;
  {
    Recording rec(sensors);
    std::uint64_t arrival = 0;
    for (std::size_t k = 0; k < steps.size(); ++k) {
      std::array<int, 3> order{0, 1, 2};
      std::shuffle(order.begin(), order.end(), rng);
      for (int t : order) {
        if (t == 0) {
          data::Imu imu = steps[k].in.imu;
          if (k == 2500) imu.angular_velocity_rad_s[2] = std::nan("");
          rec.write(topics::kImu, imu, ++arrival);
          arrivals.emplace_back(imu);
          ++imu_samples;
        } else if (t == 1 && k % 397 != 5) {
          rec.write(topics::kWheelState, steps[k].in.wheel, ++arrival);
          arrivals.emplace_back(steps[k].in.wheel);
        } else if (t == 2 && k % 511 != 7) {
          rec.write(topics::kHipState, steps[k].in.hip, ++arrival);
          arrivals.emplace_back(steps[k].in.hip);
        }
      }
    }
    rec.close();
  }
  const auto read = read_sensors(sensors);
  ASSERT_EQ(read.size(), arrivals.size());

  // Record the first run's estimates, then read them back for the comparison.
  const auto estimates = dir / "estimates.mcap";
  Replayed first;
  {
    Recording rec(estimates);
    first = replay(c, read, &rec);
    rec.close();
  }
  std::vector<Payload> recorded;
  record::for_each<msg::StateEstimate>(mcap::Reader::open(estimates),
                                       std::string(topics::kStateEstimate.dds_name),
                                       [&](const msg::StateEstimate&, const mcap::MessageView& m) {
                                         recorded.emplace_back(m.data.begin(), m.data.end());
                                       });
  const Replayed second = replay(c, read_sensors(sensors), nullptr);

  EXPECT_EQ(first.estimates.size(), static_cast<std::size_t>(imu_samples))
      << "one estimate per IMU sample";
  EXPECT_TRUE(first.estimates == second.estimates) << "two runs differ";
  EXPECT_TRUE(recorded == second.estimates) << "the recorded estimates differ from a rerun";
  // The stream is not trivial: the robot drove and the estimate moved with it.
  EXPECT_GT(std::abs(first.last_x_m), 1.0);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ascento::estimator
