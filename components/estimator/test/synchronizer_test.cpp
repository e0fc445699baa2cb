// The synchronizer: exact stamp matching in any arrival order, missing samples decided by the
// next stamp, rejection of samples going backwards, and the latest-within-age mode.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <random>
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
  collect(out, sync.push_imu(imu(1)));
  collect(out, sync.push_hip(hip(1)));
  EXPECT_TRUE(out.empty());  // the wheel sample might still come
  EXPECT_TRUE(sync.pending());
  // The next IMU stamp decides: step 1 goes out without a wheel sample, never with step 2's.
  collect(out, sync.push_wheel(wheel(2)));
  ASSERT_EQ(out.size(), 1u) << "a later wheel stamp already settles step 1";
  EXPECT_EQ(out[0].imu.header.stamp_ns, 1 * kMs);
  EXPECT_FALSE(out[0].has_wheel);
  EXPECT_TRUE(out[0].has_hip);
  collect(out, sync.push_hip(hip(2)));
  collect(out, sync.push_imu(imu(2)));
  ASSERT_EQ(out.size(), 2u);
  EXPECT_TRUE(out[1].has_wheel && out[1].has_hip);
  // Step 3: neither arrives; step 4's IMU sample forces step 3 out, then step 4 completes.
  collect(out, sync.push_imu(imu(3)));
  collect(out, sync.push_imu(imu(4)));
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[2].imu.header.stamp_ns, 3 * kMs);
  EXPECT_FALSE(out[2].has_wheel || out[2].has_hip);
  collect(out, sync.push_wheel(wheel(4)));
  collect(out, sync.push_hip(hip(4)));
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(out[3].imu.header.stamp_ns, 4 * kMs);
  EXPECT_TRUE(out[3].has_wheel && out[3].has_hip);
  // Step 5 waits for its own samples.
  collect(out, sync.push_imu(imu(5)));
  EXPECT_EQ(out.size(), 4u);
}

TEST(Synchronizer, GivingUpOnAWaitingStepHandsItOutWithWhatCame) {
  // Lockstep: while step 1 waits for its wheel sample nothing else arrives, so the node gives up
  // after a wall-time bound; a wheel sample of step 1 arriving after that is not used for step 2.
  Synchronizer sync(SyncParams{});
  std::vector<FusedInput> out;
  collect(out, sync.resolve_pending());
  EXPECT_TRUE(out.empty()) << "nothing waiting: nothing to hand out";
  collect(out, sync.push_imu(imu(1)));
  collect(out, sync.push_hip(hip(1)));
  ASSERT_TRUE(sync.pending());
  EXPECT_EQ(sync.pending_stamp(), 1 * kMs);
  collect(out, sync.resolve_pending());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].imu.header.stamp_ns, 1 * kMs);
  EXPECT_FALSE(out[0].has_wheel);
  EXPECT_TRUE(out[0].has_hip);
  EXPECT_FALSE(sync.pending());
  collect(out, sync.push_wheel(wheel(1)));  // late
  collect(out, sync.push_imu(imu(2)));
  collect(out, sync.push_hip(hip(2)));
  EXPECT_EQ(out.size(), 1u) << "step 2 waits for its own wheel sample";
  collect(out, sync.push_wheel(wheel(2)));
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[1].wheel.header.stamp_ns, 2 * kMs);
  // Latest mode never waits, so there is nothing to give up on.
  Synchronizer latest(SyncParams{MatchMode::kLatest, 0.005});
  std::vector<FusedInput> l;
  collect(l, latest.push_imu(imu(1)));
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
  EXPECT_EQ(out[1].imu.header.stamp_ns, 2 * kMs);
  EXPECT_TRUE(out[1].imu_missing);
  EXPECT_TRUE(out[1].has_wheel && out[1].has_hip);
  EXPECT_EQ(out[1].wheel.header.stamp_ns, 2 * kMs);
  EXPECT_EQ(sync.orphan_stamp(), 0);
  // The IMU sample of step 2 after all: too late, rejected and counted; step 3 is normal.
  collect(out, sync.push_imu(imu(2)));
  EXPECT_EQ(sync.rejected_total(), 1u);
  collect(out, sync.push_wheel(wheel(3)));
  collect(out, sync.push_hip(hip(3)));
  collect(out, sync.push_imu(imu(3)));
  ASSERT_EQ(out.size(), 3u);
  EXPECT_FALSE(out[2].imu_missing);
  EXPECT_EQ(out[2].imu.header.stamp_ns, 3 * kMs);
  // Latest mode (hardware) never gives up on an IMU sample: nothing is orphaned.
  Synchronizer latest(SyncParams{MatchMode::kLatest, 0.005});
  collect(out, latest.push_wheel(wheel(1)));
  EXPECT_EQ(latest.orphan_stamp(), 0);
}

TEST(Synchronizer, SamplesGoingBackwardsAreRejectedAndCounted) {
  Synchronizer sync(SyncParams{});
  std::vector<FusedInput> out;
  collect(out, sync.push_imu(imu(5)));
  collect(out, sync.push_wheel(wheel(5)));
  collect(out, sync.push_hip(hip(5)));
  ASSERT_EQ(out.size(), 1u);
  collect(out, sync.push_imu(imu(4)));      // backwards
  collect(out, sync.push_imu(imu(5)));      // repeated
  collect(out, sync.push_wheel(wheel(5)));  // repeated
  collect(out, sync.push_hip(hip(3)));      // backwards
  EXPECT_EQ(out.size(), 1u);
  EXPECT_EQ(sync.rejected_total(), 4u);
  collect(out, sync.push_imu(imu(6)));
  collect(out, sync.push_wheel(wheel(6)));
  collect(out, sync.push_hip(hip(6)));
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[1].rejected, 4u);  // handed to the estimator with the next input, once
  collect(out, sync.push_imu(imu(7)));
  collect(out, sync.push_wheel(wheel(7)));
  collect(out, sync.push_hip(hip(7)));
  EXPECT_EQ(out[2].rejected, 0u);
}

TEST(Synchronizer, LatestModeTakesTheNewestSampleWithinItsAge) {
  Synchronizer sync(SyncParams{MatchMode::kLatest, 0.003});
  std::vector<FusedInput> out;
  collect(out, sync.push_wheel(wheel(10)));
  collect(out, sync.push_hip(hip(9)));
  collect(out, sync.push_imu(imu(11)));  // handed out at once
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(out[0].has_wheel && out[0].wheel_new);
  EXPECT_EQ(out[0].wheel.header.stamp_ns, 10 * kMs);
  EXPECT_TRUE(out[0].has_hip);
  collect(out, sync.push_imu(imu(12)));  // same samples again: present, not new
  ASSERT_EQ(out.size(), 2u);
  EXPECT_TRUE(out[1].has_wheel && !out[1].wheel_new);
  EXPECT_TRUE(out[1].has_hip && !out[1].hip_new);
  collect(out, sync.push_imu(imu(13)));  // hip 9 is now 4 ms old: too old
  ASSERT_EQ(out.size(), 3u);
  EXPECT_TRUE(out[2].has_wheel);
  EXPECT_FALSE(out[2].has_hip);
  collect(out, sync.push_imu(imu(14)));  // wheel 10 is 4 ms old too
  EXPECT_FALSE(out[3].has_wheel);
}

}  // namespace
}  // namespace ascento::estimator
