// The fake bus behaves like a bus where the cores depend on it.
#include <gtest/gtest.h>

#include <system_error>

#include "ascento/hardware/can/fake_bus.hpp"
#include "ascento/hardware/can/socketcan_bus.hpp"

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

}  // namespace
