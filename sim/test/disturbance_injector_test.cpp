// The disturbance injector alone, on a target that records what it is given: impulses once at
// their start, forces over their window only, payloads placed and removed, entries in queue
// order, the step's force sum and the kinds that acted.
#include "../src/disturbance_injector.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <vector>

namespace ascento::sim::detail {
namespace {

using Kind = data::DisturbanceKind;
constexpr std::int64_t kSubNs = 250'000;  // 4 kHz physics
constexpr double kDt = 250e-6;

struct Recorder final : DisturbanceTarget {
  struct Push {
    std::int64_t t_ns;
    Eigen::Vector3d force, torque;
  };
  std::vector<Push> pushes;
  double payload_kg = 0, payload_inertia = 0;
  Eigen::Vector3d payload_at = Eigen::Vector3d::Zero();
  int removed = 0;
  int obstacles = 0;
  Eigen::Vector3d obstacle_at = Eigen::Vector3d::Zero(), obstacle_size = Eigen::Vector3d::Zero();
  std::int64_t now = 0;
  void place_obstacle(const Eigen::Vector3d& c, const Eigen::Vector3d& size, double) override {
    ++obstacles;
    obstacle_at = c;
    obstacle_size = size;
  }
  void add_body_force(const Eigen::Vector3d& f, const Eigen::Vector3d& tau) override {
    pushes.push_back({now, f, tau});
  }
  void place_payload(double kg, double inertia, const Eigen::Vector3d& at) override {
    payload_kg = kg;
    payload_inertia = inertia;
    payload_at = at;
  }
  void remove_payload() override {
    payload_kg = 0;
    ++removed;
  }
};

data::Disturbance make(Kind kind, std::int64_t start_ns, std::int64_t duration_ns,
                       Eigen::Vector3d v = Eigen::Vector3d::Zero(), double magnitude = 0) {
  return {.kind = kind,
          .start_ns = start_ns,
          .duration_ns = duration_ns,
          .vector = {v.x(), v.y(), v.z()},
          .magnitude = magnitude};
}

const Eigen::Vector3d kCom(0.01, 0, 0.05);  // body CoM in B

// Runs substeps [0, n) and returns the kind bits of each.
std::vector<std::uint32_t> run(DisturbanceInjector& inj, Recorder& rec, int n,
                               const Eigen::Matrix3d& R = Eigen::Matrix3d::Identity()) {
  std::vector<std::uint32_t> bits;
  for (int i = 0; i < n; ++i) {
    rec.now = i * kSubNs;
    bits.push_back(inj.apply(rec.now, R, kCom, kDt, rec));
  }
  return bits;
}

TEST(DisturbanceInjector, ImpulseIsOneSubstepsForceAtOrAfterItsStart) {
  DisturbanceInjector inj;
  data::Disturbance d = make(Kind::kImpulse, 600'000, 0, {2, 0, 0});  // between substeps 2 and 3
  d.point_body_m = {0.01, 0.1, 0.05};                                 // 0.1 m left of the CoM
  ASSERT_TRUE(inj.queue().add(d));
  Recorder rec;
  const auto bits = run(inj, rec, 10);
  ASSERT_EQ(rec.pushes.size(), 1u);
  EXPECT_EQ(rec.pushes[0].t_ns, 3 * kSubNs);
  EXPECT_NEAR((rec.pushes[0].force - Eigen::Vector3d(2 / kDt, 0, 0)).norm(), 0, 1e-9);
  // Pushed forward 0.1 m left of the CoM: yaws the body right (-z).
  EXPECT_NEAR((rec.pushes[0].torque - Eigen::Vector3d(0, 0, -0.1 * 2 / kDt)).norm(), 0, 1e-9);
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(bits[i], i == 3 ? 1u << data::to_underlying(Kind::kImpulse) : 0u) << i;
  }
}

TEST(DisturbanceInjector, ForceActsOverItsWindowOnlyAtItsPoint) {
  DisturbanceInjector inj;
  data::Disturbance d = make(Kind::kForce, 2 * kSubNs, 3 * kSubNs, {0, 0, -10});
  d.point_body_m = {0.21, 0, 0.05};  // 0.2 m ahead of the CoM
  ASSERT_TRUE(inj.queue().add(d));
  Recorder rec;
  // The body yawed by 90 deg: ahead of the CoM is +y of the world.
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  inj.begin_step();
  run(inj, rec, 8, R);
  ASSERT_EQ(rec.pushes.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(rec.pushes[k].t_ns, (2 + k) * kSubNs);
    EXPECT_NEAR((rec.pushes[k].force - Eigen::Vector3d(0, 0, -10)).norm(), 0, 1e-12);
    // r = (0, 0.2, 0) x (0, 0, -10) = (-2, 0, 0)
    EXPECT_NEAR((rec.pushes[k].torque - Eigen::Vector3d(-2, 0, 0)).norm(), 0, 1e-12);
  }
  EXPECT_NEAR((inj.force_sum() - Eigen::Vector3d(0, 0, -30)).norm(), 0, 1e-12);
  inj.begin_step();
  EXPECT_EQ(inj.force_sum(), Eigen::Vector3d::Zero());
}

TEST(DisturbanceInjector, EntriesActInQueueOrder) {
  DisturbanceInjector inj;
  ASSERT_TRUE(inj.queue().add(make(Kind::kForce, 0, kSubNs, {1, 0, 0})));
  ASSERT_TRUE(inj.queue().add(make(Kind::kImpulse, 0, 0, {0, 2 * kDt, 0})));
  ASSERT_TRUE(inj.queue().add(make(Kind::kForce, 0, kSubNs, {0, 0, 3})));
  Recorder rec;
  const auto bits = run(inj, rec, 2);
  ASSERT_EQ(rec.pushes.size(), 3u);
  EXPECT_EQ(rec.pushes[0].force, Eigen::Vector3d(1, 0, 0));
  EXPECT_NEAR((rec.pushes[1].force - Eigen::Vector3d(0, 2, 0)).norm(), 0, 1e-12);
  EXPECT_EQ(rec.pushes[2].force, Eigen::Vector3d(0, 0, 3));
  EXPECT_EQ(bits[0], (1u << data::to_underlying(Kind::kForce)) |
                         (1u << data::to_underlying(Kind::kImpulse)));
  EXPECT_EQ(bits[1], 0u);
}

TEST(DisturbanceInjector, TimedPayloadIsPlacedThenRemovedAndFreesItsSlot) {
  DisturbanceInjector inj;
  data::Disturbance d = make(Kind::kPayload, kSubNs, 2 * kSubNs, {}, 2.0);
  d.point_body_m = {0.11, 0, 0.15};
  ASSERT_TRUE(inj.queue().add(d));
  Recorder rec;
  const auto payload_bit = 1u << data::to_underlying(Kind::kPayload);
  EXPECT_EQ(run(inj, rec, 1)[0], 0u);
  EXPECT_EQ(rec.payload_kg, 0);
  rec.now = kSubNs;
  EXPECT_EQ(inj.apply(rec.now, Eigen::Matrix3d::Identity(), kCom, kDt, rec), payload_bit);
  EXPECT_EQ(rec.payload_kg, 2.0);
  EXPECT_EQ(inj.payload_kg(), 2.0);
  EXPECT_NEAR((rec.payload_at - Eigen::Vector3d(0.1, 0, 0.1)).norm(), 0, 1e-12);  // from CoM
  EXPECT_GT(rec.payload_inertia, 0);
  EXPECT_TRUE(rec.pushes.empty());  // mass, not a force
  inj.apply(2 * kSubNs, Eigen::Matrix3d::Identity(), kCom, kDt, rec);
  EXPECT_EQ(rec.removed, 0);
  inj.apply(3 * kSubNs, Eigen::Matrix3d::Identity(), kCom, kDt, rec);
  EXPECT_EQ(rec.removed, 1);
  EXPECT_EQ(inj.payload_kg(), 0);
  EXPECT_FALSE(inj.queue().slots()[0].used);
}

TEST(DisturbanceInjector, PermanentPayloadStaysAndSensorFaultsAreNotForces) {
  DisturbanceInjector inj;
  ASSERT_TRUE(inj.queue().add(make(Kind::kPayload, 0, 0, {}, 1.0)));
  data::Disturbance noise = make(Kind::kSensorNoise, 0, 0, {}, 0.1);
  ASSERT_TRUE(inj.queue().add(noise));
  ASSERT_TRUE(inj.queue().add(make(Kind::kCommandDrop, 0, 0)));
  Recorder rec;
  run(inj, rec, 100);
  EXPECT_EQ(rec.payload_kg, 1.0);
  EXPECT_EQ(rec.removed, 0);
  EXPECT_TRUE(rec.pushes.empty());
}

TEST(DisturbanceInjector, AnObstacleAppearsOnceAtItsStart) {
  DisturbanceInjector inj;
  data::Disturbance d;
  d.kind = Kind::kObstacle;
  d.start_ns = 2 * kSubNs;
  d.vector = {4.4, -0.4, 0.45};
  d.point_body_m = {0.4, 0.4, 0.9};
  ASSERT_TRUE(inj.queue().add(d));
  data::Disturbance flat = d;
  flat.point_body_m = {0.4, 0.0, 0.9};  // no size: refused
  EXPECT_FALSE(inj.queue().add(flat));
  Recorder rec;
  for (int k = 0; k < 6; ++k) {
    rec.now = k * kSubNs;
    inj.apply(rec.now, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), kDt, rec);
    EXPECT_EQ(rec.obstacles, k >= 2 ? 1 : 0) << k;
  }
  EXPECT_DOUBLE_EQ(rec.obstacle_at.x(), 4.4);
  EXPECT_DOUBLE_EQ(rec.obstacle_size.z(), 0.9);
}

}  // namespace
}  // namespace ascento::sim::detail
