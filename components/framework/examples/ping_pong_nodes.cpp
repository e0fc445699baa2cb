// Two example nodes exchanging typed topics across processes: the framework's demo, its
// functional test's peers and its latency benchmark.
//
// ping publishes `imu` samples whose content is derived from the sequence number; pong answers
// each with a `state_estimate` carrying the same stamp and the content mapped back. ping checks
// every answer's content and order and measures the round trip. In `pingpong` mode the next ping
// leaves from the callback that received the answer (one sample in flight, pure hop latency); in
// `rate` mode pings leave at a fixed rate from ping's own thread.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <vector>

#include "ascento/framework/registry.hpp"

namespace ascento::examples {
namespace {

double content_of(std::uint32_t counter) { return 0.001 * counter + 0.5; }

class PingNode final : public fw::Node {
 public:
  struct Params {
    int count = 1000;  // round trips measured
    int warmup = 100;  // round trips before measuring
    std::string mode = "pingpong";
    double rate_hz = 1000;  // rate mode
    double timeout_s = 20;  // a missing answer after this long fails the run
  };
  static Params load_params(const params::Tree& tree, const std::string& name) {
    const auto n = tree.optional_section(name);
    Params p;
    p.count = n.get<int>("count", p.count, params::int_in_range(1, 10'000'000));
    p.warmup = n.get<int>("warmup", p.warmup, params::int_in_range(0, 1'000'000));
    p.mode =
        n.get<std::string>("mode", p.mode, [](const std::string& m) -> std::optional<std::string> {
          if (m == "pingpong" || m == "rate") return std::nullopt;
          return "must be pingpong or rate (got '" + m + "')";
        });
    p.rate_hz = n.get<double>("rate_hz", p.rate_hz, params::in_range(1, 100000));
    p.timeout_s = n.get<double>("timeout_s", p.timeout_s, params::positive());
    n.reject_unknown_keys();
    return p;
  }

  PingNode(fw::Context& ctx, std::string name, const Params& p)
      : Node(ctx, std::move(name)), p_(p), pub_(create_publisher(topics::kImu)) {
    rtt_ns_.reserve(static_cast<std::size_t>(p_.count));
    subscribe(
        topics::kStateEstimate,
        [this](const data::StateEstimate& s, const fw::SampleMeta&) { on_pong(s); },
        fw::SubscribeOptions::loop_driver());
  }

 protected:
  void on_activate() override {
    start_worker("drive", [this](fw::Worker& w) { drive(w); });
  }

 private:
  void send(std::uint32_t counter) {
    data::Imu m;
    m.header.stamp_ns = fw::monotonic_ns();
    m.sample_counter = counter;
    m.angular_velocity_rad_s = {content_of(counter), -content_of(counter), 2 * content_of(counter)};
    pub_.publish(m);
  }

  void on_pong(const data::StateEstimate& s) {
    const std::int64_t now = fw::monotonic_ns();
    const auto counter = static_cast<std::uint32_t>(std::lround((s.theta_rad - 0.5) / 0.001));
    if (std::abs(s.theta_rad - content_of(counter)) > 1e-12 || s.theta_dot_rad_s != -s.theta_rad ||
        s.v_m_s != 2 * s.theta_rad) {
      ++content_errors_;
    }
    if (have_last_ && counter <= last_counter_) ++order_errors_;
    have_last_ = true;
    last_counter_ = counter;
    const int n = answered_.fetch_add(1) + 1;
    if (n > p_.warmup && static_cast<int>(rtt_ns_.size()) < p_.count) {
      rtt_ns_.push_back(now - s.header.stamp_ns);
    }
    last_answer_ns_.store(now);
    if (p_.mode == "pingpong" && n < p_.warmup + p_.count) send(static_cast<std::uint32_t>(n));
    if (n == p_.warmup + p_.count) finish();
  }

  void drive(fw::Worker& w) {
    // Wait until pong listens, so no sample is sent into the void.
    const std::int64_t start = fw::monotonic_ns();
    while (!w.stop_requested() && pub_.matched_readers() < 1) {
      if (fw::monotonic_ns() - start > static_cast<std::int64_t>(p_.timeout_s * 1e9)) {
        std::fprintf(stderr, "[%s] no reader of imu after %.1f s\n", name().c_str(), p_.timeout_s);
        context().request_shutdown(1);
        return;
      }
      w.wait_for(std::chrono::milliseconds(5));
    }
    // Matching is seen by the writer first; give the reader's side a moment to complete.
    w.wait_for(std::chrono::milliseconds(200));
    last_answer_ns_.store(fw::monotonic_ns());
    const int total = p_.warmup + p_.count;
    if (p_.mode == "pingpong") {
      std::scoped_lock l(callback_mutex());
      send(0);
    } else {
      const auto period = static_cast<std::int64_t>(1e9 / p_.rate_hz);
      std::int64_t next = fw::monotonic_ns();
      for (int i = 0; i < total && !w.stop_requested(); ++i) {
        send(static_cast<std::uint32_t>(i));
        next += period;
        w.wait_for(std::chrono::nanoseconds(next - fw::monotonic_ns()));
      }
    }
    while (!w.stop_requested() && !done_.load()) {
      if (fw::monotonic_ns() - last_answer_ns_.load() >
          static_cast<std::int64_t>(p_.timeout_s * 1e9)) {
        std::fprintf(stderr, "[%s] no answer for %.1f s after %d of %d round trips\n",
                     name().c_str(), p_.timeout_s, answered_.load(), total);
        report(false);
        context().request_shutdown(1);
        return;
      }
      w.wait_for(std::chrono::milliseconds(10));
    }
  }

  void finish() {
    done_.store(true);
    report(true);
    context().request_shutdown(content_errors_ == 0 && order_errors_ == 0 ? 0 : 1);
  }

  void report(bool complete) {
    std::vector<std::int64_t> v = rtt_ns_;
    std::sort(v.begin(), v.end());
    auto pct = [&](double q) {
      if (v.empty()) return 0.0;
      return v[std::min(v.size() - 1,
                        static_cast<std::size_t>(q * static_cast<double>(v.size())))] /
             1e3;
    };
    double mean = 0;
    for (auto x : v) mean += static_cast<double>(x);
    mean = v.empty() ? 0 : mean / static_cast<double>(v.size()) / 1e3;
    std::printf(
        "{\"node\": \"%s\", \"mode\": \"%s\", \"complete\": %s, \"round_trips\": %zu, "
        "\"answered\": %d, \"content_errors\": %d, \"order_errors\": %d, \"rtt_mean_us\": %.2f, "
        "\"rtt_p50_us\": %.2f, \"rtt_p90_us\": %.2f, \"rtt_p99_us\": %.2f, \"rtt_max_us\": %.2f}\n",
        name().c_str(), p_.mode.c_str(), complete ? "true" : "false", v.size(), answered_.load(),
        content_errors_, order_errors_, mean, pct(0.5), pct(0.9), pct(0.99),
        v.empty() ? 0.0 : v.back() / 1e3);
    std::fflush(stdout);
  }

  Params p_;
  fw::Publisher<data::Imu>& pub_;
  std::vector<std::int64_t> rtt_ns_;
  std::atomic<int> answered_{0};
  std::atomic<std::int64_t> last_answer_ns_{0};
  int content_errors_ = 0;
  int order_errors_ = 0;
  bool have_last_ = false;
  std::uint32_t last_counter_ = 0;
  std::atomic<bool> done_{false};
};

class PongNode final : public fw::Node {
 public:
  struct Params {};
  static Params load_params(const params::Tree& tree, const std::string& name) {
    tree.optional_section(name).reject_unknown_keys();
    return {};
  }
  PongNode(fw::Context& ctx, std::string name, const Params&)
      : Node(ctx, std::move(name)), pub_(create_publisher(topics::kStateEstimate)) {
    subscribe(
        topics::kImu,
        [this](const data::Imu& imu, const fw::SampleMeta&) {
          out_.header.stamp_ns = imu.header.stamp_ns;
          out_.theta_rad = imu.angular_velocity_rad_s[0];
          out_.theta_dot_rad_s = imu.angular_velocity_rad_s[1];
          out_.v_m_s = imu.angular_velocity_rad_s[2];
          pub_.publish(out_);
        },
        fw::SubscribeOptions::loop_driver());
  }

 private:
  fw::Publisher<data::StateEstimate>& pub_;
  data::StateEstimate out_;
};

}  // namespace

ASCENTO_REGISTER_NODE(PingNode, "ping", "sends imu samples, checks and times the answers");
ASCENTO_REGISTER_NODE(PongNode, "pong", "answers each imu sample with a state_estimate");

}  // namespace ascento::examples
