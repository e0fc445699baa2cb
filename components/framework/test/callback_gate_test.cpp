// The callback gate (callback_gate.hpp): every callback of a process runs under it, a DDS
// listener never waits for it, and two threads publishing into each other's nodes of one
// process do not deadlock (they did with a mutex per node: console_browser_test, under load).
#include "ascento/framework/callback_gate.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "ascento/framework/context.hpp"
#include "ascento/framework/node.hpp"
#include "ascento/testing/process.hpp"

namespace fw = ascento::fw;
namespace data = ascento::data;
namespace topics = ascento::topics;
using ascento::testing::wait_until;
using namespace std::chrono_literals;

namespace {

class Counting final : public fw::CallbackGate::Deferred {
 public:
  std::atomic<int> runs{0};
  std::thread::id last_thread;
  void run_deferred() override {
    last_thread = std::this_thread::get_id();
    ++runs;
  }
};

// A one-shot flag another thread waits for (no timing in the outcome: the wait's bound only
// turns a deadlock into a failure instead of a hang).
class Latch {
 public:
  void set() {
    std::lock_guard<std::mutex> l(m_);
    set_ = true;
    cv_.notify_all();
  }
  bool wait() {
    std::unique_lock<std::mutex> l(m_);
    return cv_.wait_for(l, 30s, [&] { return set_; });
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  bool set_ = false;
};

TEST(CallbackGate, RunsAtOnceWhenFreeOrHeldByThisThread) {
  fw::CallbackGate gate;
  Counting work;
  gate.run_or_defer(work);
  EXPECT_EQ(work.runs.load(), 1);
  {
    std::scoped_lock l(gate);
    gate.run_or_defer(work);  // the holder itself: inline, as an intra-process delivery
    EXPECT_EQ(work.runs.load(), 2);
  }
  EXPECT_EQ(gate.deferred_runs(), 0u);
}

TEST(CallbackGate, WorkOfAnotherThreadRunsOnceOnTheHoldersThreadBeforeItLetsGo) {
  fw::CallbackGate gate;
  Counting work;
  gate.lock();
  std::thread other([&] {
    gate.run_or_defer(work);  // returns at once: the gate is held
    gate.run_or_defer(work);  // queued already: the same work, once
  });
  other.join();
  EXPECT_EQ(work.runs.load(), 0) << "nothing may run beside the holder";
  gate.unlock();
  EXPECT_EQ(work.runs.load(), 1);
  EXPECT_EQ(work.last_thread, std::this_thread::get_id());
  EXPECT_EQ(gate.deferred_runs(), 1u);
}

TEST(CallbackGate, ForgottenWorkDoesNotRun) {
  fw::CallbackGate gate;
  Counting work;
  gate.lock();
  std::thread other([&] { gate.run_or_defer(work); });
  other.join();
  gate.forget(work);
  gate.unlock();
  EXPECT_EQ(work.runs.load(), 0);
}

// Two nodes of one process, each publishing from its callback into the other's: A hears
// operator_command and publishes robot_mode to B; B hears maneuver_status and publishes
// jump_params to A. Thread 1 is inside A's callback while thread 2 delivers into B: with a mutex
// per node, B's callback ran on thread 2 and then waited for A's mutex while thread 1 waited for
// thread 2. With the gate, thread 2's delivery is left to thread 1, which runs it before it lets
// the gate go.
TEST(CallbackGate, NodesOfOneProcessPublishingIntoEachOtherFromTwoThreadsDoNotDeadlock) {
  fw::Context ctx(fw::ContextOptions{.process_name = "gate", .domain_id = fw::resolve_domain_id()});
  // Which thread is inside a callback (nested ones on the same thread are intra-process
  // deliveries); another thread inside at the same time would be a second callback beside it.
  std::mutex inside_mutex;
  std::thread::id inside_thread;
  int inside_depth = 0;
  bool concurrent = false;
  auto enter = [&] {
    std::lock_guard<std::mutex> l(inside_mutex);
    if (inside_depth > 0 && inside_thread != std::this_thread::get_id()) concurrent = true;
    inside_thread = std::this_thread::get_id();
    ++inside_depth;
  };
  auto leave = [&] {
    std::lock_guard<std::mutex> l(inside_mutex);
    --inside_depth;
  };
  fw::Node a(ctx, "gate_a"), b(ctx, "gate_b");
  Latch thread1_inside_a, thread2_published;
  std::atomic<int> a_commands{0}, a_params{0}, b_modes{0}, b_status{0};
  std::thread::id b_status_thread;
  auto& mode_pub = a.create_publisher(topics::kRobotMode);
  auto& params_pub = b.create_publisher(topics::kJumpParams);
  a.subscribe(topics::kOperatorCommand, [&](const data::OperatorCommand&, const fw::SampleMeta&) {
    enter();
    ++a_commands;
    thread1_inside_a.set();
    EXPECT_TRUE(thread2_published.wait()) << "thread 2 could not deliver: deadlocked";
    data::RobotMode m{};
    mode_pub.publish(m);
    leave();
  });
  a.subscribe(topics::kJumpParams, [&](const data::JumpParams&, const fw::SampleMeta&) {
    enter();
    ++a_params;
    leave();
  });
  b.subscribe(topics::kRobotMode, [&](const data::RobotMode&, const fw::SampleMeta&) {
    enter();
    ++b_modes;
    leave();
  });
  b.subscribe(topics::kManeuverStatus, [&](const data::ManeuverStatus&, const fw::SampleMeta&) {
    enter();
    ++b_status;
    b_status_thread = std::this_thread::get_id();
    data::JumpParams p{};
    params_pub.publish(p);
    leave();
  });
  fw::Node source1(ctx, "gate_src1"), source2(ctx, "gate_src2");
  auto& command_pub = source1.create_publisher(topics::kOperatorCommand);
  auto& status_pub = source2.create_publisher(topics::kManeuverStatus);
  a.activate();
  b.activate();
  source1.activate();
  source2.activate();
  ASSERT_TRUE(wait_until(
      [&] { return command_pub.matched_readers() >= 1 && status_pub.matched_readers() >= 1; }, 30));

  std::thread::id thread1_id;
  std::thread thread1([&] {
    thread1_id = std::this_thread::get_id();
    data::OperatorCommand c{};
    command_pub.publish(c);  // into A's callback, on this thread; it waits there for thread 2
  });
  std::thread thread2([&] {
    ASSERT_TRUE(thread1_inside_a.wait());
    data::ManeuverStatus s{};
    status_pub.publish(s);  // into B while thread 1 holds the gate: left to thread 1
    thread2_published.set();
  });
  thread2.join();
  thread1.join();

  EXPECT_EQ(a_commands.load(), 1);
  EXPECT_EQ(b_modes.load(), 1);
  EXPECT_EQ(b_status.load(), 1);
  EXPECT_EQ(a_params.load(), 1);
  EXPECT_EQ(b_status_thread, thread1_id) << "the deferred delivery runs on the gate's holder";
  EXPECT_FALSE(concurrent) << "two callbacks of one process ran at once";
  EXPECT_GE(ctx.callback_gate().deferred_runs(), 1u);
  for (fw::Node* n : {&a, &b, &source1, &source2}) n->shutdown();
}

}  // namespace
