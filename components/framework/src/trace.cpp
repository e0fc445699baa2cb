#include "ascento/framework/trace.hpp"

#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>

namespace ascento::fw::trace {
namespace {

constexpr std::size_t kDefaultCapacity = std::size_t{4} << 20;
constexpr const char* kMagic = "ascento-trace 1";

struct State {
  std::string dir;
  std::size_t capacity = 0;
  std::unique_ptr<Event[]> events;  // untouched pages stay unbacked until used
  std::atomic<std::size_t> next{0};
  std::atomic<std::uint64_t> dropped{0};
  std::mutex labels_mutex;
  std::vector<std::string> labels{"-"};  // id 0: none
  std::once_flag written;
  std::string file;
};

State* make_state() {
  const char* dir = std::getenv("ASCENTO_TRACE");
  if (!dir || !*dir) return nullptr;
  auto* s = new State;  // lives to the process's end: events may come from any thread
  s->dir = dir;
  s->capacity = kDefaultCapacity;
  if (const char* n = std::getenv("ASCENTO_TRACE_EVENTS")) {
    char* end = nullptr;
    const unsigned long long v = std::strtoull(n, &end, 10);
    if (end && *end == '\0' && v > 0) s->capacity = static_cast<std::size_t>(v);
  }
  s->events = std::make_unique_for_overwrite<Event[]>(s->capacity);
  return s;
}

State* state() noexcept {
  static State* const s = make_state();
  return s;
}

thread_local const std::uint32_t t_tid = static_cast<std::uint32_t>(::syscall(SYS_gettid));

}  // namespace

bool enabled() noexcept { return state() != nullptr; }

std::uint16_t label(std::string_view text) {
  State* s = state();
  if (!s) return 0;
  std::lock_guard<std::mutex> l(s->labels_mutex);
  for (std::size_t i = 1; i < s->labels.size(); ++i)
    if (s->labels[i] == text) return static_cast<std::uint16_t>(i);
  if (s->labels.size() >= 0xffff) return 0;
  s->labels.emplace_back(text);
  return static_cast<std::uint16_t>(s->labels.size() - 1);
}

void record(const Event& e) noexcept {
  State* s = state();
  if (!s) return;
  const std::size_t i = s->next.fetch_add(1, std::memory_order_relaxed);
  if (i >= s->capacity) {
    s->dropped.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  Event& slot = s->events[i];
  slot = e;
  slot.tid = t_tid;
}

Span::~Span() {
  if (!on_) return;
  const std::int64_t t1 = monotonic_ns();
  record(Event{.t0_ns = t0_,
               .tm_ns = t0_,
               .t1_ns = t1,
               .stamp_ns = stamp_,
               .node = node_,
               .what = what_,
               .kind = Kind::kSpan});
}

std::string write(const std::string& process_name) {
  State* s = state();
  if (!s) return "";
  std::call_once(s->written, [&] {
    const std::string file =
        s->dir + "/" + process_name + "-" + std::to_string(::getpid()) + ".trace";
    std::ofstream out(file);
    const std::size_t n = std::min(s->next.load(), s->capacity);
    out << kMagic << "\nprocess " << process_name << "\npid " << ::getpid() << "\ndropped "
        << s->dropped.load() << "\n";
    {
      std::lock_guard<std::mutex> l(s->labels_mutex);
      out << "labels " << s->labels.size() << "\n";
      for (std::size_t i = 0; i < s->labels.size(); ++i) out << i << " " << s->labels[i] << "\n";
    }
    out << "events " << n << "\n";
    for (std::size_t i = 0; i < n; ++i) {
      const Event& e = s->events[i];
      out << static_cast<int>(e.kind) << " " << e.node << " " << e.what << " " << e.t0_ns << " "
          << e.tm_ns << " " << e.t1_ns << " " << e.stamp_ns << " " << e.seq << " " << e.source_id
          << " " << e.tid << "\n";
    }
    if (out) s->file = file;
  });
  return s->file;
}

File read(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot be read");
  File f;
  int line_no = 0;
  std::string line;
  auto fail = [&](const std::string& why) {
    throw std::runtime_error(path + ":" + std::to_string(line_no) + ": " + why);
  };
  auto next = [&](const char* what) {
    if (!std::getline(in, line)) fail(std::string("ends before ") + what);
    ++line_no;
  };
  auto keyed = [&](const std::string& key) {
    next(key.c_str());
    if (line.rfind(key + " ", 0) != 0) fail("expected '" + key + " ...'");
    return line.substr(key.size() + 1);
  };
  next("the header");
  if (line != kMagic) fail("not an ascento trace (first line '" + line + "')");
  f.process = keyed("process");
  try {
    f.pid = std::stoi(keyed("pid"));
    f.dropped = std::stoull(keyed("dropped"));
    const std::size_t nl = std::stoul(keyed("labels"));
    for (std::size_t i = 0; i < nl; ++i) {
      next("the labels' end");
      const auto sp = line.find(' ');
      if (sp == std::string::npos || std::stoul(line.substr(0, sp)) != i)
        fail("expected label " + std::to_string(i));
      f.labels.push_back(line.substr(sp + 1));
    }
    const std::size_t ne = std::stoul(keyed("events"));
    f.events.reserve(ne);
    for (std::size_t i = 0; i < ne; ++i) {
      next("the events' end");
      std::istringstream ls(line);
      int kind = -1;
      Event e{};
      ls >> kind >> e.node >> e.what >> e.t0_ns >> e.tm_ns >> e.t1_ns >> e.stamp_ns >> e.seq >>
          e.source_id >> e.tid;
      if (!ls || kind < 0 || kind > 2) fail("malformed event '" + line + "'");
      if (e.node >= f.labels.size() || e.what >= f.labels.size()) fail("label out of range");
      e.kind = static_cast<Kind>(kind);
      f.events.push_back(e);
    }
  } catch (const std::invalid_argument&) {
    fail("a number expected in '" + line + "'");
  } catch (const std::out_of_range&) {
    fail("a number out of range in '" + line + "'");
  }
  return f;
}

}  // namespace ascento::fw::trace
