// The synchronizer: exact stamp matching in any arrival order, missing samples decided by the
// next stamp, rejection of samples going backwards, and the latest-within-age mode.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <random>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "ascento/estimator/synchronizer.hpp"

namespace ascento::estimator {
namespace {

constexpr std::int64_t kMs = 1'000'000;

data::Imu imu(std::int64_t k) {
  data::Imu s;
  s.header.stamp_ns = k * kMs;
  s.angular_velocity_rad_s[0] = static_cast<double>(k);  // marks the sample
  return s;
}
data::WheelState wheel(std::int64_t k) {
  data::WheelState s;
  s.header.stamp_ns = k * kMs;
  s.velocity_rad_s[0] = static_cast<double>(k);
  return s;
}
data::HipState hip(std::int64_t k) {
  data::HipState s;
  s.header.stamp_ns = k * kMs;
  s.position_rad[0] = static_cast<double>(k);
  return s;
}

std::vector<FusedInput> collect(std::vector<FusedInput>& out, const Ready& r) {
  for (int i = 0; i < r.count; ++i) out.push_back(r.items[static_cast<std::size_t>(i)]);
  return out;
}

// Step k was handed out with its wheel and hip samples or without them.
void expect_step(const FusedInput& f, std::int64_t k, bool with_wheel, bool with_hip) {
  EXPECT_EQ(f.imu.header.stamp_ns, k * kMs);
  EXPECT_EQ(f.has_wheel, with_wheel) << "step " << k;
  EXPECT_EQ(f.has_hip, with_hip) << "step " << k;
}

// Samples arriving in the order of `script`, each the topic's letter and the step: "i1 w1 h1"
// is step 1's IMU, wheel and hip sample. What the synchronizer hands out is appended to `out`.
void arrive(Synchronizer& sync, std::vector<FusedInput>& out, std::string_view script) {
  std::istringstream in{std::string(script)};
  std::string token;
  while (in >> token) {
    const std::int64_t k = std::stoll(token.substr(1));
    switch (token[0]) {
      case 'i':
        collect(out, sync.push_imu(imu(k)));
        break;
      case 'w':
        collect(out, sync.push_wheel(wheel(k)));
        break;
      case 'h':
        collect(out, sync.push_hip(hip(k)));
        break;
      default:
        ADD_FAILURE() << "bad arrival " << token;
    }
  }
}

TEST(Synchronizer, ExactMatchesEveryStepInAnyArrivalOrder) {
  Synchronizer sync(SyncParams{MatchMode::kExact, 0.005});
  std::mt19937 rng(3);
  std::vector<FusedInput> out;
  std::array<int, 3> order{0, 1, 2};
  for (std::int64_t k = 1; k <= 500; ++k) {
    std::shuffle(order.begin(), order.end(), rng);
    std::size_t before = out.size();
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(out.size(), before) << "step " << k << " handed out before all three arrived";
      if (order[static_cast<std::size_t>(i)] == 0) collect(out, sync.push_imu(imu(k)));
      if (order[static_cast<std::size_t>(i)] == 1) collect(out, sync.push_wheel(wheel(k)));
      if (order[static_cast<std::size_t>(i)] == 2) collect(out, sync.push_hip(hip(k)));
    }
    ASSERT_EQ(out.size(), before + 1) << "step " << k << " not handed out once complete";
    const FusedInput& f = out.back();
    EXPECT_EQ(f.imu.header.stamp_ns, k * kMs);
    EXPECT_TRUE(f.has_wheel && f.has_hip && f.wheel_new && f.hip_new);
    EXPECT_EQ(f.wheel.velocity_rad_s[0], static_cast<double>(k));
    EXPECT_EQ(f.hip.position_rad[0], static_cast<double>(k));
  }
  EXPECT_FALSE(sync.pending());
  EXPECT_EQ(sync.rejected_total(), 0u);
}

TEST(Synchronizer, SensorsAheadOfTheImuAreKeptForTheirStep) {
  // Wheel and hip samples of steps 1..3 arrive before any IMU sample.
  Synchronizer sync(SyncParams{});
  std::vector<FusedInput> out;
  for (std::int64_t k = 1; k <= 3; ++k) {
    collect(out, sync.push_wheel(wheel(k)));
    collect(out, sync.push_hip(hip(k)));
  }
  EXPECT_TRUE(out.empty());
  for (std::int64_t k = 1; k <= 3; ++k) collect(out, sync.push_imu(imu(k)));
  ASSERT_EQ(out.size(), 3u);
  for (std::int64_t k = 1; k <= 3; ++k) {
    EXPECT_EQ(out[static_cast<std::size_t>(k - 1)].wheel.velocity_rad_s[0], static_cast<double>(k));
    EXPECT_TRUE(out[static_cast<std::size_t>(k - 1)].has_hip);
  }
}

TEST(Synchronizer, MissingSampleIsDecidedByTheNextStamp) {
  Synchronizer sync(SyncParams{});
  std::vector<FusedInput> out;
  // Step 1 has no wheel sample; the hip sample came.
  arrive(sync, out, "i1 h1");
  EXPECT_TRUE(out.empty());  // the wheel sample might still come
  EXPECT_TRUE(sync.pending());
  // The next IMU stamp decides: step 1 goes out without a wheel sample, never with step 2's.
  arrive(sync, out, "w2");
  ASSERT_EQ(out.size(), 1u) << "a later wheel stamp already settles step 1";
  expect_step(out[0], 1, false, true);
  arrive(sync, out, "h2 i2");
  ASSERT_EQ(out.size(), 2u);
  EXPECT_TRUE(out[1].has_wheel && out[1].has_hip);
  // Step 3: neither arrives; step 4's IMU sample forces step 3 out, then step 4 completes.
  arrive(sync, out, "i3 i4");
  ASSERT_EQ(out.size(), 3u);
  expect_step(out[2], 3, false, false);
  arrive(sync, out, "w4 h4");
  ASSERT_EQ(out.size(), 4u);
  expect_step(out[3], 4, true, true);
  // Step 5 waits for its own samples.
  arrive(sync, out, "i5");
  EXPECT_EQ(out.size(), 4u);
}

TEST(Synchronizer, GivingUpOnAWaitingStepHandsItOutWithWhatCame) {
  // Lockstep: while step 1 waits for its wheel sample nothing else arrives, so the node gives up
  // after a wall-time bound; a wheel sample of step 1 arriving after that is not used for step 2.
  Synchronizer sync(SyncParams{});
  std::vector<FusedInput> out;
  collect(out, sync.resolve_pending());
  EXPECT_TRUE(out.empty()) << "nothing waiting: nothing to hand out";
  arrive(sync, out, "i1 h1");
  ASSERT_TRUE(sync.pending());
  EXPECT_EQ(sync.pending_stamp(), 1 * kMs);
  collect(out, sync.resolve_pending());
  ASSERT_EQ(out.size(), 1u);
  expect_step(out[0], 1, false, true);
  EXPECT_FALSE(sync.pending());
  arrive(sync, out, "w1 i2 h2");  // w1: late
  EXPECT_EQ(out.size(), 1u) << "step 2 waits for its own wheel sample";
  arrive(sync, out, "w2");
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[1].wheel.header.stamp_ns, 2 * kMs);
  // Latest mode never waits, so there is nothing to give up on.
  Synchronizer latest(SyncParams{MatchMode::kLatest, 0.005});
  std::vector<FusedInput> l;
  arrive(latest, l, "i1");
  collect(l, latest.resolve_pending());
  EXPECT_EQ(l.size(), 1u);
}

TEST(Synchronizer, AStepWhoseImuSampleNeverCameGoesOutMarkedMissing) {
  // Lockstep IMU dropout: step 2's wheel and hip samples come, its IMU sample does not.
  Synchronizer sync(SyncParams{});
  std::vector<FusedInput> out;
  for (std::int64_t k : {1, 2}) {
    collect(out, sync.push_wheel(wheel(k)));
    collect(out, sync.push_hip(hip(k)));
    if (k == 1) collect(out, sync.push_imu(imu(k)));
  }
  ASSERT_EQ(out.size(), 1u);
  EXPECT_FALSE(sync.pending());
  EXPECT_EQ(sync.orphan_stamp(), 2 * kMs);
  collect(out, sync.resolve_missing_imu());
  ASSERT_EQ(out.size(), 2u);
  expect_step(out[1], 2, true, true);
  EXPECT_TRUE(out[1].imu_missing);
  EXPECT_EQ(out[1].wheel.header.stamp_ns, 2 * kMs);
  EXPECT_EQ(sync.orphan_stamp(), 0);
  // The IMU sample of step 2 after all: too late, rejected and counted; step 3 is normal.
  arrive(sync, out, "i2");
  EXPECT_EQ(sync.rejected_total(), 1u);
  arrive(sync, out, "w3 h3 i3");
  ASSERT_EQ(out.size(), 3u);
  EXPECT_FALSE(out[2].imu_missing);
  EXPECT_EQ(out[2].imu.header.stamp_ns, 3 * kMs);
  // Latest mode (hardware) never gives up on an IMU sample: nothing is orphaned.
  Synchronizer latest(SyncParams{MatchMode::kLatest, 0.005});
  arrive(latest, out, "w1");
  EXPECT_EQ(latest.orphan_stamp(), 0);
}

TEST(Synchronizer, TheClocksAnnouncementDecidesADropoutWithoutWaiting) {
  // Lockstep with the simulator's clock: it announces what a step carries before the samples.
  // A sample the step does not carry is settled at once, whatever order the rest arrives in; a
  // sample it does carry is waited for however late it is (a stall of the machine, not a
  // dropout), and nothing needs the wall clock.
  using CS = data::ClockSensors;
  const std::uint8_t all = CS::kStated | CS::kImu | CS::kWheel | CS::kHip;
  Synchronizer sync(SyncParams{});
  std::vector<FusedInput> out;
  collect(out, sync.expect(1 * kMs, all & ~CS::kHip));  // step 1: no hip sample
  arrive(sync, out, "i1");
  EXPECT_TRUE(out.empty()) << "the wheel sample is announced: waited for";
  EXPECT_TRUE(sync.announced(1 * kMs));
  arrive(sync, out, "w1");
  ASSERT_EQ(out.size(), 1u) << "complete once what was announced is here";
  expect_step(out[0], 1, true, false);
  // Step 2 carries everything; the hip sample is late: still waited for.
  collect(out, sync.expect(2 * kMs, all));
  arrive(sync, out, "w2 i2");
  EXPECT_EQ(out.size(), 1u);
  EXPECT_TRUE(sync.pending());
  arrive(sync, out, "h2");
  ASSERT_EQ(out.size(), 2u);
  expect_step(out[1], 2, true, true);
  // Step 3 has no IMU sample: handed out marked missing once its wheel and hip samples came.
  collect(out, sync.expect(3 * kMs, all & ~CS::kImu));
  arrive(sync, out, "h3");
  EXPECT_EQ(out.size(), 2u);
  arrive(sync, out, "w3");
  ASSERT_EQ(out.size(), 3u);
  expect_step(out[2], 3, true, true);
  EXPECT_TRUE(out[2].imu_missing);
  // The announcement may also come after the samples (delivery across topics is unordered).
  arrive(sync, out, "i4 w4");
  EXPECT_EQ(out.size(), 3u);
  collect(out, sync.expect(4 * kMs, all & ~CS::kHip));
  ASSERT_EQ(out.size(), 4u);
  expect_step(out[3], 4, true, false);
  // Without kStated (a player of an old recording) nothing is said: the old rules decide.
  collect(out, sync.expect(5 * kMs, CS::kImu));
  arrive(sync, out, "i5 w5");
  EXPECT_EQ(out.size(), 4u) << "the hip sample is not known to be missing";
  EXPECT_FALSE(sync.announced(5 * kMs));
  EXPECT_EQ(sync.rejected_total(), 0u);
}

TEST(Synchronizer, SamplesGoingBackwardsAreRejectedAndCounted) {
  Synchronizer sync(SyncParams{});
  std::vector<FusedInput> out;
  arrive(sync, out, "i5 w5 h5");
  ASSERT_EQ(out.size(), 1u);
  arrive(sync, out, "i4 i5 w5 h3");  // i4: backwards; i5: repeated; w5: repeated; h3: backwards
  EXPECT_EQ(out.size(), 1u);
  EXPECT_EQ(sync.rejected_total(), 4u);
  arrive(sync, out, "i6 w6 h6");
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[1].rejected, 4u);  // handed to the estimator with the next input, once
  arrive(sync, out, "i7 w7 h7");
  EXPECT_EQ(out[2].rejected, 0u);
}

TEST(Synchronizer, LatestModeTakesTheNewestSampleWithinItsAge) {
  Synchronizer sync(SyncParams{MatchMode::kLatest, 0.003});
  std::vector<FusedInput> out;
  arrive(sync, out, "w10 h9 i11");  // i11: handed out at once
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(out[0].has_wheel && out[0].wheel_new);
  EXPECT_EQ(out[0].wheel.header.stamp_ns, 10 * kMs);
  EXPECT_TRUE(out[0].has_hip);
  arrive(sync, out, "i12");  // i12: same samples again: present, not new
  ASSERT_EQ(out.size(), 2u);
  EXPECT_TRUE(out[1].has_wheel && !out[1].wheel_new);
  EXPECT_TRUE(out[1].has_hip && !out[1].hip_new);
  arrive(sync, out, "i13");  // i13: hip 9 is now 4 ms old: too old
  ASSERT_EQ(out.size(), 3u);
  EXPECT_TRUE(out[2].has_wheel);
  EXPECT_FALSE(out[2].has_hip);
  arrive(sync, out, "i14");  // i14: wheel 10 is 4 ms old too
  EXPECT_FALSE(out[3].has_wheel);
}

}  // namespace
}  // namespace ascento::estimator
