// A timeline of what a process does per control step, for finding where a step's wall time goes
// (`ascento timeline`). Off unless the environment names a folder: ASCENTO_TRACE=DIR. Then every
// typed publish (the write call, including the synchronous intra-process delivery it makes),
// every subscription callback (from the sample's take through the wait for the node's callback
// mutex to the callback's end) and every span a node marks (the simulator's physics and its wait
// for the answer of a lockstep step) is an event in a buffer allocated once; at the end of the
// process (the context's end) the buffer is written to DIR/PROCESS-PID.trace. Times are
// CLOCK_MONOTONIC, comparable between the processes of one host; a sample's events across
// processes are matched by its writer's source id, topic and sequence number.
//
// Off, a publish or callback pays one load and branch. On, two clock reads (vDSO) and one
// relaxed atomic increment per event; no allocation and no lock on the path (labels are interned
// when publishers, subscriptions and spans are created). A full buffer (ASCENTO_TRACE_EVENTS,
// default 4 Mi events) drops further events and counts them.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "ascento/framework/clock.hpp"

namespace ascento::fw::trace {

enum class Kind : std::uint8_t {
  kPublish = 0,   // t0..t1: the writer's write call
  kCallback = 1,  // t0: sample taken, tm: callback started, t1: callback returned
  kSpan = 2,      // t0..t1: a marked span (physics, a wait)
};

// Trivially constructible, so the buffer's pages stay untouched until used; members a
// designated initializer leaves out are zero.
struct Event {
  std::int64_t t0_ns;
  std::int64_t tm_ns;
  std::int64_t t1_ns;
  std::int64_t stamp_ns;    // the sample's stamp (sim or robot time); a span's step stamp
  std::uint32_t seq;        // the sample's header sequence number
  std::uint32_t source_id;  // the writing node's source id
  std::uint32_t tid;        // the recording thread
  std::uint16_t node;       // label of the node
  std::uint16_t what;       // label of the topic or the span
  Kind kind;
};

// Whether tracing is on for this process (ASCENTO_TRACE set to a folder).
bool enabled() noexcept;
// The id of a label (node, topic or span name); interned once, thread-safe. 0 when off.
std::uint16_t label(std::string_view text);
// Appends an event (no-op when off or full). Times are fw::monotonic_ns() (clock.hpp).
void record(const Event& e) noexcept;

// A span of the calling thread, recorded when it ends.
class Span {
 public:
  Span(std::uint16_t node, std::uint16_t what, std::int64_t stamp_ns) noexcept
      : on_(enabled()), node_(node), what_(what), stamp_(stamp_ns), t0_(on_ ? monotonic_ns() : 0) {}
  ~Span();
  Span(const Span&) = delete;
  Span& operator=(const Span&) = delete;

 private:
  bool on_;
  std::uint16_t node_, what_;
  std::int64_t stamp_, t0_;
};

// Writes this process's events to DIR/PROCESS-PID.trace (once; later calls add nothing new).
// Returns the file written, empty when off. Called by the context at its end.
std::string write(const std::string& process_name);

// ---- reading (the timeline tool and its tests) ----

struct File {
  std::string process;
  int pid = 0;
  std::vector<std::string> labels;  // by id
  std::vector<Event> events;
  std::uint64_t dropped = 0;
};
// Parses a .trace file; throws std::runtime_error naming the file and line of what is wrong.
File read(const std::string& path);

}  // namespace ascento::fw::trace
