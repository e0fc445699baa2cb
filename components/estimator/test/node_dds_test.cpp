// The estimator node over real DDS between real processes: a stand-in sensor process publishes
// imu, wheel_state and hip_state with equal stamps in changing orders (lockstep); the node must
// answer exactly one state_estimate per IMU stamp, stamped with it, in order, and flag a step
// whose wheel sample never came and a repeated IMU sample.
#include <gtest/gtest.h>
#include <signal.h>

#include <map>
#include <sstream>
#include <string>

#include "ascento/testing/process.hpp"

using ascento::testing::bin_path;
using ascento::testing::ChildProcess;
using ascento::testing::source_path;

namespace {

struct Line {
  long long stamp;
  unsigned status, rejected;
  double theta;
};

TEST(EstimatorNode, OneEstimatePerStampInLockstep) {
  auto estimator = ChildProcess::spawn({bin_path("ascento_estimator"), "--config",
                                        source_path("config/robot.yaml"), "--config",
                                        source_path("config/controllers.yaml")});
  constexpr int kSteps = 300, kDrop = 120, kDuplicate = 200;
  auto stand_in =
      ChildProcess::spawn({ASCENTO_STAND_IN, "--steps", std::to_string(kSteps), "--drop-wheel",
                           std::to_string(kDrop), "--duplicate-imu", std::to_string(kDuplicate)});
  const auto rc = stand_in.wait_for_exit(60);
  ASSERT_TRUE(rc.has_value()) << "stand-in did not finish\n" << stand_in.stderr_text();
  EXPECT_EQ(*rc, 0) << stand_in.stdout_text().substr(0, 2000) << stand_in.stderr_text()
                    << "\nestimator:\n"
                    << estimator.stderr_text();

  std::vector<Line> lines;
  std::istringstream in(stand_in.stdout_text());
  std::string word;
  long long base = -1;
  while (in >> word) {
    if (word == "base") in >> base;
    if (word != "estimate") continue;
    Line l{};
    in >> l.stamp >> l.status >> l.rejected >> l.theta;
    if (base >= 0 && l.stamp >= base) lines.push_back(l);  // the warm-up is not checked
  }
  ASSERT_GE(base, 0) << stand_in.stdout_text().substr(0, 2000);
  ASSERT_EQ(lines.size(), static_cast<std::size_t>(kSteps))
      << stand_in.stdout_text().substr(0, 4000);
  for (int k = 0; k < kSteps; ++k) {
    const Line& l = lines[static_cast<std::size_t>(k)];
    EXPECT_EQ(l.stamp, base + k * 1'000'000LL) << "estimate " << k;
    const unsigned wheel_dropout = 4, input_rejected = 64;
    EXPECT_EQ((l.status & wheel_dropout) != 0, k == kDrop)
        << "step " << k << " status " << l.status;
    EXPECT_EQ((l.status & input_rejected) != 0, k == kDuplicate + 1) << "step " << k;
    EXPECT_EQ(l.rejected, k > kDuplicate ? 1u : 0u) << "step " << k;
    EXPECT_NEAR(l.theta, 0.0, 0.005);  // a robot standing still, upright
  }

  estimator.send_signal(SIGINT);
  const auto erc = estimator.wait_for_exit(10);
  ASSERT_TRUE(erc.has_value()) << "estimator ignored SIGINT";
  EXPECT_EQ(*erc, 0) << estimator.stderr_text();
}

TEST(EstimatorNode, BadParameterStopsBeforeStarting) {
  auto estimator = ChildProcess::spawn(
      {bin_path("ascento_estimator"), "--config", source_path("config/robot.yaml"), "--config",
       source_path("config/controllers.yaml"), "-p", "estimator.sync.match=sometimes"});
  const auto rc = estimator.wait_for_exit(20);
  ASSERT_TRUE(rc.has_value());
  EXPECT_EQ(*rc, 2);
  EXPECT_NE(estimator.stderr_text().find("estimator.sync.match: must be exact or latest"),
            std::string::npos)
      << estimator.stderr_text();
}

}  // namespace
