#include "ascento/framework/timeline.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>
#include <tuple>
#include <unordered_map>

namespace ascento::fw::timeline {
namespace {

constexpr const char* kPhysics = "physics";

const char* kind_word(trace::Kind k) {
  switch (k) {
    case trace::Kind::kPublish:
      return "publish";
    case trace::Kind::kCallback:
      return "callback";
    default:
      return "span";
  }
}

// One event with its exclusive time (its duration without the events nested in it).
struct Timed {
  const trace::Event* e = nullptr;
  double nested_ns = 0;
};

// Nesting per thread: an event inside another's interval on the same thread is its child.
std::vector<Timed> with_exclusive_times(const trace::File& f) {
  std::vector<Timed> out;
  out.reserve(f.events.size());
  for (const auto& e : f.events) out.push_back({&e, 0});
  std::sort(out.begin(), out.end(), [](const Timed& a, const Timed& b) {
    return std::tie(a.e->tid, a.e->t0_ns, b.e->t1_ns) < std::tie(b.e->tid, b.e->t0_ns, a.e->t1_ns);
  });
  std::vector<Timed*> stack;
  std::uint32_t tid = 0;
  for (auto& t : out) {
    if (stack.empty() || t.e->tid != tid) {
      stack.clear();
      tid = t.e->tid;
    }
    while (!stack.empty() && stack.back()->e->t1_ns <= t.e->t0_ns) stack.pop_back();
    if (!stack.empty() && t.e->t1_ns <= stack.back()->e->t1_ns)
      stack.back()->nested_ns += static_cast<double>(t.e->t1_ns - t.e->t0_ns);
    stack.push_back(&t);
  }
  return out;
}

double percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return 0;
  const auto i = static_cast<std::size_t>(std::ceil(p * static_cast<double>(sorted.size()))) - 1;
  return sorted[std::min(i, sorted.size() - 1)];
}

std::string quoted(const std::string& s) {
  std::string o = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

std::string stats_json(const Stats& s) {
  char b[200];
  std::snprintf(b, sizeof b,
                "{\"n\": %zu, \"mean_us\": %.2f, \"p50_us\": %.2f, \"p99_us\": %.2f, "
                "\"max_us\": %.2f}",
                s.n, s.mean_us, s.p50_us, s.p99_us, s.max_us);
  return b;
}

}  // namespace

Stats stats_of(std::vector<double> us) {
  Stats s;
  s.n = us.size();
  if (us.empty()) return s;
  std::sort(us.begin(), us.end());
  double sum = 0;
  for (const double v : us) sum += v;
  s.mean_us = sum / static_cast<double>(us.size());
  s.p50_us = percentile(us, 0.50);
  s.p99_us = percentile(us, 0.99);
  s.max_us = us.back();
  return s;
}

Summary analyse(const std::vector<trace::File>& files, std::size_t skip_steps) {
  Summary out;
  // The steps: the simulator's physics spans, in stamp order.
  std::vector<std::pair<std::int64_t, std::int64_t>> physics;  // stamp, t0
  for (const auto& f : files) {
    out.processes.push_back(f.process + " (pid " + std::to_string(f.pid) + ")");
    out.dropped_events += f.dropped;
    for (const auto& e : f.events)
      if (e.kind == trace::Kind::kSpan && f.labels[e.what] == kPhysics)
        physics.emplace_back(e.stamp_ns, e.t0_ns);
  }
  std::sort(physics.begin(), physics.end());
  if (physics.size() > skip_steps)
    physics.erase(physics.begin(), physics.begin() + static_cast<std::ptrdiff_t>(skip_steps));
  else
    physics.clear();
  out.steps = physics.size();
  std::int64_t from = INT64_MIN, to = INT64_MAX;
  if (!physics.empty()) {
    from = physics.front().first;
    to = physics.back().first;
    out.first_stamp_s = static_cast<double>(from) / 1e9;
    out.last_stamp_s = static_cast<double>(to) / 1e9;
    std::vector<double> walls;
    for (std::size_t i = 1; i < physics.size(); ++i)
      walls.push_back(static_cast<double>(physics[i].second - physics[i - 1].second) / 1e3);
    out.step_wall = stats_of(walls);
    if (physics.size() > 1 && out.step_wall.mean_us > 0) {
      const double period_us =
          static_cast<double>(to - from) / 1e3 / static_cast<double>(physics.size() - 1);
      out.real_time_factor = period_us / out.step_wall.mean_us;
    }
  }
  const auto in_window = [&](std::int64_t stamp) { return stamp >= from && stamp <= to; };

  using Key = std::tuple<std::string, std::string, std::string>;  // process, node, what
  std::map<Key, std::vector<double>> occurrences;
  using SampleKey = std::tuple<std::uint32_t, std::string, std::uint32_t>;  // source, topic, seq
  std::map<SampleKey, std::pair<std::string, std::int64_t>> writes;         // -> writer node, t0
  for (const auto& f : files) {
    for (const Timed& t : with_exclusive_times(f)) {
      const trace::Event& e = *t.e;
      if (e.kind == trace::Kind::kPublish)
        writes[{e.source_id, f.labels[e.what], e.seq}] = {f.labels[e.node], e.t0_ns};
      if (!in_window(e.stamp_ns)) continue;
      const std::string& node = f.labels[e.node];
      const std::string& what = f.labels[e.what];
      const double total = static_cast<double>(e.t1_ns - e.t0_ns);
      if (e.kind == trace::Kind::kCallback) {
        const double lock = static_cast<double>(e.tm_ns - e.t0_ns);
        occurrences[{f.process, node, "lock " + what}].push_back(lock / 1e3);
        occurrences[{f.process, node, "callback " + what}].push_back((total - lock - t.nested_ns) /
                                                                     1e3);
      } else {
        const std::string name =
            e.kind == trace::Kind::kPublish ? std::string("publish ") + what : what;
        occurrences[{f.process, node, name}].push_back((total - t.nested_ns) / 1e3);
      }
    }
  }
  for (auto& [k, v] : occurrences) {
    Activity a;
    std::tie(a.process, a.node, a.what) = k;
    double sum = 0;
    for (const double x : v) sum += x;
    a.per_step_us = out.steps > 0 ? sum / static_cast<double>(out.steps) : 0;
    a.each = stats_of(std::move(v));
    out.activities.push_back(std::move(a));
  }
  std::sort(out.activities.begin(), out.activities.end(), [](const Activity& a, const Activity& b) {
    return a.per_step_us != b.per_step_us ? a.per_step_us > b.per_step_us
                                          : a.each.mean_us > b.each.mean_us;
  });

  std::map<std::tuple<std::string, std::string, std::string>, std::vector<double>> hops;
  for (const auto& f : files) {
    for (const auto& e : f.events) {
      if (e.kind != trace::Kind::kCallback || !in_window(e.stamp_ns)) continue;
      const auto w = writes.find({e.source_id, f.labels[e.what], e.seq});
      if (w == writes.end()) continue;
      hops[{f.labels[e.what], w->second.first, f.labels[e.node]}].push_back(
          static_cast<double>(e.t0_ns - w->second.second) / 1e3);
    }
  }
  for (auto& [k, v] : hops) {
    Hop h;
    std::tie(h.topic, h.writer, h.reader) = k;
    h.latency = stats_of(std::move(v));
    out.hops.push_back(std::move(h));
  }
  std::sort(out.hops.begin(), out.hops.end(),
            [](const Hop& a, const Hop& b) { return a.latency.p50_us > b.latency.p50_us; });
  return out;
}

std::string text(const Summary& s, std::size_t max_rows) {
  std::ostringstream o;
  char b[320];
  for (const auto& p : s.processes) o << "trace of " << p << "\n";
  if (s.steps > 0) {
    std::snprintf(b, sizeof b,
                  "%zu steps (stamps %.3f to %.3f s): wall per step mean %.1f us, p50 %.1f, p99 "
                  "%.1f, max %.1f; real-time factor %.2f\n",
                  s.steps, s.first_stamp_s, s.last_stamp_s, s.step_wall.mean_us, s.step_wall.p50_us,
                  s.step_wall.p99_us, s.step_wall.max_us, s.real_time_factor);
    o << b;
  } else {
    o << "no physics spans (no simulator traced): activities per occurrence only\n";
  }
  if (s.dropped_events > 0) o << "warning: " << s.dropped_events << " events dropped (full)\n";
  o << "\nwhere a step's wall time goes (exclusive time; threads in parallel may overlap):\n";
  std::snprintf(b, sizeof b, "  %-14s %-16s %-30s %9s %6s %9s %9s %9s\n", "process", "node", "what",
                "us/step", "share", "each p50", "p99", "n");
  o << b;
  std::size_t rows = 0;
  for (const auto& a : s.activities) {
    if (rows++ >= max_rows) break;
    const double share = s.step_wall.mean_us > 0 ? 100.0 * a.per_step_us / s.step_wall.mean_us : 0;
    std::snprintf(b, sizeof b, "  %-14.14s %-16.16s %-30.30s %9.1f %5.1f%% %9.1f %9.1f %9zu\n",
                  a.process.c_str(), a.node.c_str(), a.what.c_str(), a.per_step_us, share,
                  a.each.p50_us, a.each.p99_us, a.each.n);
    o << b;
  }
  o << "\nhops (write start -> reader's take):\n";
  std::snprintf(b, sizeof b, "  %-20s %-16s %-16s %9s %9s %9s %9s\n", "topic", "writer", "reader",
                "p50 us", "p99 us", "max us", "n");
  o << b;
  rows = 0;
  for (const auto& h : s.hops) {
    if (rows++ >= max_rows) break;
    std::snprintf(b, sizeof b, "  %-20.20s %-16.16s %-16.16s %9.1f %9.1f %9.1f %9zu\n",
                  h.topic.c_str(), h.writer.c_str(), h.reader.c_str(), h.latency.p50_us,
                  h.latency.p99_us, h.latency.max_us, h.latency.n);
    o << b;
  }
  return o.str();
}

std::string json(const Summary& s) {
  std::ostringstream o;
  char b[200];
  std::snprintf(b, sizeof b,
                "{\"timeline\": {\"steps\": %zu, \"first_stamp_s\": %.4f, \"last_stamp_s\": %.4f, "
                "\"real_time_factor\": %.3f, \"dropped_events\": %llu, \"step_wall\": ",
                s.steps, s.first_stamp_s, s.last_stamp_s, s.real_time_factor,
                static_cast<unsigned long long>(s.dropped_events));
  o << b << stats_json(s.step_wall) << ", \"activities\": [";
  for (std::size_t i = 0; i < s.activities.size(); ++i) {
    const auto& a = s.activities[i];
    std::snprintf(b, sizeof b, "%.3f", a.per_step_us);
    o << (i ? ", " : "") << "{\"process\": " << quoted(a.process)
      << ", \"node\": " << quoted(a.node) << ", \"what\": " << quoted(a.what)
      << ", \"per_step_us\": " << b << ", \"each\": " << stats_json(a.each) << "}";
  }
  o << "], \"hops\": [";
  for (std::size_t i = 0; i < s.hops.size(); ++i) {
    const auto& h = s.hops[i];
    o << (i ? ", " : "") << "{\"topic\": " << quoted(h.topic)
      << ", \"writer\": " << quoted(h.writer) << ", \"reader\": " << quoted(h.reader)
      << ", \"latency\": " << stats_json(h.latency) << "}";
  }
  o << "]}}";
  return o.str();
}

std::string chrome_trace(const std::vector<trace::File>& files) {
  std::int64_t origin = INT64_MAX;
  for (const auto& f : files)
    for (const auto& e : f.events) origin = std::min(origin, e.t0_ns);
  std::ostringstream o;
  o << "{\"displayTimeUnit\": \"ns\", \"traceEvents\": [\n";
  bool first = true;
  char b[160];
  for (const auto& f : files) {
    o << (first ? "" : ",\n") << "{\"ph\": \"M\", \"name\": \"process_name\", \"pid\": " << f.pid
      << ", \"args\": {\"name\": " << quoted(f.process) << "}}";
    first = false;
    for (const auto& e : f.events) {
      const std::string name = e.kind == trace::Kind::kSpan
                                   ? f.labels[e.what]
                                   : std::string(kind_word(e.kind)) + " " + f.labels[e.what];
      std::snprintf(b, sizeof b, "\"ts\": %.3f, \"dur\": %.3f, \"pid\": %d, \"tid\": %u",
                    static_cast<double>(e.t0_ns - origin) / 1e3,
                    static_cast<double>(e.t1_ns - e.t0_ns) / 1e3, f.pid, e.tid);
      o << ",\n{\"ph\": \"X\", \"name\": " << quoted(name)
        << ", \"cat\": " << quoted(f.labels[e.node]) << ", " << b
        << ", \"args\": {\"stamp_ns\": " << e.stamp_ns << ", \"seq\": " << e.seq
        << ", \"lock_us\": " << static_cast<double>(e.tm_ns - e.t0_ns) / 1e3 << "}}";
    }
  }
  o << "\n]}\n";
  return o.str();
}

}  // namespace ascento::fw::timeline
