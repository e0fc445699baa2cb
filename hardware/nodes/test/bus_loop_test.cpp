// The CAN nodes' bus loop (run_bus_loop + BusCycle, the code the wheel_driver and hip_driver
// threads run) on its own thread in real time, against the EPOS4 and hip emulators on a fake bus.
// The fake bus's wait function plays the devices' side: it answers what the host sent, stamped
// with the monotonic clock, then sleeps. Commands are offered from the test thread, as the DDS
// callback does.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <thread>
#include <vector>

#include "ascento/hardware/can/fake_bus.hpp"
#include "ascento/hardware/hips/hip_driver.hpp"
#include "ascento/hardware/hips/hip_emulator.hpp"
#include "ascento/hardware/nodes/bringup_retry.hpp"
#include "ascento/hardware/nodes/bus_loop.hpp"
#include "ascento/hardware/wheels/epos4_driver.hpp"
#include "ascento/hardware/wheels/epos4_emulator.hpp"

namespace can = ascento::hardware::can;
namespace wheels = ascento::hardware::wheels;
namespace hips = ascento::hardware::hips;
namespace nodes = ascento::hardware::nodes;
namespace data = ascento::data;

namespace {

constexpr std::int64_t kMs = 1'000'000;

template <class F>
bool wait_for(F pred, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return pred();
}

// Stops and joins the loop thread when a test ends early (a failed ASSERT).
struct StopOnExit {
  std::atomic<bool>& stop;
  std::thread& thread;
  ~StopOnExit() {
    stop = true;
    if (thread.joinable()) thread.join();
  }
};

// The device side of the fake bus: emulators of type E, pumped from the loop's wait function.
template <class E>
struct Devices {
  can::FakeBus bus;
  can::FakeBus::Endpoint& host = bus.add_endpoint();
  can::FakeBus::Endpoint& dev = bus.add_endpoint();
  std::vector<E> emu;
  std::mutex mutex;  // guards emu against the test thread's reads

  template <class OnFrame>
  void pump(OnFrame on_frame, std::int64_t timeout_ns) {
    {
      std::lock_guard<std::mutex> l(mutex);
      const std::int64_t now = nodes::monotonic_now_ns();
      bus.set_time(now);
      can::OutQueue q;
      can::StampedFrame f;
      while (dev.receive(f)) {
        for (auto& e : emu) on_frame(e, f.frame, now, q);
      }
      for (auto& e : emu) e.poll(now, q);
      can::send_all(dev, q);
      bus.set_time(nodes::monotonic_now_ns());
    }
    const std::int64_t sleep_ns = timeout_ns < 300'000 ? timeout_ns : 300'000;
    std::this_thread::sleep_for(std::chrono::nanoseconds(sleep_ns));
  }
};

wheels::Epos4Config wheel_config() {
  wheels::Epos4Config c;
  c.node_id = {1, 2};
  c.product_code = 0x65520000;
  // A shared 2-core test machine stalls threads for tens of ms: the robot's 10 ms PDO timeout
  // would call that a dead drive. The loop, not the timeouts, is under test here.
  c.pdo_timeout_ns = 300 * kMs;
  c.heartbeat_timeout_ns = 1000 * kMs;
  c.command_timeout_ns = 20 * kMs;
  return c;
}

// Two hip emulators on the fake bus and the hip driver core with its bus cycle, as the hip node
// runs them (feedback frames 0x181, 0x182 complete a sample); run() starts the loop's thread,
// which the destructor stops and joins. Whatever the callbacks use must outlive the rig.
struct HipRig {
  HipRig(const hips::HipConfig& c, bool silent) : driver(c, protocol), cycle(driver, kMs, ids()) {
    for (std::uint8_t id : {1, 2}) {
      hips::HipEmulatorConfig e;
      e.actuator_id = id;
      d.emu.emplace_back(e);
      d.emu.back().set_silent(silent);
    }
  }
  ~HipRig() { stop_loop(); }

  template <class OnSample, class OnCycle>
  void run(OnSample on_sample, OnCycle on_cycle) {
    loop = std::thread([this, on_sample, on_cycle] {
      nodes::run_bus_loop(
          d.host, cycle, mutex, [&] { return stop.load(); },
          [this](can::FakeBus::Endpoint&, std::int64_t t) {
            d.pump([](hips::HipEmulator& e, const can::Frame& f, std::int64_t,
                      can::OutQueue& q) { e.on_frame(f, q); },
                   t);
          },
          on_sample, on_cycle);
    });
  }
  void stop_loop() {
    stop = true;
    if (loop.joinable()) loop.join();
  }
  hips::HipPhase phase() {
    std::lock_guard<std::mutex> l(mutex);
    return driver.phase();
  }

  static nodes::SampleIds ids() {
    nodes::SampleIds ids;
    for (std::uint32_t id : {0x181u, 0x182u}) ids.id[ids.count++] = id;
    return ids;
  }

  Devices<hips::HipEmulator> d;
  hips::SeaCanProtocol protocol;
  hips::HipDriver driver;
  nodes::BusCycle<hips::HipDriver> cycle;
  std::mutex mutex;  // guards driver, as the node's
  std::atomic<bool> stop{false};
  std::thread loop;
};

}  // namespace

TEST(BusLoop, WheelDriverRunsBringUpCommandsWatchdogAndShutdownOnItsThread) {
  Devices<wheels::Epos4Emulator> d;
  for (std::uint8_t id : {1, 2}) {
    wheels::Epos4EmulatorConfig e;
    e.node_id = id;
    e.product_code = 0x65520102;
    e.rated_torque_mnm = 1000;
    d.emu.emplace_back(e);
  }
  {
    can::OutQueue q;
    d.bus.set_time(nodes::monotonic_now_ns());
    for (auto& e : d.emu) e.power_on(nodes::monotonic_now_ns(), q);
    can::send_all(d.dev, q);
  }
  wheels::Epos4Driver driver(wheel_config());
  nodes::SampleIds ids;
  for (std::uint32_t id : {0x181u, 0x281u, 0x182u, 0x282u}) ids.id[ids.count++] = id;
  nodes::BusCycle<wheels::Epos4Driver> cycle(driver, kMs, ids);
  std::mutex mutex;
  std::atomic<bool> stop{false};
  std::atomic<int> samples{0}, cycles{0}, bad_stamps{0};
  std::int64_t last_stamp = 0;  // loop thread only

  std::thread loop([&] {
    nodes::run_bus_loop(
        d.host, cycle, mutex, [&] { return stop.load(); },
        [&](can::FakeBus::Endpoint&, std::int64_t t) {
          d.pump([](wheels::Epos4Emulator& e, const can::Frame& f, std::int64_t now,
                    can::OutQueue& q) { e.on_frame(f, now, q); },
                 t);
        },
        [&](const data::WheelState& s, std::int64_t now) {
          // Stamped at reception of the TPDOs: after the last one and never twice the same.
          if (s.header.stamp_ns <= last_stamp || s.header.stamp_ns > now) ++bad_stamps;
          last_stamp = s.header.stamp_ns;
          ++samples;
        },
        [&](std::int64_t) { ++cycles; });
  });
  StopOnExit guard{stop, loop};

  auto phase = [&] {
    std::lock_guard<std::mutex> l(mutex);
    return driver.phase();
  };
  ASSERT_TRUE(wait_for([&] { return phase() == wheels::Phase::kOperational; }, 10))
      << wheels::to_string(phase()) << ": " << driver.error();

  // Commands at ~500 Hz for 300 ms, as the DDS callback would offer them.
  data::ActuatorTargets cmd;
  cmd.wheel_mode = data::WheelMode::kTorque;
  cmd.wheel_torque_nm = {1.0, 0.5};
  const int samples0 = samples.load(), cycles0 = cycles.load();
  for (int i = 0; i < 150; ++i) {
    {
      std::lock_guard<std::mutex> l(mutex);
      ASSERT_TRUE(driver.set_command(cmd, nodes::monotonic_now_ns()));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  {
    std::lock_guard<std::mutex> l(d.mutex);
    // Rated torque 1 Nm; the right motor is mounted mirrored.
    EXPECT_EQ(d.emu[0].target_torque_permille(), 1000);
    EXPECT_EQ(d.emu[1].target_torque_permille(), -500);
  }
  const int dc = cycles.load() - cycles0, ds = samples.load() - samples0;
  EXPECT_GT(dc, 150) << "the loop ran too few cycles in 300 ms";
  // One complete sample per cycle (a sample can miss a cycle when the machine stalls the thread).
  EXPECT_GE(ds, dc * 8 / 10) << ds << " samples in " << dc << " cycles";
  EXPECT_LE(ds, dc + 1);
  EXPECT_EQ(bad_stamps.load(), 0);

  // A non-finite command is refused and changes nothing on the bus.
  data::ActuatorTargets nan_cmd = cmd;
  nan_cmd.wheel_torque_nm[1] = std::nan("");
  {
    std::lock_guard<std::mutex> l(mutex);
    EXPECT_FALSE(driver.set_command(nan_cmd, nodes::monotonic_now_ns()));
  }
  // No command: the watchdog zeroes the torque.
  ASSERT_TRUE(wait_for(
      [&] {
        std::lock_guard<std::mutex> l(d.mutex);
        return d.emu[0].target_torque_permille() == 0 && d.emu[1].target_torque_permille() == 0;
      },
      2));
  {
    std::lock_guard<std::mutex> l(mutex);
    EXPECT_TRUE(driver.watchdog_active());
  }

  stop = true;
  loop.join();
  // Shutdown from the loop: controlword 0x06 on both drives, then NMT enter pre-operational.
  const auto& log = d.bus.log();
  ASSERT_GE(log.size(), 4u);
  bool cw6[2] = {false, false};
  for (std::size_t i = log.size() >= 8 ? log.size() - 8 : 0; i < log.size(); ++i) {
    const auto& f = log[i].frame;
    if (log[i].sender == 0 && (f.id == 0x201 || f.id == 0x202) && f.data[0] == 0x06 &&
        f.data[1] == 0x00 && f.data[2] == 0 && f.data[3] == 0)
      cw6[f.id - 0x201] = true;
  }
  EXPECT_TRUE(cw6[0] && cw6[1]);
  EXPECT_EQ(log.back().frame.id, 0x000u);
  EXPECT_EQ(log.back().frame.data[0], 0x80) << "last frame is not NMT enter pre-operational";
  std::printf("{\"cycles\": %llu, \"samples\": %llu, \"overruns\": %llu}\n",
              static_cast<unsigned long long>(cycle.cycles()),
              static_cast<unsigned long long>(cycle.samples()),
              static_cast<unsigned long long>(cycle.overruns()));
}

TEST(BusLoop, HipDriverZeroesThenTracksAndIsDampedWithoutCommands) {
  std::atomic<int> samples{0};
  hips::HipConfig c;
  c.feedback_timeout_ns = 300 * kMs;  // see wheel_config()
  HipRig rig(c, false);
  rig.run([&](const data::HipState&, std::int64_t) { ++samples; }, [](std::int64_t) {});
  // End-stop zeroing (about 1.2 s of simulated motion) before anything else.
  ASSERT_TRUE(wait_for([&] { return rig.phase() == hips::HipPhase::kReady; }, 15))
      << hips::to_string(rig.phase()) << ": " << rig.driver.error();
  {
    std::lock_guard<std::mutex> l(rig.mutex);
    EXPECT_TRUE(rig.driver.zeroed());
  }
  data::ActuatorTargets cmd;
  cmd.hip_mode = {data::HipMode::kPosition, data::HipMode::kPosition};
  cmd.hip_position_rad = {0.5, 0.5};
  bool tracked = false;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (!tracked && std::chrono::steady_clock::now() < end) {
    {
      std::lock_guard<std::mutex> l(rig.mutex);
      ASSERT_TRUE(rig.driver.set_command(cmd, nodes::monotonic_now_ns()));
      const auto& s = rig.driver.state();
      tracked =
          std::abs(s.position_rad[0] - 0.5) < 0.05 && std::abs(s.position_rad[1] - 0.5) < 0.05;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  EXPECT_TRUE(tracked) << "hips did not reach 0.5 rad";
  EXPECT_GT(samples.load(), 100);
  // Commands stop: damping, and the watchdog says so.
  ASSERT_TRUE(wait_for(
      [&] {
        std::lock_guard<std::mutex> l(rig.d.mutex);
        return rig.d.emu[0].mode() == data::HipMode::kDamping &&
               rig.d.emu[1].mode() == data::HipMode::kDamping;
      },
      2));
  rig.stop_loop();
  // Shutdown from the loop: damping, then disabled.
  std::lock_guard<std::mutex> l(rig.d.mutex);
  can::OutQueue q;
  can::StampedFrame f;
  while (rig.d.dev.receive(f)) {
    for (auto& e : rig.d.emu) e.on_frame(f.frame, q);
  }
  EXPECT_EQ(rig.d.emu[0].state(), hips::ActuatorState::kDisabled);
  EXPECT_EQ(rig.d.emu[1].state(), hips::ActuatorState::kDisabled);
}

TEST(BringupRetry, RetriesAFailedBringUpWithADoublingDelayAndResetsOnceRunning) {
  nodes::BringupRetry r(100, 350);
  EXPECT_FALSE(r.update(false, false, 0)) << "nothing failed";
  EXPECT_FALSE(r.update(true, false, 1000)) << "failure seen: scheduled, not yet due";
  EXPECT_FALSE(r.update(true, false, 1099));
  EXPECT_TRUE(r.update(true, false, 1100));
  EXPECT_EQ(r.attempts(), 1);
  EXPECT_EQ(r.next_delay_ns(), 200);
  // Failed again: twice the delay, then capped.
  EXPECT_FALSE(r.update(true, false, 1200));
  EXPECT_FALSE(r.update(true, false, 1399));
  EXPECT_TRUE(r.update(true, false, 1400));
  EXPECT_FALSE(r.update(true, false, 1500));
  EXPECT_TRUE(r.update(true, false, 1850));
  EXPECT_EQ(r.next_delay_ns(), 350);
  // Recovered: the next failure starts from the first delay again.
  EXPECT_FALSE(r.update(false, true, 2000));
  EXPECT_EQ(r.attempts(), 0);
  EXPECT_FALSE(r.update(true, false, 3000));
  EXPECT_TRUE(r.update(true, false, 3100));
}

TEST(BusLoop, HipBringUpThatFailedOnASilentBusIsRetriedAndSucceeds) {
  // The actuators do not answer at first (still booting): identification times out (kFailed);
  // the node's retry starts the bring-up again, and once they answer the hips get ready.
  std::atomic<bool> saw_failed{false};
  nodes::BringupRetry retry(200 * kMs);
  hips::HipConfig c;
  c.feedback_timeout_ns = 300 * kMs;
  c.identify_timeout_ns = 100 * kMs;
  HipRig rig(c, true);
  rig.run([&](const data::HipState&, std::int64_t) {},
          [&](std::int64_t now) {
            // What the hip driver node does after every cycle.
            std::lock_guard<std::mutex> l(rig.mutex);
            const auto p = rig.driver.phase();
            if (p == hips::HipPhase::kFailed) saw_failed = true;
            if (retry.update(p == hips::HipPhase::kFailed, p == hips::HipPhase::kReady, now)) {
              rig.driver.start(now);
            }
          });
  ASSERT_TRUE(wait_for([&] { return saw_failed.load(); }, 5)) << "identification did not time out";
  {
    std::lock_guard<std::mutex> l(rig.d.mutex);
    for (auto& e : rig.d.emu) e.set_silent(false);
  }
  ASSERT_TRUE(wait_for([&] { return rig.phase() == hips::HipPhase::kReady; }, 15));
  std::lock_guard<std::mutex> l(rig.mutex);
  EXPECT_EQ(retry.attempts(), 0) << "reset once ready";
}
