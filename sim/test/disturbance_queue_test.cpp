// The disturbance queue alone: what it refuses, when each entry is active, how command and
// sensor faults combine, and when slots are freed.
#include "../src/disturbance_queue.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace ascento::sim::detail {
namespace {

using Kind = data::DisturbanceKind;
using data::Sensor;

data::Disturbance make(Kind kind, std::int64_t start_ns, std::int64_t duration_ns,
                       double magnitude = 0, Sensor sensor = Sensor::kImu) {
  return {.kind = kind,
          .sensor = sensor,
          .start_ns = start_ns,
          .duration_ns = duration_ns,
          .magnitude = magnitude};
}

TEST(DisturbanceQueue, RefusesMalformedEntries) {
  DisturbanceQueue q;
  EXPECT_FALSE(q.add(make(static_cast<Kind>(8), 0, 0)));  // unknown kind
  EXPECT_FALSE(q.add(make(Kind::kSensorNoise, 0, 0, 0.1, static_cast<Sensor>(4))));
  EXPECT_FALSE(q.add(make(Kind::kForce, 0, 0)));         // a force needs a duration
  EXPECT_FALSE(q.add(make(Kind::kPayload, 0, 0, 0.0)));  // a payload needs a mass
  EXPECT_FALSE(q.add(make(Kind::kImpulse, 0, -1)));      // negative duration
  data::Disturbance nan = make(Kind::kImpulse, 0, 0);
  nan.point_body_m[2] = std::nan("");
  EXPECT_FALSE(q.add(nan));
  EXPECT_FALSE(q.add(make(Kind::kSensorBias, 0, 0, INFINITY)));
  // A command fault names no sensor: its sensor field is not checked.
  EXPECT_TRUE(q.add(make(Kind::kCommandDrop, 0, 10, 0, static_cast<Sensor>(9))));
  for (const auto& slot : q.slots()) EXPECT_EQ(slot.used, &slot == &q.slots()[0]);
}

TEST(DisturbanceQueue, HoldsAtMostItsCapacity) {
  DisturbanceQueue q;
  for (int i = 0; i < DisturbanceQueue::kCapacity; ++i) {
    EXPECT_TRUE(q.add(make(Kind::kImpulse, 1000, 0)));
  }
  EXPECT_FALSE(q.add(make(Kind::kImpulse, 1000, 0)));
  q.slots()[5].applied = true;  // given: its slot frees
  q.expire(1000);
  EXPECT_TRUE(q.add(make(Kind::kImpulse, 1000, 0)));
  EXPECT_FALSE(q.add(make(Kind::kImpulse, 1000, 0)));
}

TEST(DisturbanceQueue, ActiveFromStartForItsDuration) {
  const data::Disturbance timed = make(Kind::kForce, 100, 50);
  EXPECT_FALSE(DisturbanceQueue::active(timed, 99));
  EXPECT_TRUE(DisturbanceQueue::active(timed, 100));
  EXPECT_TRUE(DisturbanceQueue::active(timed, 149));
  EXPECT_FALSE(DisturbanceQueue::active(timed, 150));
  const data::Disturbance permanent = make(Kind::kSensorNoise, 100, 0, 0.1);
  EXPECT_FALSE(DisturbanceQueue::active(permanent, 99));
  EXPECT_TRUE(DisturbanceQueue::active(permanent, 1'000'000'000'000));
}

TEST(DisturbanceQueue, CommandFaultsTakeTheLargestDelayClamped) {
  DisturbanceQueue q;
  EXPECT_FALSE(q.command_faults(0).drop);
  EXPECT_EQ(q.command_faults(0).delay_steps, 0);
  ASSERT_TRUE(q.add(make(Kind::kCommandDelay, 0, 100, 3.7)));
  ASSERT_TRUE(q.add(make(Kind::kCommandDelay, 50, 100, 5.0)));
  ASSERT_TRUE(q.add(make(Kind::kCommandDelay, 1000, 100, 1e6)));
  ASSERT_TRUE(q.add(make(Kind::kCommandDrop, 20, 10)));
  EXPECT_EQ(q.command_faults(10).delay_steps, 3);  // truncated
  EXPECT_FALSE(q.command_faults(10).drop);
  EXPECT_TRUE(q.command_faults(25).drop);
  EXPECT_EQ(q.command_faults(60).delay_steps, 5);
  EXPECT_EQ(q.command_faults(1000).delay_steps, DisturbanceQueue::kCommandHistory - 1);
  EXPECT_EQ(q.command_faults(2000).delay_steps, 0);
}

TEST(DisturbanceQueue, SensorFaultsPerSensor) {
  DisturbanceQueue q;
  data::Disturbance bias = make(Kind::kSensorBias, 0, 0, 0.5, Sensor::kImu);
  bias.vector = {0.1, 0.2, 0.3};
  ASSERT_TRUE(q.add(bias));
  ASSERT_TRUE(q.add(bias));  // biases add up
  ASSERT_TRUE(q.add(make(Kind::kSensorNoise, 0, 0, 0.02, Sensor::kHip)));
  ASSERT_TRUE(q.add(make(Kind::kSensorNoise, 0, 0, 0.05, Sensor::kHip)));  // the larger wins
  ASSERT_TRUE(q.add(make(Kind::kSensorNoise, 0, 0, 0.01, Sensor::kHip)));
  ASSERT_TRUE(q.add(make(Kind::kSensorDropout, 10, 5, 0, Sensor::kImu)));
  ASSERT_TRUE(q.add(make(Kind::kSensorDropout, 0, 0, 0, Sensor::kTof)));
  ASSERT_TRUE(q.add(make(Kind::kForce, 0, 100)));  // not a sensor fault

  const auto f = q.sensor_faults(5);
  EXPECT_EQ(f.bias_vector[0], Eigen::Vector3d(0.2, 0.4, 0.6));
  EXPECT_EQ(f.bias_magnitude[0], 1.0);
  EXPECT_EQ(f.bias_vector[2], Eigen::Vector3d::Zero());
  EXPECT_EQ(f.extra_noise[2], 0.05);
  EXPECT_EQ(f.extra_noise[0], 0.0);
  EXPECT_FALSE(f.imu_dropped);
  const auto bit = [](Kind k) { return 1u << data::to_underlying(k); };
  EXPECT_EQ(f.active_kinds,
            bit(Kind::kSensorBias) | bit(Kind::kSensorNoise) | bit(Kind::kSensorDropout));
  EXPECT_TRUE(q.sensor_faults(12).imu_dropped);
  EXPECT_FALSE(q.sensor_faults(15).imu_dropped);

  EXPECT_TRUE(q.sensor_available(Sensor::kImu, 9));
  EXPECT_FALSE(q.sensor_available(Sensor::kImu, 10));
  EXPECT_TRUE(q.sensor_available(Sensor::kImu, 15));
  EXPECT_FALSE(q.sensor_available(Sensor::kTof, 1'000'000));
  EXPECT_TRUE(q.sensor_available(Sensor::kWheel, 12));
}

TEST(DisturbanceQueue, ExpiryFreesFinishedSlotsOnly) {
  DisturbanceQueue q;
  ASSERT_TRUE(q.add(make(Kind::kImpulse, 0, 0)));           // 0: freed once applied
  ASSERT_TRUE(q.add(make(Kind::kForce, 0, 100)));           // 1: freed at its end
  ASSERT_TRUE(q.add(make(Kind::kPayload, 0, 0, 1.0)));      // 2: permanent, freed once placed
  ASSERT_TRUE(q.add(make(Kind::kSensorNoise, 0, 0, 0.1)));  // 3: permanent fault: kept
  ASSERT_TRUE(q.add(make(Kind::kPayload, 0, 100, 1.0)));    // 4: timed payload: the core frees it
  const auto used = [&](int i) { return q.slots()[i].used; };
  q.expire(50);
  EXPECT_TRUE(used(0) && used(1) && used(2) && used(3) && used(4));
  q.slots()[0].applied = true;
  q.slots()[2].applied = true;
  q.slots()[4].applied = true;
  q.expire(99);
  EXPECT_FALSE(used(0));
  EXPECT_TRUE(used(1));
  EXPECT_FALSE(used(2));
  EXPECT_TRUE(used(3));
  EXPECT_TRUE(used(4));
  q.expire(100);
  EXPECT_FALSE(used(1));
  EXPECT_TRUE(used(3));
}

}  // namespace

// Stuck and zero last their duration (0: for good); a spike is the one sample at or after its
// start, and is freed once behind.
TEST(DisturbanceQueue, StuckZeroAndSpikeSensorFaults) {
  DisturbanceQueue q;
  ASSERT_TRUE(q.add(make(Kind::kSensorStuck, 10, 0, 0, Sensor::kImu)));
  ASSERT_TRUE(q.add(make(Kind::kSensorZero, 10, 5, 0, Sensor::kTof)));
  ASSERT_TRUE(q.add(make(Kind::kSensorSpike, 1'500'000, 0, 2.0, Sensor::kImu)));
  EXPECT_FALSE(q.sensor_faults(9).stuck[0]);
  EXPECT_TRUE(q.sensor_faults(10).stuck[0]);
  EXPECT_TRUE(q.sensor_faults(1'000'000'000).stuck[0]);
  EXPECT_TRUE(q.sensor_faults(12).zero[3]);
  EXPECT_FALSE(q.sensor_faults(15).zero[3]);
  // The start falls between the samples at 1 and 2 ms: the 2 ms one gets it, no other.
  EXPECT_EQ(q.sensor_faults(1'000'000, 1'000'000).spike[0], 0.0);
  EXPECT_EQ(q.sensor_faults(2'000'000, 1'000'000).spike[0], 2.0);
  EXPECT_EQ(q.sensor_faults(3'000'000, 1'000'000).spike[0], 0.0);
  const auto bit = [](Kind k) { return 1u << data::to_underlying(k); };
  EXPECT_EQ(q.sensor_faults(2'000'000, 1'000'000).active_kinds,
            bit(Kind::kSensorStuck) | bit(Kind::kSensorSpike));
  // A sensor the IDL does not name is refused.
  EXPECT_FALSE(q.add(make(Kind::kSensorSpike, 0, 0, 1.0, static_cast<Sensor>(9))));
  q.expire(3'000'000);
  EXPECT_EQ(q.sensor_faults(2'000'000, 1'000'000).spike[0], 2.0);  // kept a while
  q.expire(2'000'000'000);
  EXPECT_EQ(q.sensor_faults(2'000'000, 1'000'000).spike[0], 0.0);  // freed
  EXPECT_TRUE(q.sensor_faults(2'000'000'000).stuck[0]);            // permanent
}

}  // namespace ascento::sim::detail
