// fw::StampRing: the stamp-matching rule the estimator and the supervisor share.
#include "ascento/framework/stamp_ring.hpp"

#include <gtest/gtest.h>

namespace {

using ascento::fw::StampRing;
using Ring = StampRing<int, 4>;

TEST(StampRing, FindsTheSampleOfAStepAndNothingForAnother) {
  Ring r;
  EXPECT_FALSE(r.any());
  EXPECT_EQ(r.find(0), nullptr);
  EXPECT_EQ(r.latest(), nullptr);
  EXPECT_EQ(r.push(10, 1), Ring::Push::kStored);
  EXPECT_EQ(r.push(20, 2), Ring::Push::kStored);
  EXPECT_EQ(r.push(40, 4), Ring::Push::kStored);  // step 30 skipped
  ASSERT_NE(r.find(20), nullptr);
  EXPECT_EQ(*r.find(20), 2);
  EXPECT_EQ(r.find(30), nullptr);
  EXPECT_EQ(r.find(50), nullptr);
  EXPECT_EQ(*r.latest(), 4);
  EXPECT_EQ(r.newest(), 40);
}

TEST(StampRing, DuplicatesAndOlderStampsAreRefusedAndTheFirstSampleStands) {
  Ring r;
  r.push(10, 1);
  r.push(20, 2);
  EXPECT_EQ(r.push(20, 99), Ring::Push::kDuplicate);
  EXPECT_EQ(r.push(10, 99), Ring::Push::kDuplicate);
  EXPECT_EQ(r.push(15, 99), Ring::Push::kOutOfOrder);
  EXPECT_EQ(r.push(-5, 99), Ring::Push::kOutOfOrder);
  EXPECT_EQ(*r.find(20), 2);
  EXPECT_EQ(*r.find(10), 1);
  EXPECT_EQ(r.find(15), nullptr);
  EXPECT_EQ(r.newest(), 20);
}

TEST(StampRing, AStepIsSettledByItsSampleOrByALaterOne) {
  Ring r;
  EXPECT_FALSE(r.settled(0));  // nothing yet: sample 0 may still come
  r.push(10, 1);
  EXPECT_TRUE(r.settled(10));   // here
  EXPECT_TRUE(r.settled(5));    // a later stamp came: 5 will not
  EXPECT_FALSE(r.settled(20));  // may still come
}

TEST(StampRing, TheOldestFallsOutWhenFull) {
  Ring r;
  for (int k = 1; k <= 6; ++k) EXPECT_EQ(r.push(k, k * 10), Ring::Push::kStored);
  EXPECT_EQ(r.find(1), nullptr);
  EXPECT_EQ(r.find(2), nullptr);
  for (int k = 3; k <= 6; ++k) {
    ASSERT_NE(r.find(k), nullptr) << k;
    EXPECT_EQ(*r.find(k), k * 10);
  }
  // Fallen out but older than the newest: out of order, never stored again.
  EXPECT_EQ(r.push(2, 0), Ring::Push::kOutOfOrder);
  EXPECT_TRUE(r.settled(2));
}

}  // namespace
