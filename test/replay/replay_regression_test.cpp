// Replay regression: the committed reference recording of a closed-loop lockstep run
// (data/closed_loop_reference.mcap, made by data/regenerate.sh) is replayed into the estimator
// core and the LQR core straight from the file, without DDS, with the parameters the deployment
// gave the nodes. Every output must equal the recorded one bit for bit; a difference fails and
// names the first differing message. A change to a core that alters its behaviour shows up here
// and is either fixed or the recording regenerated on purpose (with the reason in the commit).
// The other tests show the comparison can fail and says where.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "replay_check.hpp"

namespace ascento::replay {
namespace {

const std::string kReference = ASCENTO_REPLAY_REFERENCE;

std::vector<std::string> deployment_configs() {
  const std::string dir = ASCENTO_TEST_CONFIG_DIR;
  return {dir + "/robot.yaml", dir + "/controllers.yaml"};
}

const Recording& reference() {
  static const Recording r = load_recording(kReference);
  return r;
}

std::string describe(const CoreReport& r) {
  std::string s = r.core + ": " + std::to_string(r.matched) + " of " + std::to_string(r.recorded) +
                  " recorded outputs reproduced (" + std::to_string(r.outputs) + " replayed)";
  if (r.first_difference) s += "; first difference: " + to_string(*r.first_difference);
  return s +
         "\n  (a core changed behaviour: fix it, or regenerate the recording on purpose with "
         "test/replay/data/regenerate.sh and say why in the commit)";
}

TEST(ReplayRegression, ReferenceRecordingIsAClosedLoopRun) {
  const auto& r = reference();
  // 1.5 s of lockstep at 1 kHz: one sample per step on every control topic.
  EXPECT_EQ(r.imu.size(), 1500u);
  EXPECT_EQ(r.wheel.size(), r.imu.size());
  EXPECT_EQ(r.hip.size(), r.imu.size());
  EXPECT_EQ(r.lqr.size(), r.estimate.size());
  EXPECT_GE(r.estimate.size(), r.imu.size() - 1);
  EXPECT_GE(r.setpoint.size(), r.estimate.size() - 1);
  EXPECT_GE(r.mode.size(), 1u);
  // The references the LQR followed were not all zero (the operator drove and turned).
  bool moved = false, turned = false;
  for (const auto& s : r.setpoint) {
    moved = moved || s.msg.v_m_s() > 0.1;
    turned = turned || s.msg.omega_rad_s() > 0.1;
  }
  EXPECT_TRUE(moved && turned);
  const auto bytes = std::filesystem::file_size(kReference);
  EXPECT_LT(bytes, 1'000'000u) << "the committed recording should stay small";
}

TEST(ReplayRegression, EstimatorReproducesEveryRecordedEstimate) {
  const auto rep = replay_estimator(reference(), load_stack_config(deployment_configs()));
  EXPECT_TRUE(rep.ok()) << describe(rep);
  EXPECT_EQ(rep.matched, reference().estimate.size());
  EXPECT_EQ(rep.inputs, reference().imu.size() * 3);
}

TEST(ReplayRegression, LqrReproducesEveryRecordedProposal) {
  const auto rep = replay_lqr(reference(), load_stack_config(deployment_configs()));
  EXPECT_TRUE(rep.ok()) << describe(rep);
  EXPECT_EQ(rep.matched, reference().lqr.size());
}

// A perturbed parameter changes the behaviour: the first difference is reported at a recorded
// message with its stamp and a field of the output, and everything before it was reproduced.
void expect_named_difference(const CoreReport& rep, const std::string& topic,
                             const std::vector<std::int64_t>& recorded_stamps) {
  ASSERT_TRUE(rep.first_difference.has_value()) << rep.core << ": the perturbation went unnoticed";
  const auto& d = *rep.first_difference;
  EXPECT_EQ(d.topic, topic);
  ASSERT_LT(d.index, recorded_stamps.size());
  EXPECT_EQ(d.stamp_ns, recorded_stamps[d.index]);
  EXPECT_EQ(rep.matched, d.index);  // everything before it was reproduced
  EXPECT_FALSE(d.field.empty());
  EXPECT_NE(d.field.front(), '(');  // a field, not a missing message
  EXPECT_NE(d.recorded, d.replayed);
  EXPECT_FALSE(rep.ok());
  const std::string text = to_string(d);
  EXPECT_NE(text.find(topic + " message " + std::to_string(d.index) + " (stamp " +
                      std::to_string(d.stamp_ns) + " ns): " + d.field),
            std::string::npos)
      << text;
}

TEST(ReplayRegression, PerturbedEstimatorNoiseIsCaught) {
  const auto config = load_stack_config(deployment_configs(), {"estimator.noise.accel_m_s2=0.81"});
  expect_named_difference(replay_estimator(reference(), config), "rt/state_estimate",
                          stamps(reference().estimate));
}

// Initialising for 0.1 s instead of 0.2 s cannot change anything before 0.1 s: the first
// difference is named at its stamp, after a hundred reproduced estimates.
TEST(ReplayRegression, PerturbedEstimatorTimingIsCaughtAtItsFirstEffect) {
  const auto config = load_stack_config(deployment_configs(), {"estimator.initializing_s=0.1"});
  const auto rep = replay_estimator(reference(), config);
  expect_named_difference(rep, "rt/state_estimate", stamps(reference().estimate));
  ASSERT_TRUE(rep.first_difference.has_value());
  EXPECT_GE(rep.first_difference->stamp_ns, 100'000'000);
  EXPECT_GE(rep.matched, 100u);
}

TEST(ReplayRegression, PerturbedLqrWeightIsCaught) {
  const auto config = load_stack_config(deployment_configs(), {"lqr.weights.q_theta=101"});
  const auto rep = replay_lqr(reference(), config);
  expect_named_difference(rep, "rt/ctrl/lqr", stamps(reference().lqr));
  ASSERT_TRUE(rep.first_difference.has_value());
  EXPECT_EQ(rep.first_difference->field.rfind("targets.wheel_torque_nm[", 0), 0u);
}

// The height rate acts only once the supervisor reports balancing (robot_mode): the first
// difference comes after the mode change, in a hip target, so the replay also follows the
// recorded modes as the node did.
TEST(ReplayRegression, PerturbedHeightRateIsCaughtOnceBalancing) {
  const auto config = load_stack_config(deployment_configs(), {"lqr.height.height_rate_m_s=0.3"});
  const auto rep = replay_lqr(reference(), config);
  expect_named_difference(rep, "rt/ctrl/lqr", stamps(reference().lqr));
  ASSERT_TRUE(rep.first_difference.has_value());
  std::int64_t balancing_from = -1;
  for (const auto& m : reference().mode) {
    if (m.msg.mode() == msg::MODE_BALANCING) {
      balancing_from = m.msg.header().stamp_ns();
      break;
    }
  }
  ASSERT_GE(balancing_from, 0) << "the recorded run never balanced";
  EXPECT_GT(rep.first_difference->stamp_ns, balancing_from);
  EXPECT_EQ(rep.first_difference->field.rfind("targets.hip_", 0), 0u);
}

// One recorded value changed in memory: exactly that message and field are named.
TEST(ReplayRegression, AChangedRecordedValueIsNamedExactly) {
  Recording r = reference();
  const std::size_t k = r.estimate.size() / 2;
  auto& e = r.estimate[k];
  // theta_rad nudged by one ulp in the recorded payload (found by its bytes, not by layout).
  double theta = e.msg.theta_rad();
  double nudged = std::nextafter(theta, 10.0);
  std::uint64_t a, b;
  std::memcpy(&a, &theta, 8);
  std::memcpy(&b, &nudged, 8);
  bool replaced = false;
  for (std::size_t i = 4; i + 8 <= e.payload.size() && !replaced; ++i) {
    std::uint64_t v;
    std::memcpy(&v, e.payload.data() + i, 8);
    if (v == a) {
      std::memcpy(e.payload.data() + i, &b, 8);
      replaced = true;
    }
  }
  ASSERT_TRUE(replaced);
  const auto rep = replay_estimator(r, load_stack_config(deployment_configs()));
  ASSERT_TRUE(rep.first_difference.has_value());
  EXPECT_EQ(rep.first_difference->index, k);
  EXPECT_EQ(rep.first_difference->field, "theta_rad");
  EXPECT_EQ(rep.first_difference->stamp_ns, e.msg.header().stamp_ns());
  EXPECT_EQ(rep.matched, k);
}

// A recording that lacks outputs (cut short) is a difference too, not a pass.
TEST(ReplayRegression, MissingRecordedOutputsAreADifference) {
  Recording r = reference();
  r.lqr.resize(r.lqr.size() - 5);
  const auto rep = replay_lqr(r, load_stack_config(deployment_configs()));
  ASSERT_TRUE(rep.first_difference.has_value());
  EXPECT_EQ(rep.first_difference->index, r.lqr.size());
  EXPECT_EQ(rep.first_difference->field, "(message not recorded)");
  EXPECT_FALSE(rep.ok());
}

// A damaged file is refused with its damage named, not replayed partially as a pass.
TEST(ReplayRegression, ATruncatedRecordingIsRefusedNamingTheDamage) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("replay-truncated-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto cut = dir / "cut.mcap";
  {
    std::ifstream in(kReference, std::ios::binary);
    std::vector<char> bytes((std::istreambuf_iterator<char>(in)), {});
    std::ofstream(cut, std::ios::binary)
        .write(bytes.data(), static_cast<std::streamsize>(bytes.size() * 2 / 3));
  }
  try {
    load_recording(cut.string());
    ADD_FAILURE() << "a truncated recording was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("damaged recording"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(cut.string()), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ascento::replay
