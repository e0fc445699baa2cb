// Where a step's wall time goes, from the traces of a run's processes (trace.hpp): the analysis
// behind `ascento timeline`. No DDS.
//
// Per step (events grouped by the stamp of the sample or span, i.e. sim time):
//  - the wall time of a step: between the starts of consecutive `physics` spans of the simulator;
//  - per activity (node and what: "callback imu", "publish state_estimate", "lock imu", a span),
//    the exclusive wall time, i.e. without the activities nested in it on the same thread (an
//    intra-process publish contains its readers' callbacks, which are counted as theirs);
//  - per hop (topic, writer node -> reader node) the latency from the start of the write to the
//    reader's take, across processes (samples matched by writer source id, topic and sequence).
// Activities on different threads overlap on a multi-core machine: their shares of the step may
// add up to more than the step.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "ascento/framework/trace.hpp"

namespace ascento::fw::timeline {

struct Stats {
  std::size_t n = 0;
  double mean_us = 0, p50_us = 0, p99_us = 0, max_us = 0;
};
Stats stats_of(std::vector<double> us);

struct Activity {
  std::string process, node, what;  // what: "callback TOPIC", "lock TOPIC", "publish TOPIC", span
  double per_step_us = 0;           // exclusive time per step (mean over the steps)
  Stats each;                       // per occurrence, exclusive
};

struct Hop {
  std::string topic, writer, reader;  // node names
  Stats latency;                      // write start -> reader's take
};

struct Summary {
  std::size_t steps = 0;  // physics spans
  double first_stamp_s = 0, last_stamp_s = 0;
  Stats step_wall;                   // between consecutive physics starts
  double real_time_factor = 0;       // step period (from the stamps) / mean step wall time
  std::vector<Activity> activities;  // by per_step_us, largest first
  std::vector<Hop> hops;             // by p50, largest first
  std::uint64_t dropped_events = 0;
  std::vector<std::string> processes;
};

// Analyses the traces of one run. `skip_steps` leaves out the first steps (start-up).
Summary analyse(const std::vector<trace::File>& files, std::size_t skip_steps = 0);

// The summary as a table for people, and as one JSON object.
std::string text(const Summary& s, std::size_t max_rows = 25);
std::string json(const Summary& s);
// Chrome trace-event JSON (chrome://tracing, Perfetto): every event as a complete event.
std::string chrome_trace(const std::vector<trace::File>& files);

}  // namespace ascento::fw::timeline
