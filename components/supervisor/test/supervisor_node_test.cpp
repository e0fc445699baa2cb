// Functional tests of the supervisor node: the real `ascento_supervisor` process over Fast DDS,
// with this test process standing in for its peers: a lockstep simulator (clock), the estimator
// (state_estimate), the LQR (ctrl/lqr), a rogue writer on ctrl/lqr, and operators. The stand-ins
// publish no automatic heartbeats, so the test decides what IDL hash each peer announces.
//
// The estimator dies two ways: its in-process stand-in stops publishing (and so does the LQR,
// which it drives), or the separate `supervisor_test_peer` process (estimator + LQR answering
// each clock tick) is SIGKILLed. Either way the simulator stand-in keeps ticking `clock`: it waits
// up to a bound for each step's command, then steps on, as a lockstep simulator reporting a
// missing answer does. Steps are counted by those ticks.
#include <gtest/gtest.h>

#include <signal.h>

#include <cmath>
#include <condition_variable>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "ascento/framework/context.hpp"
#include "ascento/framework/node.hpp"
#include "ascento/msg/idl_info.hpp"
#include "ascento/testing/process.hpp"
#include "ascento/topics.hpp"
#include "stand_in.hpp"

namespace fw = ascento::fw;
namespace data = ascento::data;
namespace topics = ascento::topics;
using ascento::testing::bin_path;
using ascento::testing::ChildProcess;
using ascento::testing::source_path;
using ascento::testing::wait_until;

namespace {

class StandIn : public fw::Node {
 public:
  using Node::Node;
};

using ascento::supervisor::stand_in::lqr_torque;
using ascento::supervisor::stand_in::stamp;

class Peers {
 public:
  Peers()
      : ctx_(fw::ContextOptions{.process_name = "supervisor_test",
                                .domain_id = fw::resolve_domain_id()}),
        sim_(ctx_, "sim"),
        estimator_(ctx_, "estimator"),
        lqr_(ctx_, "lqr"),
        rogue_(ctx_, "rogue"),
        good_op_(ctx_, "operator"),
        old_op_(ctx_, "old_operator"),
        observer_(ctx_, "observer"),
        clock_pub_(sim_.create_publisher(topics::kClock)),
        est_pub_(estimator_.create_publisher(topics::kStateEstimate)),
        lqr_pub_(lqr_.create_publisher(topics::kCtrlLqr)),
        rogue_pub_(rogue_.create_publisher(topics::kCtrlLqr)),
        good_op_pub_(good_op_.create_publisher(topics::kOperatorCommand)),
        old_op_pub_(old_op_.create_publisher(topics::kOperatorCommand)),
        old_hb_pub_(old_op_.create_publisher(topics::kHeartbeat)) {
    cmd_sub_ = &observer_.subscribe(topics::kActuatorCommand,
                                    [this](const data::ActuatorCommand& c, const fw::SampleMeta&) {
                                      std::lock_guard<std::mutex> l(mu_);
                                      ++commands_per_stamp_[c.header.stamp_ns];
                                      commands_[c.header.stamp_ns] = c;
                                      last_ = c;
                                      ++received_;
                                      cv_.notify_all();
                                    });
    observer_.subscribe(topics::kRobotMode,
                        [this](const data::RobotMode& r, const fw::SampleMeta&) {
                          std::lock_guard<std::mutex> l(mu_);
                          mode_ = r;
                        });
    observer_.subscribe(topics::kSetpoint, [this](const data::Setpoint& s, const fw::SampleMeta&) {
      std::lock_guard<std::mutex> l(mu_);
      setpoint_ = s;
    });
    for (fw::Node* n : {&sim_, &estimator_, &lqr_, &rogue_, &good_op_, &old_op_, &observer_}) {
      n->activate();
    }
  }

  // Waits until the supervisor listens to every stand-in and its command writer is matched.
  bool matched() {
    return wait_until(
        [&] {
          return clock_pub_.matched_readers() >= 1 && est_pub_.matched_readers() >= 1 &&
                 lqr_pub_.matched_readers() >= 1 && rogue_pub_.matched_readers() >= 1 &&
                 good_op_pub_.matched_readers() >= 1 && old_hb_pub_.matched_readers() >= 1 &&
                 cmd_sub_->matched_writers() >= 1;
        },
        20);
  }

  // The simulator's clock has `n` readers and the supervisor's commands reach the observer.
  bool clock_matched(int n) {
    return wait_until(
        [&] { return clock_pub_.matched_readers() >= n && cmd_sub_->matched_writers() >= 1; }, 20);
  }

  void tick(int k) {
    data::Clock c;
    c.header.stamp_ns = stamp(k);
    c.step = static_cast<std::uint64_t>(k);
    c.mode = data::ClockMode::kLockstep;
    clock_pub_.publish(c);
  }
  void estimate(int k) {
    data::StateEstimate e;
    e.header.stamp_ns = stamp(k);
    e.theta_rad = 0.001 * std::sin(0.01 * k);
    e.h_m = 0.45;
    e.hip_position_rad = {0.3, 0.3};
    e.ground_contact = true;
    e.contact_probability = 1.0;
    est_pub_.publish(e);
  }
  static data::ControlProposal proposal(int k, double tau) {
    data::ControlProposal p;
    p.header.stamp_ns = stamp(k);
    p.controller = data::Controller::kLqr;
    p.active = true;
    p.ownership = data::Own::kBoth;
    p.phase = data::LqrPhase::kBalancing;
    p.targets.wheel_mode = data::WheelMode::kTorque;
    p.targets.wheel_torque_nm = {tau, -tau};
    p.targets.hip_mode = {data::HipMode::kPosition, data::HipMode::kPosition};
    p.targets.hip_position_rad = {0.3, 0.3};
    return p;
  }
  void lqr(int k) {
    auto p = proposal(k, lqr_torque(k));
    lqr_pub_.publish(p);
  }
  // Alternately NaN and out of range (torque far beyond 3.5 Nm, negative hip stiffness).
  void rogue(int k) {
    auto p = proposal(k, 0.0);
    if (k % 2) {
      p.targets.wheel_torque_nm = {std::nan(""), 0.0};
    } else {
      p.targets.wheel_torque_nm = {50.0, -50.0};
      p.targets.hip_kp_nm_rad = {-10.0, -10.0};
    }
    rogue_pub_.publish(p);
  }
  void operator_command(bool old, bool enable, double v,
                        data::Control control = data::Control::kTakeOver) {
    data::OperatorCommand c;
    c.enable = enable;
    c.v_m_s = v;
    c.h_m = 0.45;
    c.control = control;
    (old ? old_op_pub_ : good_op_pub_).publish(c);
  }
  void old_heartbeat() {
    data::Heartbeat hb;
    hb.name = "old_operator";
    hb.state = data::NodeState::kActive;
    hb.idl_hash = ascento::msg::kIdlHash ^ 0x1ULL;
    old_hb_pub_.publish(hb);
  }

  // The command answering step k, waiting up to `timeout_s` of wall time.
  std::optional<data::ActuatorCommand> command(int k, double timeout_s) {
    std::unique_lock<std::mutex> l(mu_);
    const bool got = cv_.wait_for(l, std::chrono::duration<double>(timeout_s),
                                  [&] { return commands_.count(stamp(k)) > 0; });
    if (!got) return std::nullopt;
    return commands_[stamp(k)];
  }
  int commands_for(int k) {
    std::lock_guard<std::mutex> l(mu_);
    auto it = commands_per_stamp_.find(stamp(k));
    return it == commands_per_stamp_.end() ? 0 : it->second;
  }
  // The latest command received, and how many came so far.
  std::pair<data::ActuatorCommand, int> latest() {
    std::lock_guard<std::mutex> l(mu_);
    return {last_, received_};
  }
  data::RobotMode mode() {
    std::lock_guard<std::mutex> l(mu_);
    return mode_;
  }
  data::Setpoint setpoint() {
    std::lock_guard<std::mutex> l(mu_);
    return setpoint_;
  }

 private:
  fw::Context ctx_;
  StandIn sim_, estimator_, lqr_, rogue_, good_op_, old_op_, observer_;
  fw::Publisher<data::Clock>& clock_pub_;
  fw::Publisher<data::StateEstimate>& est_pub_;
  fw::Publisher<data::ControlProposal>& lqr_pub_;
  fw::Publisher<data::ControlProposal>& rogue_pub_;
  fw::Publisher<data::OperatorCommand>& good_op_pub_;
  fw::Publisher<data::OperatorCommand>& old_op_pub_;
  fw::Publisher<data::Heartbeat>& old_hb_pub_;
  fw::Subscription<data::ActuatorCommand>* cmd_sub_ = nullptr;
  std::mutex mu_;
  std::condition_variable cv_;
  std::map<std::int64_t, data::ActuatorCommand> commands_;
  std::map<std::int64_t, int> commands_per_stamp_;
  data::RobotMode mode_;
  data::Setpoint setpoint_;
  data::ActuatorCommand last_;
  int received_ = 0;
};

ChildProcess spawn_supervisor(const std::vector<std::string>& extra) {
  std::vector<std::string> argv = {bin_path("ascento_supervisor"),
                                   "--config",
                                   source_path("config/robot.yaml"),
                                   "--config",
                                   source_path("config/controllers.yaml"),
                                   "-p",
                                   "supervisor.setpoint.enable_on_start=true"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return ChildProcess::spawn(argv);
}

// ActuatorCommand.mode as the supervisor's mode (an integer on the message).
data::Mode mode_of(const data::ActuatorCommand& c) { return static_cast<data::Mode>(c.mode); }

bool is_safe(const data::ActuatorCommand& c) {
  return mode_of(c) == data::Mode::kSafeStop && c.targets.wheel_mode == data::WheelMode::kTorque &&
         c.targets.wheel_torque_nm[0] == 0.0 && c.targets.wheel_torque_nm[1] == 0.0 &&
         c.targets.hip_mode[0] == data::HipMode::kDamping &&
         c.targets.hip_mode[1] == data::HipMode::kDamping;
}

// Steps the simulator on from step k for `steps` steps (0.3 s without an answer each): every
// answer is the safe command, and once one came every later step is answered. Returns the first
// safe step (-1: none); k ends after the last step.
int step_to_safe_state(Peers& peers, int& k, int steps) {
  const int end = k + steps;
  int first_safe = -1;
  for (; k < end; ++k) {
    peers.tick(k);
    const auto c = peers.command(k, 0.3);
    if (c.has_value()) {
      EXPECT_TRUE(is_safe(*c)) << k;
      if (first_safe < 0) first_safe = k;
    } else {
      EXPECT_LT(first_safe, 0) << "a step after the safe state was not answered: " << k;
    }
  }
  return first_safe;
}

}  // namespace

TEST(SupervisorNode, AnswersEachStepWithTheLqrRefusesRogueAndMismatchedPeersAndStopsSafely) {
  Peers peers;
  // The sim-side wait bound below is far shorter than the node's lockstep bound (default 2 s), so
  // the estimator's death is detected by counting clock steps, not by the wall clock.
  auto sup = spawn_supervisor({});
  ASSERT_TRUE(peers.matched()) << sup.stderr_text();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the reader side completes

  // 1. Lockstep with the LQR; a rogue writes NaN / out-of-range ctrl/lqr samples for steps 50-149.
  int k = 0;
  int rogue_sent = 0;
  for (; k <= 200; ++k) {
    peers.tick(k);
    peers.estimate(k);
    if (k >= 50 && k < 150) {
      peers.rogue(k);
      ++rogue_sent;
    }
    peers.lqr(k);
    const auto c = peers.command(k, 5.0);
    ASSERT_TRUE(c.has_value()) << "no command for step " << k << "\n" << sup.stderr_text();
    ASSERT_EQ(mode_of(*c), data::Mode::kBalancing) << k << "\n" << sup.stderr_text();
    ASSERT_EQ(c->targets.wheel_mode, data::WheelMode::kTorque) << k;
    ASSERT_EQ(c->targets.wheel_torque_nm[0], lqr_torque(k)) << k;
    ASSERT_EQ(c->targets.wheel_torque_nm[1], -lqr_torque(k)) << k;
  }
  ASSERT_TRUE(wait_until([&] { return peers.mode().rejected_proposals >= 1; }, 2));
  // robot_mode at 10 Hz of steps: the latest report is step 200's.
  ASSERT_TRUE(wait_until([&] { return peers.mode().header.stamp_ns == stamp(200); }, 2));
  EXPECT_EQ(peers.mode().mode, data::Mode::kBalancing);
  EXPECT_EQ(peers.mode().wheel_owner, data::Controller::kLqr);
  EXPECT_EQ(peers.mode().rejected_proposals, static_cast<std::uint32_t>(rogue_sent));
  EXPECT_EQ(peers.mode().safety_trips, 0u);

  // 2. An operator: the good one drives (its setpoint ramps up), one built from another IDL
  // (its heartbeat says so) is refused: it would disable the robot and reverse it.
  peers.operator_command(false, true, 1.0);
  peers.old_heartbeat();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  peers.operator_command(true, false, -1.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  for (; k <= 300; ++k) {
    peers.tick(k);
    peers.estimate(k);
    peers.lqr(k);
    const auto c = peers.command(k, 5.0);
    ASSERT_TRUE(c.has_value()) << "no command for step " << k << "\n" << sup.stderr_text();
    ASSERT_EQ(mode_of(*c), data::Mode::kBalancing) << k << "\n" << sup.stderr_text();
    ASSERT_EQ(c->targets.wheel_torque_nm[0], lqr_torque(k)) << k;
  }
  ASSERT_TRUE(wait_until([&] { return peers.setpoint().header.stamp_ns == stamp(300); }, 2));
  EXPECT_TRUE(peers.setpoint().enabled);
  EXPECT_NEAR(peers.setpoint().v_m_s, 100 * 1.5e-3, 1e-9);  // 100 steps at 1.5 m/s^2
  EXPECT_NE(sup.stderr_text().find("operator_command from"), std::string::npos);
  EXPECT_NE(sup.stderr_text().find("another IDL"), std::string::npos) << sup.stderr_text();

  // 3. The estimator dies at step 300; the simulator keeps stepping.
  const int killed = k;
  const int first_safe = step_to_safe_state(peers, k, 20);
  ASSERT_GE(first_safe, 0) << sup.stderr_text();
  EXPECT_LE(first_safe - killed, 10);
  ASSERT_TRUE(wait_until([&] { return peers.mode().mode == data::Mode::kSafeStop; }, 2));
  EXPECT_EQ(peers.mode().reason, data::Reason::kEstimateStale);
  EXPECT_EQ(peers.mode().safety_trips, 1u);
  // Never two commands for one step.
  for (int i = 0; i < k; ++i) ASSERT_LE(peers.commands_for(i), 1) << i;

  sup.send_signal(SIGTERM);
  const auto rc = sup.wait_for_exit(10);
  ASSERT_TRUE(rc.has_value());
  EXPECT_EQ(*rc, 0) << sup.stderr_text();
  std::printf("{\"first_safe_step_after_kill\": %d}\n", first_safe - killed);
}

// One operator in control, identified by its DDS participant: another process forging the
// holder's header.source_id is refused; its take-over is heard; when it falls silent, control is
// lost after the staleness time and the robot keeps balancing with the velocity ramped to zero.
TEST(SupervisorNode, OneOperatorInControlIdentifiedByItsDdsParticipant) {
  Peers peers;
  auto sup = spawn_supervisor({});
  ASSERT_TRUE(peers.matched()) << sup.stderr_text();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  int k = 0;
  // Steps paced at most 1 kHz of wall time: a publisher at 100 Hz speaks every ~10 steps, far
  // inside the 250-step staleness time however the machine is loaded.
  auto run_steps = [&](int n, const std::function<void()>& each) {
    for (const int end = k + n; k < end; ++k) {
      peers.tick(k);
      peers.estimate(k);
      peers.lqr(k);
      if (each) each();
      const auto c = peers.command(k, 5.0);
      ASSERT_TRUE(c.has_value()) << "no command for step " << k << "\n" << sup.stderr_text();
      ASSERT_EQ(mode_of(*c), data::Mode::kBalancing) << k << "\n" << sup.stderr_text();
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  };
  // This process's operator takes over and drives forward.
  peers.operator_command(false, true, 1.0, data::Control::kTakeOver);
  run_steps(100, [&] {
    if (k % 10 == 0) peers.operator_command(false, true, 1.0, data::Control::kKeep);
  });
  const std::uint32_t holder = fw::source_id_of("operator");
  ASSERT_TRUE(wait_until([&] { return peers.mode().control_source == holder; }, 2));
  // Another process forges the holder's source_id: refused, counted; the robot drives on.
  const std::string domain = std::to_string(fw::resolve_domain_id());
  auto forger = ChildProcess::spawn(
      {bin_path("ascento-topic"), "pub", "operator_command",
       "{header: {source_id: " + std::to_string(holder) + "}, enable: false, v_m_s: -1.0}",
       "--rate", "100", "--count", "0", "--wait-readers", "1", "--domain", domain});
  ASSERT_TRUE(wait_until([&] { return peers.mode().refused_commands > 0; }, 10))
      << forger.stderr_text() << sup.stderr_text();
  run_steps(100, [&] {
    if (k % 10 == 0) peers.operator_command(false, true, 1.0, data::Control::kKeep);
  });
  ASSERT_TRUE(wait_until([&] { return peers.setpoint().header.stamp_ns == stamp(k - 1); }, 2));
  EXPECT_TRUE(peers.setpoint().enabled);
  EXPECT_GT(peers.setpoint().v_m_s, 0.2);
  EXPECT_EQ(peers.mode().control_source, holder);
  forger.send_signal(SIGINT);
  EXPECT_EQ(forger.wait_for_exit(10), 0);
  // A take-over from that other process (its own source_id) is heard at once.
  const std::string take_over =
      "{header: {source_id: 4660}, enable: true, v_m_s: -0.5, control: 1}";
  auto teleop = ChildProcess::spawn({bin_path("ascento-topic"), "pub", "operator_command",
                                     take_over, "--rate", "100", "--count", "0", "--wait-readers",
                                     "1", "--domain", domain});
  ASSERT_TRUE(wait_until([&] { return peers.mode().control_source == 4660u; }, 10))
      << teleop.stderr_text() << sup.stderr_text();
  run_steps(600, nullptr);
  ASSERT_TRUE(wait_until([&] { return peers.setpoint().header.stamp_ns == stamp(k - 1); }, 2));
  EXPECT_LT(peers.setpoint().v_m_s, -0.4);  // ramped from +0.3 toward -0.5 m/s
  // ... and this process's operator is refused now (robot_mode says so every 100 steps).
  const auto refused = peers.mode().refused_commands;
  peers.operator_command(false, true, 1.0, data::Control::kKeep);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  run_steps(200, nullptr);
  ASSERT_TRUE(wait_until([&] { return peers.mode().refused_commands > refused; }, 5));
  // The holder falls silent: control lost after 250 steps, velocity ramps to zero, balancing.
  teleop.send_signal(SIGINT);
  EXPECT_EQ(teleop.wait_for_exit(10), 0);
  run_steps(1000, nullptr);
  ASSERT_TRUE(wait_until([&] { return peers.setpoint().header.stamp_ns == stamp(k - 1); }, 2));
  EXPECT_EQ(peers.mode().control_source, 0u);
  EXPECT_EQ(peers.mode().mode, data::Mode::kBalancing);
  EXPECT_EQ(peers.mode().safety_trips, 0u);
  EXPECT_EQ(peers.setpoint().v_m_s, 0.0);
  EXPECT_TRUE(peers.setpoint().enabled);
  EXPECT_NE(sup.stderr_text().find("control lost: 0x00001234 silent"), std::string::npos)
      << sup.stderr_text();
  sup.send_signal(SIGTERM);
  EXPECT_EQ(sup.wait_for_exit(10), 0);
}

TEST(SupervisorNode, KilledEstimatorProcessLeadsToTheSafeStateWithinTenSteps) {
  Peers peers;  // here only the simulator's clock and the observer
  auto peer = ChildProcess::spawn({bin_path("supervisor_test_peer")});
  auto sup = spawn_supervisor({});
  ASSERT_TRUE(peers.clock_matched(2)) << sup.stderr_text() << peer.stderr_text();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // peer -> supervisor matching
  int k = 0;
  for (; k < 100; ++k) {
    peers.tick(k);
    const auto c = peers.command(k, 5.0);
    ASSERT_TRUE(c.has_value()) << "step " << k << "\n" << sup.stderr_text() << peer.stderr_text();
    ASSERT_EQ(mode_of(*c), data::Mode::kBalancing) << k;
    ASSERT_EQ(c->targets.wheel_torque_nm[0], lqr_torque(k)) << k;
  }
  peer.send_signal(SIGKILL);
  ASSERT_TRUE(peer.wait_for_exit(5).has_value());
  const int killed = k;
  const int first_safe = step_to_safe_state(peers, k, 15);
  ASSERT_GE(first_safe, 0) << sup.stderr_text();
  EXPECT_LE(first_safe - killed, 10);
  sup.send_signal(SIGTERM);
  const auto rc = sup.wait_for_exit(10);
  ASSERT_TRUE(rc.has_value());
  EXPECT_EQ(*rc, 0) << sup.stderr_text();
}

TEST(SupervisorNode, LockstepWallBoundAnswersAStepWhoseEstimateNeverComes) {
  Peers peers;
  auto sup = spawn_supervisor({"-p", "supervisor.fusion.lockstep_timeout_s=0.5"});
  ASSERT_TRUE(peers.matched()) << sup.stderr_text();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  for (int k = 0; k < 20; ++k) {
    peers.tick(k);
    peers.estimate(k);
    peers.lqr(k);
    ASSERT_TRUE(peers.command(k, 5.0).has_value()) << k << "\n" << sup.stderr_text();
  }
  // A simulator that does not step on without an answer: step 20 waits for its command.
  peers.tick(20);
  EXPECT_FALSE(peers.command(20, 0.2).has_value());  // not before the bound
  const auto c = peers.command(20, 5.0);
  ASSERT_TRUE(c.has_value()) << sup.stderr_text();
  EXPECT_TRUE(is_safe(*c));
  sup.send_signal(SIGTERM);
  EXPECT_TRUE(sup.wait_for_exit(10).has_value());
}

TEST(SupervisorNode, RealTimeSilentEstimatorLeadsToTheSafeStateOnTheWallClock) {
  // No clock topic: real time, the node's timer bounds the silence (0.2 s here, so that a stall
  // of this loaded machine between two stand-in steps is not taken for a dead estimator).
  Peers peers;
  auto sup = spawn_supervisor({"-p", "supervisor.fusion.realtime_timeout_s=0.2"});
  ASSERT_TRUE(peers.matched()) << sup.stderr_text();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  for (int k = 0; k < 50; ++k) {
    peers.estimate(k);
    peers.lqr(k);
    const auto c = peers.command(k, 5.0);
    ASSERT_TRUE(c.has_value()) << k << "\n" << sup.stderr_text();
    ASSERT_EQ(mode_of(*c), data::Mode::kBalancing) << k;
  }
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(wait_until([&] { return mode_of(peers.latest().first) == data::Mode::kSafeStop; }, 2))
      << sup.stderr_text();
  const double waited_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(is_safe(peers.latest().first));
  EXPECT_GT(peers.latest().first.header.stamp_ns, stamp(49));  // stamped with the node's clock
  // The safe command is repeated while the estimator stays silent.
  const int n = peers.latest().second;
  EXPECT_TRUE(wait_until([&] { return peers.latest().second >= n + 3; }, 2));
  ASSERT_TRUE(wait_until([&] { return peers.mode().mode == data::Mode::kSafeStop; }, 2));
  EXPECT_EQ(peers.mode().reason, data::Reason::kEstimateStale);
  std::printf("{\"realtime_silence_to_safe_s\": %.3f}\n", waited_s);
  sup.send_signal(SIGTERM);
  EXPECT_TRUE(sup.wait_for_exit(10).has_value());
}

TEST(SupervisorNode, BadParameterStopsBeforeStartingWithFileLineAndKey) {
  auto sup = spawn_supervisor({"-p", "supervisor.setpoint.v_max_m_s=9"});
  const auto rc = sup.wait_for_exit(20);
  ASSERT_TRUE(rc.has_value());
  EXPECT_EQ(*rc, 2);
  EXPECT_NE(sup.stderr_text().find("v_max_m_s"), std::string::npos) << sup.stderr_text();
}
