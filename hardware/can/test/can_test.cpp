// The fake bus behaves like a bus where the cores depend on it.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <system_error>

#include "ascento/hardware/can/fake_bus.hpp"
#include "ascento/hardware/can/socketcan_bus.hpp"
#include "ascento/hardware/command_watchdog.hpp"
#include "ascento/hardware/supply_monitor.hpp"

namespace {

using namespace ascento::hardware::can;

TEST(FakeBus, DeliversToOthersNotToSender) {
  FakeBus bus;
  auto& a = bus.add_endpoint();
  auto& b = bus.add_endpoint();
  auto& c = bus.add_endpoint();
  bus.set_time(42);
  ASSERT_TRUE(a.send(make_frame(0x123, {1, 2, 3})));
  StampedFrame f;
  EXPECT_FALSE(a.receive(f));
  ASSERT_TRUE(b.receive(f));
  EXPECT_EQ(f.frame, make_frame(0x123, {1, 2, 3}));
  EXPECT_EQ(f.stamp_ns, 42);
  ASSERT_TRUE(c.receive(f));
  EXPECT_FALSE(c.receive(f));
  ASSERT_EQ(bus.log().size(), 1u);
  EXPECT_EQ(bus.log()[0].sender, 0);
}

TEST(FakeBus, BusOffRefusesAndDropLosesSilently) {
  FakeBus bus;
  auto& a = bus.add_endpoint();
  auto& b = bus.add_endpoint();
  bus.set_state(BusState::kBusOff);
  EXPECT_FALSE(a.send(make_frame(1, {})));
  EXPECT_EQ(a.state(), BusState::kBusOff);
  bus.set_state(BusState::kErrorActive);
  bus.drop_next(1);
  EXPECT_TRUE(a.send(make_frame(2, {})));
  EXPECT_TRUE(a.send(make_frame(3, {})));
  StampedFrame f;
  ASSERT_TRUE(b.receive(f));
  EXPECT_EQ(f.frame.id, 3u);
  EXPECT_FALSE(b.receive(f));
}

TEST(FrameQueue, BoundedWithoutAllocation) {
  FrameQueue<2> q;
  EXPECT_TRUE(q.push(make_frame(1, {})));
  EXPECT_TRUE(q.push(make_frame(2, {})));
  EXPECT_FALSE(q.push(make_frame(3, {})));
  EXPECT_EQ(q.size(), 2u);
  EXPECT_EQ(q.overflows(), 1u);
  EXPECT_EQ(make_frame(7, {1, 2, 3, 4, 5, 6, 7, 8, 9}).len, 8);
}

struct Counting {
  int frames = 0;
  void on_frame(const StampedFrame&) { ++frames; }
};

TEST(Bus, DrainHandsEveryFrameToTheDriver) {
  FakeBus bus;
  auto& a = bus.add_endpoint();
  auto& b = bus.add_endpoint();
  for (int i = 0; i < 5; ++i) a.send(make_frame(0x100 + i, {}));
  Counting c;
  EXPECT_EQ(drain(b, c), 5);
  EXPECT_EQ(c.frames, 5);
  EXPECT_EQ(drain(b, c), 0);
}

TEST(SocketCanBus, MissingInterfaceIsNamedInTheError) {
  // On this machine's kernel (no CAN) socket() fails; on the robot the interface is missing.
  // Either way, a configuration-time error that names the interface.
  try {
    SocketCanBus bus("can_nosuch7");
    FAIL() << "opened a non-existent interface";
  } catch (const std::system_error& e) {
    EXPECT_NE(std::string(e.what()).find("can_nosuch7"), std::string::npos) << e.what();
  }
  EXPECT_THROW(SocketCanBus("an_interface_name_too_long"), std::system_error);
}

// ---- stale commands: the watchdog both CAN drivers use ----

TEST(CommandWatchdog, StaleBeforeTheFirstCommandAndAfterTheTimeoutTrippingOnce) {
  ascento::hardware::CommandWatchdog w;
  constexpr std::int64_t kTimeout = 20'000'000;
  EXPECT_TRUE(w.active());
  EXPECT_FALSE(w.check(0, kTimeout));  // nothing accepted yet: stale, but not a trip
  EXPECT_FALSE(w.tripped());
  w.accept(1'000'000);
  EXPECT_TRUE(w.check(1'000'000 + kTimeout, kTimeout));  // fresh up to the timeout itself
  EXPECT_FALSE(w.active());
  EXPECT_FALSE(w.check(1'000'001 + kTimeout, kTimeout));
  EXPECT_TRUE(w.tripped());  // the check at which it went stale
  EXPECT_TRUE(w.active());
  EXPECT_FALSE(w.check(2'000'000 + kTimeout, kTimeout));
  EXPECT_FALSE(w.tripped());  // still stale: no second trip
  w.accept(50'000'000);
  EXPECT_TRUE(w.check(50'000'000, kTimeout));
  EXPECT_FALSE(w.active());
}

}  // namespace

// ---- low battery: the supply monitor both CAN drivers use ----

namespace supply_test {

using ascento::hardware::supply_limits_error;
using ascento::hardware::SupplyLimits;
using ascento::hardware::SupplyMonitor;

constexpr std::int64_t kS = 1'000'000'000;
constexpr std::int64_t kReadingNs = 100'000'000;  // the drives report the supply at 10 Hz

SupplyLimits limits() {
  SupplyLimits l;
  l.low_v = 39.6;
  l.low_time_ns = 2 * kS;
  l.clear_v = 45.6;
  l.clear_time_ns = 5 * kS;
  return l;
}

// Feeds both channels at 10 Hz from `t` for `duration`; returns the time after.
std::int64_t feed(SupplyMonitor& m, std::int64_t t, std::int64_t duration, double left,
                  double right) {
  for (const std::int64_t end = t + duration; t < end; t += kReadingNs) {
    m.add(0, left, t);
    m.add(1, right, t);
  }
  return t;
}

TEST(SupplyMonitor, RequestsAfterTheConfiguredTimeBelowTheThresholdWithAReason) {
  SupplyMonitor m(limits(), "wheel");
  std::int64_t t = feed(m, 0, 10 * kS, 44.4, 44.4);
  EXPECT_FALSE(m.requested());
  EXPECT_STREQ(m.reason(), "");
  // The right pack sags to 38.9 V: readings at t .. t + 1.9 s are not yet 2 s of it.
  t = feed(m, t, 2 * kS, 44.4, 38.9);
  EXPECT_FALSE(m.requested()) << "1.9 s below the threshold is not 2 s";
  EXPECT_TRUE(m.add(1, 38.9, t)) << "the reading 2.0 s after the first low one raises it";
  EXPECT_TRUE(m.requested());
  EXPECT_STREQ(m.reason(), "wheel supply 38.9 V below 39.6 V for 2.0 s (right)");
  EXPECT_LT(std::string(m.reason()).size(), SupplyMonitor::kReasonSize);
}

TEST(SupplyMonitor, SagsShorterThanTheTimeNeverRequest) {
  // A jump draws the peak current of four motors: the pack sags for a fraction of a second.
  SupplyMonitor m(limits(), "wheel");
  std::int64_t t = 0;
  for (int k = 0; k < 20; ++k) {
    t = feed(m, t, 1'500'000'000, 36.0, 37.0);  // 1.5 s sag on both
    t = feed(m, t, kReadingNs, 42.0, 42.0);     // one reading above the threshold resets it
  }
  EXPECT_FALSE(m.requested());
}

TEST(SupplyMonitor, ClearsOnlyWhenBothChannelsStayAboveTheClearThresholdForTheClearTime) {
  SupplyMonitor m(limits(), "hip");
  std::int64_t t = feed(m, 0, 2100'000'000, 39.0, 44.0);
  ASSERT_TRUE(m.requested());
  EXPECT_STREQ(m.reason(), "hip supply 39.0 V below 39.6 V for 2.0 s (left)");
  // Sat down, load gone: the pack recovers to its rest voltage, between the thresholds.
  t = feed(m, t, 60 * kS, 43.0, 43.5);
  EXPECT_TRUE(m.requested()) << "a recovered rest voltage below clear_v must not clear";
  // Only one channel above clear_v (the other drive does not report it): still held.
  t = feed(m, t, 10 * kS, 46.0, 45.5);
  EXPECT_TRUE(m.requested());
  // Both above for 4.9 s, one dip, then 4.9 s again: never 5 s on both.
  t = feed(m, t, 4900'000'000, 46.0, 46.0);
  EXPECT_TRUE(m.requested());
  t = feed(m, t, kReadingNs, 46.0, 45.0);
  t = feed(m, t, 4900'000'000, 46.0, 46.0);
  EXPECT_TRUE(m.requested());
  t = feed(m, t, 200'000'000, 46.0, 46.0);
  EXPECT_FALSE(m.requested()) << "both channels at or above 45.6 V for 5 s clear it";
  EXPECT_STREQ(m.reason(), "");
  // And it can be raised again.
  feed(m, t, 2100'000'000, 46.0, 39.0);
  EXPECT_TRUE(m.requested());
}

TEST(SupplyMonitor, IgnoresNonFiniteReadingsAndUnknownChannels) {
  SupplyMonitor m(limits(), "wheel");
  for (std::int64_t t = 0; t < 5 * kS; t += kReadingNs) {
    EXPECT_FALSE(m.add(0, std::nan(""), t));
    EXPECT_FALSE(m.add(1, -std::numeric_limits<double>::infinity(), t));
    EXPECT_FALSE(m.add(2, 10.0, t));
    EXPECT_FALSE(m.add(-1, 10.0, t));
  }
  EXPECT_FALSE(m.requested());
}

TEST(SupplyMonitor, LimitsWithoutHysteresisAreNamed) {
  EXPECT_STREQ(supply_limits_error(limits()), "");
  SupplyLimits l = limits();
  l.clear_v = l.low_v;
  EXPECT_NE(std::string(supply_limits_error(l)).find("low_voltage_clear_v"), std::string::npos);
  l = limits();
  l.low_v = -1;
  EXPECT_NE(std::string(supply_limits_error(l)).find("low_voltage_v"), std::string::npos);
  l = limits();
  l.low_time_ns = -1;
  EXPECT_STRNE(supply_limits_error(l), "");
}

}  // namespace supply_test
