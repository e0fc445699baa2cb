// The step path does not allocate (STYLE 5): after a warm-up, SimCore::step with every sensor,
// ground truth and a disturbance makes no heap allocation, neither through operator new nor
// through Bullet's allocator.
#include <LinearMath/btAlignedAllocator.h>
#include <gtest/gtest.h>

#include <cstdlib>

#include "ascento/testing/alloc_counter.hpp"
#include "test_support.hpp"

namespace {
// Bullet's own allocator, counted with operator new's allocations (ascento_alloc_counter).
void* bullet_alloc(size_t size) {
  ascento::testing::count_allocation();
  return std::malloc(size);
}
void bullet_free(void* p) { std::free(p); }
}  // namespace

namespace ascento::sim {
namespace {

TEST(Allocation, StepDoesNotAllocateOnceWarm) {
  btAlignedAllocSetCustom(bullet_alloc, bullet_free);
  const SimSetup s = test::setup("standing");
  auto core = test::make_core(s, 2);
  test::StandInBalancer ctrl(*core, core->leg(0).hip_angle_rad);
  data::Disturbance push{.kind = data::DisturbanceKind::kForce,
                         .start_ns = 600'000'000,
                         .duration_ns = 200'000'000,
                         .vector = {5.0, 0.0, 0.0}};
  ASSERT_TRUE(core->apply_disturbance(push));
  for (int i = 0; i < 500; ++i) core->step(ctrl.update(*core));  // contacts and caches settle
  const long before = ascento::testing::allocations();
  for (int i = 0; i < 1000; ++i) core->step(ctrl.update(*core));
  EXPECT_EQ(ascento::testing::allocations() - before, 0);
  EXPECT_LT(std::abs(core->ground_truth().theta_rad), 0.3);
}

}  // namespace
}  // namespace ascento::sim
