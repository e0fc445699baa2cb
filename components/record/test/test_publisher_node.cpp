// A publisher for the recorder's functional tests and benchmark: `count` samples on each of
// several manifest topics at `rate_hz`, from one thread, after every writer has matched
// `wait_for_readers` readers. Sample i of every topic carries stamp_ns = stamp_base_ns + i *
// period and (Imu) content derived from i, so a recording can be checked sample by sample.
// Prints one JSON line when done.
#include <cmath>
#include <cstdio>

#include <tuple>

#include "ascento/data/all.hpp"
#include "ascento/framework/registry.hpp"
#include "ascento/record/selection.hpp"

namespace ascento::record {
namespace {

struct Sender {
  virtual ~Sender() = default;
  virtual void send(std::uint32_t i, std::int64_t stamp) = 0;
  virtual int matched() const = 0;
};

template <class T>
void fill(T&, std::uint32_t) {}
void fill(data::Imu& m, std::uint32_t i) {
  m.angular_velocity_rad_s = {0.001 * i, -0.002 * i, 0.5};
  m.temperature_c = 20.0 + 1e-3 * i;
  m.sample_counter = i;
}

template <class T>
struct TypedSender final : Sender {
  explicit TypedSender(fw::Publisher<T>& p) : pub(p) {}
  void send(std::uint32_t i, std::int64_t stamp) override {
    T m;
    m.header.stamp_ns = stamp;
    fill(m, i);
    pub.publish(m);
  }
  int matched() const override { return pub.matched_readers(); }
  fw::Publisher<T>& pub;
};

class TestPublisherNode final : public fw::Node {
 public:
  struct Params {
    std::string topics = "imu,wheel_state,hip_state,state_estimate,actuator_command";
    double rate_hz = 1000;
    int count = 1000;
    int wait_for_readers = 1;
    double timeout_s = 15;
    double stamp_base_ns = 1e9;
  };
  static Params load_params(const params::Tree& tree, const std::string& name) {
    const auto n = tree.optional_section(name);
    Params p;
    p.topics = n.get<std::string>("topics", p.topics);
    p.rate_hz = n.get<double>("rate_hz", p.rate_hz, params::in_range(1, 100000));
    p.count = n.get<int>("count", p.count, params::int_in_range(1, 10'000'000));
    p.wait_for_readers =
        n.get<int>("wait_for_readers", p.wait_for_readers, params::int_in_range(0, 100));
    p.timeout_s = n.get<double>("timeout_s", p.timeout_s, params::positive());
    p.stamp_base_ns = n.get<double>("stamp_base_ns", p.stamp_base_ns, params::in_range(0, 9e18));
    n.reject_unknown_keys();
    return p;
  }

  TestPublisherNode(fw::Context& ctx, std::string name, const Params& p)
      : Node(ctx, std::move(name)), p_(p) {
    // Topics come from the parameters on purpose (the recorder's tests choose them): each is
    // published with the plain struct of its manifest type.
    for (const auto& topic : split_list(p_.topics)) {
      const auto& type = ctx.manifest().at(topic).type;
      bool added = false;
      std::apply([&](auto... t) { (add_if<decltype(t)>(topic, type, added), ...); },
                 data::AllMessages{});
      if (!added) {
        throw std::invalid_argument("test publisher: type " + type + " of " + topic +
                                    " not supported");
      }
    }
  }

 protected:
  void on_activate() override {
    start_worker("publish", [this](fw::Worker& w) { run(w); });
  }

 private:
  // Adds a sender of T if `type` is T's IDL name (topics carry stamped messages only).
  template <class T>
  void add_if(const std::string& topic, const std::string& type, bool& added) {
    if constexpr (requires(T m) { m.header.stamp_ns; }) {
      if (!added && type == data::MessageTraits<T>::kIdlName) {
        add<T>(topic);
        added = true;
      }
    }
  }
  template <class T>
  void add(const std::string& topic) {
    senders_.push_back(std::make_unique<TypedSender<T>>(create_publisher<T>(topic)));
  }

  void run(fw::Worker& w) {
    const std::int64_t deadline =
        fw::monotonic_ns() + static_cast<std::int64_t>(p_.timeout_s * 1e9);
    for (const auto& s : senders_) {
      while (!w.stop_requested() && s->matched() < p_.wait_for_readers) {
        if (fw::monotonic_ns() > deadline) {
          std::fprintf(stderr, "[%s] not enough readers after %.1f s\n", name().c_str(),
                       p_.timeout_s);
          context().request_shutdown(1);
          return;
        }
        w.wait_for(std::chrono::milliseconds(5));
      }
    }
    // Writers see a match before the readers' side is complete.
    w.wait_for(std::chrono::milliseconds(300));
    const auto period = static_cast<std::int64_t>(1e9 / p_.rate_hz);
    const auto base = static_cast<std::int64_t>(p_.stamp_base_ns);
    std::int64_t next = fw::monotonic_ns();
    std::int64_t late_max = 0;
    int resyncs = 0;
    const std::int64_t t0 = next;
    for (int i = 0; i < p_.count && !w.stop_requested(); ++i) {
      for (auto& s : senders_) s->send(static_cast<std::uint32_t>(i), base + i * period);
      next += period;
      const std::int64_t now = fw::monotonic_ns();
      late_max = std::max(late_max, now - next);
      // After a stall, carry on at the rate instead of bursting to catch up: a sensor does not
      // deliver the samples of a stall all at once either.
      if (now - next > 2 * period) {
        next = now;
        ++resyncs;
      }
      if (next > now) w.wait_for(std::chrono::nanoseconds(next - now));
    }
    const double elapsed = (fw::monotonic_ns() - t0) * 1e-9;
    std::printf(
        "{\"publisher\": \"%s\", \"topics\": %zu, \"count\": %d, \"elapsed_s\": %.3f, "
        "\"late_max_ms\": %.3f, \"resyncs\": %d}\n",
        name().c_str(), senders_.size(), p_.count, elapsed, late_max * 1e-6, resyncs);
    std::fflush(stdout);
    // Let the last samples leave before the writers go.
    w.wait_for(std::chrono::milliseconds(300));
    context().request_shutdown(0);
  }

  Params p_;
  std::vector<std::unique_ptr<Sender>> senders_;
};

}  // namespace

ASCENTO_REGISTER_NODE(TestPublisherNode, "record_test_publisher",
                      "publishes numbered samples on several topics (recorder tests)");

}  // namespace ascento::record
