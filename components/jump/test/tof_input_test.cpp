// jump::TofInput: which ToF reading the jump core sees for a step.
#include "ascento/jump/tof_input.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace ascento::jump {
namespace {

constexpr std::int64_t kMs = 1'000'000;

data::Tof tof(std::int64_t stamp_ns, std::initializer_list<float> d, std::uint8_t mask) {
  data::Tof t;
  t.header.stamp_ns = stamp_ns;
  int i = 0;
  for (float x : d) t.distance_m[static_cast<std::size_t>(i++)] = x;
  t.num_sensors = static_cast<std::uint8_t>(i);
  t.valid_mask = mask;
  return t;
}

JumpInput seen(const TofInput& f, std::int64_t stamp_ns) {
  JumpInput in;
  f.apply(stamp_ns, in);
  return in;
}

TEST(TofInput, NearestOfTheValidSensors) {
  TofInput f(0.1, 8);
  f.take(tof(10 * kMs, {0.9F, 0.4F, 0.7F}, 0b101));  // 0.4 is masked out
  const JumpInput in = seen(f, 10 * kMs);
  EXPECT_TRUE(in.tof_valid);
  EXPECT_FLOAT_EQ(static_cast<float>(in.tof_distance_m), 0.7F);
}

TEST(TofInput, NonFiniteNegativeAndAbsentSensorsAreIgnored) {
  TofInput f(0.1, 8);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  data::Tof t = tof(0, {nan, -0.2F, inf, 1.5F}, 0xff);
  t.distance_m[4] = t.distance_m[6] = t.distance_m[7] = 3.0F;
  t.distance_m[5] = 0.1F;  // beyond num_sensors (4): not a sensor of this board
  f.take(t);
  EXPECT_FLOAT_EQ(static_cast<float>(seen(f, 0).tof_distance_m), 1.5F);
  t.num_sensors = 200;  // more than the message holds: the eight it has are read
  f.take(t);
  EXPECT_FLOAT_EQ(static_cast<float>(seen(f, 0).tof_distance_m), 0.1F);
}

TEST(TofInput, OnlyTheFirstSensorsAreRead) {
  TofInput f(0.1, 2);  // the forward pair; a mapping sensor's wall at 0.3 m is not a step
  f.take(tof(0, {0.9F, 0.8F, 0.3F}, 0b111));
  EXPECT_FLOAT_EQ(static_cast<float>(seen(f, 0).tof_distance_m), 0.8F);
  f.take(tof(0, {0.9F, 0.8F, 0.3F}, 0b100));
  EXPECT_FALSE(seen(f, 0).tof_valid);
}

TEST(TofInput, NoValidReadingIsInvalidWithZeroDistance) {
  TofInput f(0.1, 8);
  f.take(tof(0, {0.5F}, 0b1));
  f.take(tof(kMs, {0.5F, 0.6F}, 0));
  const JumpInput in = seen(f, kMs);
  EXPECT_FALSE(in.tof_valid);
  EXPECT_EQ(in.tof_distance_m, 0.0);
  EXPECT_FALSE(seen(TofInput(0.1, 8), 0).tof_valid);  // nothing received yet
}

TEST(TofInput, ValidWhileNoOlderThanTheMaximumAgeAndNotFromTheFuture) {
  TofInput f(0.1, 8);
  f.take(tof(1000 * kMs, {0.5F}, 0b1));
  EXPECT_TRUE(seen(f, 1000 * kMs).tof_valid);
  EXPECT_TRUE(seen(f, 1100 * kMs).tof_valid);       // exactly the maximum age
  EXPECT_FALSE(seen(f, 1100 * kMs + 1).tof_valid);  // older
  EXPECT_FALSE(seen(f, 999 * kMs).tof_valid);       // a step before the reading
}

}  // namespace
}  // namespace ascento::jump
