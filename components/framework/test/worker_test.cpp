// Workers and wall timers (worker.hpp, Node::start_worker / start_wall_timer): they stop when
// asked, and nothing a node's worker does comes after its on_shutdown().
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "ascento/framework/context.hpp"
#include "ascento/framework/node.hpp"
#include "ascento/testing/process.hpp"

namespace fw = ascento::fw;
using ascento::testing::wait_until;
using namespace std::chrono_literals;

namespace {

TEST(Worker, WaitEndsAtOnceOnceAStopIsRequested) {
  std::atomic<int> rounds{0};
  fw::Worker w("loop", [&](fw::Worker& self) {
    while (self.wait_for(1ms)) ++rounds;
  });
  ASSERT_TRUE(wait_until([&] { return rounds.load() > 3; }, 30));
  w.stop();  // joins: the body has returned
  const int after = rounds.load();
  EXPECT_TRUE(w.stop_requested());
  EXPECT_FALSE(w.wait_for(1h)) << "a stopped worker's wait must not block";
  w.stop();  // idempotent
  EXPECT_EQ(rounds.load(), after);
}

// A node whose wall timer counts ticks under the callback gate and whose on_shutdown() notes
// the count it leaves with.
class TimerNode : public fw::Node {
 public:
  using Node::Node;
  std::atomic<int> ticks{0};
  int ticks_at_shutdown = -1;
  std::atomic<bool> tick_beside_callback{false};  // written by the timer, read by the test

 protected:
  void on_activate() override {
    start_wall_timer("tick", 1ms, [this] {
      // Under the callback gate: a second thread cannot hold it now.
      if (in_callback_) tick_beside_callback = true;
      ++ticks;
    });
  }
  void on_shutdown() override { ticks_at_shutdown = ticks.load(); }

 public:
  void pretend_callback() {
    std::scoped_lock l(callback_mutex());
    in_callback_ = true;
    std::this_thread::sleep_for(5ms);
    in_callback_ = false;
  }

 private:
  bool in_callback_ = false;
};

TEST(NodeWallTimer, NoTickBesideACallbackAndNoneAfterOnShutdown) {
  fw::Context ctx(
      fw::ContextOptions{.process_name = "timer", .domain_id = fw::resolve_domain_id()});
  TimerNode node(ctx, "timer_node");
  node.activate();
  ASSERT_TRUE(wait_until([&] { return node.ticks.load() > 3; }, 30));
  for (int i = 0; i < 20; ++i) node.pretend_callback();
  EXPECT_FALSE(node.tick_beside_callback.load());
  node.shutdown();
  EXPECT_GT(node.ticks_at_shutdown, 0);
  EXPECT_EQ(node.ticks.load(), node.ticks_at_shutdown);
}

}  // namespace
