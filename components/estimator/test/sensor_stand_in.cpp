// A stand-in for the simulator in lockstep, for the estimator node's functional test: publishes
// imu, wheel_state and hip_state of step k with the same stamp, in an order across topics that
// changes from step to step, and waits for the state_estimate of stamp k before step k+1.
// Special steps: at --drop-wheel K the wheel sample of step K is not sent (its estimate is then
// due once step K+1's samples arrive); after step --duplicate-imu M, step M's IMU sample is sent
// again (malformed: a repeated stamp).
// Before step 0 it sends warm-up steps until the node answers; step 0's stamp (printed as
// "base <stamp_ns>") follows the last warm-up stamp by one period.
// Prints one line per estimate received ("estimate <stamp_ns> <status> <rejected_inputs>
// <theta_rad>") and a JSON summary; exit 0 if every step was answered in time.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "ascento/framework/cli.hpp"
#include "ascento/framework/context.hpp"
#include "ascento/framework/node.hpp"
#include "ascento/topics.hpp"

namespace fw = ascento::fw;
namespace data = ascento::data;
namespace topics = ascento::topics;

namespace {

class StandIn : public fw::Node {
 public:
  using Node::Node;
};

struct Received {
  std::int64_t stamp;
  std::uint16_t status;
  std::uint32_t rejected;
  double theta;
};

}  // namespace

static int run(int argc, char** argv) {
  int steps = 200, drop_wheel = -1, duplicate_imu = -1;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    const int v = std::atoi(argv[i + 1]);
    if (a == "--steps")
      steps = v;
    else if (a == "--drop-wheel")
      drop_wheel = v;
    else if (a == "--duplicate-imu")
      duplicate_imu = v;
    else {
      std::fprintf(stderr, "unknown argument %s\n", a.c_str());
      return 64;
    }
  }
  fw::Context ctx(
      fw::ContextOptions{.process_name = "sensor_stand_in", .domain_id = fw::resolve_domain_id()});
  StandIn node(ctx, "sensor_stand_in");
  auto& imu_pub = node.create_publisher(topics::kImu);
  auto& wheel_pub = node.create_publisher(topics::kWheelState);
  auto& hip_pub = node.create_publisher(topics::kHipState);
  std::mutex m;
  std::vector<Received> received;
  std::atomic<std::int64_t> last_stamp{-1};
  auto& sub = node.subscribe(
      topics::kStateEstimate, [&](const data::StateEstimate& e, const fw::SampleMeta&) {
        std::lock_guard<std::mutex> l(m);
        received.push_back({e.header.stamp_ns, e.status, e.rejected_inputs, e.theta_rad});
        last_stamp.store(e.header.stamp_ns);
      });
  node.activate();

  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (imu_pub.matched_readers() < 1 || wheel_pub.matched_readers() < 1 ||
         hip_pub.matched_readers() < 1 || sub.matched_writers() < 1) {
    if (std::chrono::steady_clock::now() > deadline) {
      std::fprintf(stderr, "the estimator never matched\n");
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the readers' side settles

  int timeouts = 0;
  const double g = 9.81;
  // Warm-up steps (stamps before 1 s) until the first answer: the estimator's readers can be
  // matched before its node is active, and samples before activation are dropped.
  int warmup = 0;
  for (; warmup < 200 && last_stamp.load() < 0; ++warmup) {
    const std::int64_t stamp = 1'000'000'000LL + static_cast<std::int64_t>(warmup) * 1'000'000;
    data::Imu imu;
    imu.header.stamp_ns = stamp;
    imu.linear_acceleration_m_s2 = {0.0, 0.0, g};
    data::WheelState wheel;
    wheel.header.stamp_ns = stamp;
    data::HipState hip;
    hip.header.stamp_ns = stamp;
    hip.position_rad = {0.3, 0.3};
    hip.torque_nm = {5.0, 5.0};
    wheel_pub.publish(wheel);
    hip_pub.publish(hip);
    imu_pub.publish(imu);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (last_stamp.load() < 0) {
    std::fprintf(stderr, "no answer to %d warm-up steps\n", warmup);
    return 1;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // let a late warm-up answer land
  // The steps continue the warm-up's stamps without a gap.
  const std::int64_t base = 1'000'000'000LL + static_cast<std::int64_t>(warmup) * 1'000'000;
  std::printf("base %lld\n", static_cast<long long>(base));
  for (int k = 0; k < steps; ++k) {
    const std::int64_t stamp = base + static_cast<std::int64_t>(k) * 1'000'000;
    data::Imu imu;
    imu.header.stamp_ns = stamp;
    imu.angular_velocity_rad_s = {0.0, 0.001 * (k % 7 - 3), 0.0};  // zero-mean dither
    imu.linear_acceleration_m_s2 = {0.0, 0.0, g};
    imu.sample_counter = static_cast<std::uint32_t>(k);
    data::WheelState wheel;
    wheel.header.stamp_ns = stamp;
    wheel.drive_state = {data::DriveState::kEnabled, data::DriveState::kEnabled};
    data::HipState hip;
    hip.header.stamp_ns = stamp;
    hip.position_rad = {0.3, 0.3};
    hip.torque_nm = {5.0, 5.0};
    hip.drive_state = {data::DriveState::kEnabled, data::DriveState::kEnabled};
    // One of the six orders of the three topics, changing every step.
    static const int kOrders[6][3] = {{0, 1, 2}, {2, 1, 0}, {1, 0, 2},
                                      {1, 2, 0}, {2, 0, 1}, {0, 2, 1}};
    for (int t : kOrders[(k * 5 + k / 6) % 6]) {
      if (t == 0) imu_pub.publish(imu);
      if (t == 1 && k != drop_wheel) wheel_pub.publish(wheel);
      if (t == 2) hip_pub.publish(hip);
    }
    if (k == drop_wheel) continue;  // step k is decided by step k+1's samples
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (last_stamp.load() < stamp && std::chrono::steady_clock::now() < until) {
      std::this_thread::sleep_for(std::chrono::microseconds(50));
    }
    if (last_stamp.load() < stamp) ++timeouts;
    if (k == duplicate_imu) imu_pub.publish(imu);  // the same stamp again
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // anything late would show up
  node.shutdown();
  std::lock_guard<std::mutex> l(m);
  for (const auto& r : received) {
    std::printf("estimate %lld %u %u %.9f\n", static_cast<long long>(r.stamp), r.status, r.rejected,
                r.theta);
  }
  std::printf("{\"steps\": %d, \"warmup_steps\": %d, \"estimates\": %zu, \"timeouts\": %d}\n",
              steps, warmup, received.size(), timeouts);
  return timeouts == 0 ? 0 : 1;
}

int main(int argc, char** argv) {
  return ascento::cli::guarded_main("sensor_stand_in", [&] { return run(argc, argv); });
}
