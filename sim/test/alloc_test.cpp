// The step path does not allocate (STYLE 5): after a warm-up, SimCore::step with every sensor,
// ground truth and a disturbance makes no heap allocation, neither through operator new nor
// through Bullet's allocator.
#include <LinearMath/btAlignedAllocator.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "test_support.hpp"

namespace {
std::atomic<long> g_allocs{0};
std::atomic<bool> g_counting{false};

void* bullet_alloc(size_t size) {
  if (g_counting) ++g_allocs;
  return std::malloc(size);
}
void bullet_free(void* p) { std::free(p); }
}  // namespace

// Replacing the global allocation functions: new and delete both use malloc/free, which GCC
// cannot see across the replacement.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void* operator new(std::size_t size) {
  if (g_counting) ++g_allocs;
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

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
  g_counting = true;
  for (int i = 0; i < 1000; ++i) core->step(ctrl.update(*core));
  g_counting = false;
  EXPECT_EQ(g_allocs.load(), 0);
  EXPECT_LT(std::abs(core->ground_truth().theta_rad), 0.3);
}

}  // namespace
}  // namespace ascento::sim
