#include "ascento/scenario/runner.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "ascento/framework/context.hpp"
#include "ascento/framework/node.hpp"
#include "ascento/framework/process.hpp"
#include "ascento/launch/overlay.hpp"
#include "ascento/topics.hpp"

namespace fs = std::filesystem;

namespace ascento::scenario {
namespace {

// Watches robot_mode for the progress line and the timing of events.
class Watcher final : public fw::Node {
 public:
  explicit Watcher(fw::Context& ctx)
      : Node(ctx, "scenario_runner"), jump_params_(create_publisher(topics::kJumpParams)) {
    subscribe(topics::kRobotMode, [this](const data::RobotMode& m, const fw::SampleMeta&) {
      std::lock_guard<std::mutex> l(mu_);
      t_ns_ = std::max(t_ns_, m.header.stamp_ns);
      mode_ = data::to_underlying(m.mode);
    });
  }
  void publish(data::JumpParams j, std::int64_t t_ns) {
    j.header.stamp_ns = t_ns;
    jump_params_.publish(j);
  }
  std::pair<std::int64_t, int> latest() {
    std::lock_guard<std::mutex> l(mu_);
    return {t_ns_, mode_};
  }

 private:
  fw::Publisher<data::JumpParams>& jump_params_;
  std::mutex mu_;
  std::int64_t t_ns_ = -1;
  int mode_ = -1;
};

// The launcher leads a process group of its own, so signals to the runner's terminal do not
// reach it twice; its output (and its children's) goes to `out_file`.
pid_t spawn(const std::vector<std::string>& argv, const std::string& out_file) {
  process::SpawnSpec spec;
  spec.argv = argv;
  spec.out = process::Stream::file(out_file);
  spec.err_to_out = true;
  spec.own_group = true;
  const process::Spawned s = process::spawn(spec);
  if (!s.started()) std::fprintf(stderr, "%s\n", s.error.c_str());
  return s.pid;
}

pid_t pid_in_launch_log(const std::string& log, const std::string& process) {
  std::smatch m;
  const std::string s = process::read_text_file(log);
  pid_t pid = -1;
  const std::regex re("started " + process + " \\(pid ([0-9]+)\\)");
  for (auto it = std::sregex_iterator(s.begin(), s.end(), re); it != std::sregex_iterator(); ++it)
    pid = std::stoi((*it)[1]);
  return pid;
}

// The state letter of `pid` in /proc/PID/stat (T stopped, Z zombie, ...); 0 once it is gone.
char process_state(pid_t pid) {
  const std::string stat = process::read_text_file("/proc/" + std::to_string(pid) + "/stat");
  const auto paren = stat.rfind(')');
  return paren != std::string::npos && paren + 2 < stat.size() ? stat[paren + 2] : '\0';
}

// Until `pid` has died (a zombie or reaped), at most 2 s: a killed process answers no more.
void wait_gone(pid_t pid) {
  for (int i = 0; i < 200; ++i) {
    const char state = process_state(pid);
    if (state == '\0' || state == 'Z' || state == 'X') return;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

// The last JSON object line of a log holding `key`.
std::string json_line(const std::string& text, const std::string& key) {
  std::string found;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const auto b = line.find('{');
    if (b != std::string::npos && line.find("\"" + key + "\"") != std::string::npos)
      found = line.substr(b);
  }
  return found;
}

double json_number(const std::string& json, const std::string& key, double fallback = NAN) {
  std::smatch m;
  if (std::regex_search(json, m, std::regex("\"" + key + "\": *\"?(-?[0-9.eE+-]+)")))
    return std::stod(m[1]);
  return fallback;
}

// Every signal of the run as DIR/NAME.csv (`t_s,value`, full precision): the series the criteria
// read, for fits and plots outside the runner (the jump's calibration reads them).
void write_signals(const RunData& run, const std::string& dir, std::vector<std::string>& errors) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  for (const auto& [name, series] : run.signals) {
    const std::string file = dir + "/" + name + ".csv";
    std::FILE* f = std::fopen(file.c_str(), "w");
    if (f == nullptr) {
      errors.push_back(file + ": cannot be written");
      return;
    }
    std::fprintf(f, "t_s,%s\n", name.c_str());
    for (std::size_t i = 0; i < series.t.size(); ++i)
      std::fprintf(f, "%.6f,%.9g\n", series.t[i], series.x[i]);
    if (std::fclose(f) != 0) errors.push_back(file + ": write failed");
  }
}

}  // namespace

// Whether the base deployment runs the simulator as a node of a container (sim-single.yaml),
// and its QoS variant.
struct BaseShape {
  bool simulator_composed = false;
  std::string qos_variant;
  std::string supervisor_process;  // the process hosting the supervisor (the command writer)
};
BaseShape base_shape(const Scenario& s, const RunOptions& o) {
  const fs::path p = fs::path(s.deployment).is_absolute() ? fs::path(s.deployment)
                                                          : fs::path(o.source_root) / s.deployment;
  const YAML::Node dep = YAML::LoadFile(p.string())["deployment"];
  BaseShape b;
  if (dep["qos_variant"]) b.qos_variant = dep["qos_variant"].as<std::string>();
  for (const auto& proc : dep["processes"])
    b.simulator_composed =
        b.simulator_composed || (proc["nodes"] && launch::hosts(proc, "simulator"));
  for (const auto& proc : dep["processes"])
    if (launch::hosts(proc, "supervisor")) b.supervisor_process = proc["name"].as<std::string>();
  return b;
}

launch::WrittenDeployment write_deployment(const Scenario& s, const RunOptions& o,
                                           const BaseShape& base) {
  const bool with_operator = s.operator_section && !s.operator_section.IsNull();
  launch::DeploymentOverlay d;
  d.base = s.deployment;
  d.base_origin = {s.file, "scenario.deployment"};
  d.name = "scenario-" + s.name;
  // A run's processes have nothing to save but the recorder (which ends at once on SIGINT):
  // a process slow to stop costs the suite time, not data.
  d.shutdown = launch::ShutdownTimeouts{.sigint_timeout_s = 3, .sigterm_timeout_s = 1};
  d.params.assign(s.stack_params.begin(), s.stack_params.end());
  // Without an operator the supervisor enables itself (sim scenarios of the controllers alone).
  if (!with_operator) d.params.emplace_back("supervisor.setpoint.enable_on_start", "true");
  for (const auto& e : s.events) {
    if (e.kill.empty() && e.stop.empty()) continue;
    // A stopped process may be killed by the launcher as a silent node (2 s without a
    // heartbeat): that is part of the outcome, not the end of the run.
    // The recorder is the runner's own process, not the base's.
    if (!e.kill.empty() && e.kill != "recorder")
      d.non_fatal.push_back({e.kill, {e.location, "scenario.events.kill"}});
    if (!e.stop.empty() && e.stop != "recorder")
      d.non_fatal.push_back({e.stop, {e.location, "scenario.events.stop"}});
    // The simulator stops itself before the event's step; the runner acts, then continues it.
    if (d.simulator.pause_at_s.empty() || d.simulator.pause_at_s.back() != e.t_s)
      d.simulator.pause_at_s.push_back(e.t_s);
  }
  YAML::Node rec;
  rec["name"] = "recorder";
  rec["executable"] = "ascento_recorder";
  rec["params"]["recorder.output"] = o.out_dir + "/recording.mcap";
  rec["params"]["recorder.compression"] = "zstd";
  if (std::any_of(s.events.begin(), s.events.end(),
                  [](const Event& e) { return e.kill == "recorder" || e.stop == "recorder"; }))
    rec["fatal"] = false;
  d.processes.push_back({.entry = rec, .composable = true});
  if (with_operator) d.operator_script = s.operator_section;

  launch::LockstepSimulator& sim = d.simulator;
  sim.seed = s.seed;
  sim.initial_state = s.initial_state;
  sim.duration_s = s.duration_s;
  // The recorder may be behind at the last step: the simulator's writers stay up for it. In one
  // process it has every sample once the last step's publish returns, and the process's end
  // (the end of the deployment) drains its queue.
  sim.end_linger_s = base.simulator_composed ? 0.0 : 1.0;
  sim.disturbances = s.disturbances;
  sim.world_file = s.world_file;
  sim.world = s.world_inline;
  // The recorder is an expected reader of every sensor topic and the ground truth: the
  // simulator does not take step 0 before it has matched, so the recording starts at step 0.
  // The clock's readers: the supervisor (its step ticks), the operator and the recorder; the
  // ToF's: the jump controller and the recorder. Counting them all makes step 0 wait for each.
  for (const auto t : {topics::kImu.name, topics::kWheelState.name, topics::kHipState.name,
                       topics::kGroundTruth.name, topics::kClock.name, topics::kTof.name})
    sim.extra_readers[std::string(t)] = 1;
  sim.count_readers[std::string(topics::kClock.name)] = {"supervisor", "operator_script"};
  sim.count_readers[std::string(topics::kTof.name)] = {"jump"};
  sim.params.assign(s.sim_params.begin(), s.sim_params.end());
  // The supervisor killed or stopped on purpose: the drives do what the drivers' watchdog
  // makes them do (simulator.yaml, missing_command), once its step has gone unanswered for
  // longer than the launcher's silent-node bound (2 s); the scenario's own sim_params win.
  const bool supervisor_fault = std::any_of(s.events.begin(), s.events.end(), [&](const Event& e) {
    return !base.supervisor_process.empty() &&
           (e.kill == base.supervisor_process || e.stop == base.supervisor_process);
  });
  auto set_default = [&](const std::string& key, const std::string& value) {
    if (!s.sim_params.count(key)) sim.params.emplace_back(key, value);
  };
  if (supervisor_fault) {
    set_default("simulator.lockstep.missing_command", "drivers_watchdog");
    set_default("simulator.lockstep.answer_timeout_s", "2.5");
  }
  // The simulator does not end the deployment itself: the runner stops it once the recorder
  // has had time to take the last steps (a recorder stopped at once loses the tail in flight).
  // Composed with the recorder, its end is the deployment's.
  sim.ends_deployment = base.simulator_composed;
  d.note = "Written by `ascento scenario run` for one run; not to be edited.";
  return launch::write_overlaid_deployment(d, o.source_root, o.out_dir);
}

Outcome run_scenario(const Scenario& s, const RunOptions& o) {
  Outcome out;
  out.scenario = s;
  out.out_dir = o.out_dir;
  out.reproduce = o.command_line;
  const auto wall0 = std::chrono::steady_clock::now();
  std::error_code ec;
  fs::remove_all(o.out_dir, ec);
  fs::create_directories(o.out_dir + "/log");
  launch::WrittenDeployment written;
  BaseShape base;
  try {
    base = base_shape(s, o);
    written = write_deployment(s, o, base);
  } catch (const std::exception& e) {
    out.errors.push_back(std::string("deployment: ") + e.what());
    return out;
  }
  const std::string& deployment = written.file;
  auto log_file = [&](const std::string& process) {
    return o.out_dir + "/log/" + written.log_of(process) + ".log";
  };

  fw::ContextOptions co{.process_name = "scenario_runner", .domain_id = o.domain};
  co.qos_variant = base.qos_variant;  // the deployment's: a reliable reader takes no best effort
  auto ctx = std::make_unique<fw::Context>(co);
  auto watcher = std::make_unique<Watcher>(*ctx);
  watcher->activate();

  const auto launched = std::chrono::steady_clock::now();
  const pid_t launcher =
      spawn({o.bin_dir + "/ascento-launch", deployment, "--log-dir", o.out_dir + "/log", "--quiet",
             "--domain", std::to_string(o.domain)},
            o.out_dir + "/launcher.out");
  // Generous: a loaded 2-core machine runs the split stack at about real time.
  const double wall_limit_s = 90 + 20 * s.duration_s;
  std::size_t next_event = 0;
  std::vector<const Event*> signals;  // kill and stop events, in time order
  for (const auto& e : s.events)
    if (!e.kill.empty() || !e.stop.empty()) signals.push_back(&e);
  // Processes a `stop` event stopped, and when they are continued.
  std::vector<std::pair<pid_t, std::chrono::steady_clock::time_point>> stopped;
  std::size_t next_signal = 0;
  pid_t sim_pid = -1;
  const std::string launch_log = o.out_dir + "/log/launch.log";
  int status = -1, sim_status = -1;
  std::chrono::steady_clock::time_point sim_exit_seen;
  const std::regex sim_exit("\\] " + written.simulator_process +
                            R"( \(pid [0-9]+\) exited with status ([0-9]+))");
  bool timed_out = false;
  const bool tty = isatty(2);
  auto last_print = std::chrono::steady_clock::now() - std::chrono::seconds(10);
  std::string last_line;
  while (true) {
    int st = 0;
    const pid_t r = waitpid(launcher, &st, WNOHANG);
    if (r == launcher) {
      status = process::exit_code(st);
      break;
    }
    const auto now = std::chrono::steady_clock::now();
    const double wall = std::chrono::duration<double>(now - wall0).count();
    if (sim_status < 0) {
      std::smatch m;
      const std::string log = process::read_text_file(o.out_dir + "/log/launch.log");
      if (std::regex_search(log, m, sim_exit)) {
        sim_status = std::stoi(m[1]);
        sim_exit_seen = now;
      }
    } else if (now - sim_exit_seen > std::chrono::milliseconds(500) && !timed_out) {
      // The simulator lingered 1 s after its last step for the recorder; 0.5 s more for the
      // components' last samples. The recording's end is checked below, so a recorder that
      // needed longer shows as a failure.
      timed_out = true;
      ::kill(launcher, SIGINT);
    }
    const auto [t_ns, mode] = watcher->latest();
    const double t = t_ns / 1e9;
    // Kills and stops happen while the simulator has stopped itself before their step
    // (pause_at_s): at that step exactly, however late this loop looks.
    if (next_signal < signals.size()) {
      if (sim_pid <= 0) sim_pid = pid_in_launch_log(launch_log, written.simulator_process);
      if (sim_pid > 0 && process_state(sim_pid) == 'T') {
        const double at = signals[next_signal]->t_s;
        for (; next_signal < signals.size() && signals[next_signal]->t_s == at; ++next_signal) {
          const Event& e = *signals[next_signal];
          const std::string& name = e.kill.empty() ? e.stop : e.kill;
          const pid_t victim = pid_in_launch_log(launch_log, name);
          if (victim <= 0) {
            out.errors.push_back("event at " + std::to_string(e.t_s) + " s: no pid of '" + name +
                                 "' in the launch log");
          } else if (!e.kill.empty()) {
            ::kill(victim, SIGKILL);
            wait_gone(victim);
            std::fprintf(stderr, "%s[%s] t = %.3f s: killed %s (pid %d) before that step\n",
                         tty ? "\n" : "", s.name.c_str(), e.t_s, name.c_str(), victim);
          } else {
            ::kill(victim, SIGSTOP);
            const auto wait = std::chrono::duration<double>(e.stop_for_s);
            stopped.emplace_back(
                victim,
                now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(wait));
            std::fprintf(stderr,
                         "%s[%s] t = %.3f s: stopped %s (pid %d) before that step, for %.2f s "
                         "of wall time\n",
                         tty ? "\n" : "", s.name.c_str(), e.t_s, name.c_str(), victim,
                         e.stop_for_s);
          }
        }
        ::kill(sim_pid, SIGCONT);
      }
    }
    for (auto it = stopped.begin(); it != stopped.end();) {
      if (now < it->second) {
        ++it;
        continue;
      }
      ::kill(it->first, SIGCONT);
      it = stopped.erase(it);
    }
    if (sim_status >= 0 || timed_out) {  // the run ends: nothing stays stopped through it
      for (const auto& [pid, until] : stopped) ::kill(pid, SIGCONT);
      stopped.clear();
    }
    while (next_event < s.events.size() && t_ns >= 0 && t >= s.events[next_event].t_s) {
      const auto& e = s.events[next_event++];
      if (e.jump_params) watcher->publish(*e.jump_params, t_ns);
    }
    if (o.progress && (tty || now - last_print > std::chrono::seconds(10))) {
      char line[200];
      std::snprintf(line, sizeof line, "[%s] sim %5.1f / %.1f s  mode %-12s wall %5.1f s",
                    s.name.c_str(), std::max(0.0, t), s.duration_s,
                    t_ns < 0 ? "starting" : mode_name(mode).c_str(), wall);
      if (tty)
        std::fprintf(stderr, "\r%s", line);
      else if (line != last_line)
        std::fprintf(stderr, "%s\n", line);
      last_line = line;
      last_print = now;
    }
    if (wall > wall_limit_s && !timed_out && sim_status < 0) {
      timed_out = true;
      out.errors.push_back("no end after " + std::to_string(static_cast<int>(wall_limit_s)) +
                           " s wall: stopped (SIGINT to the launcher)");
      ::kill(launcher, SIGINT);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (o.progress && tty) std::fprintf(stderr, "\n");
  auto since = [](std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  };
  out.launch_s = since(launched);
  watcher->shutdown();
  watcher.reset();
  ctx.reset();

  // What the processes said at the end.
  const std::string sim_json =
      json_line(process::read_text_file(log_file(written.simulator_process)), "sim_time_s");
  const std::string rec_json =
      json_line(process::read_text_file(log_file("recorder")), "lost_total");
  out.real_time_factor = json_number(sim_json, "real_time_factor", 0);
  out.stepping_s = json_number(sim_json, "wall_s", 0);
  const auto evaluating = std::chrono::steady_clock::now();
  const double sim_end = json_number(sim_json, "sim_time_s", 0);
  Result done{.name = "run completed",
              .why = "the simulator ran the whole duration and the launcher ended cleanly",
              .location = s.file};
  done.value = sim_end;
  char b[160];
  std::snprintf(b, sizeof b, "%.2f s simulated, simulator status %d, launcher status %d", sim_end,
                sim_status, status);
  done.measured = b;
  std::snprintf(b, sizeof b, "%.2f s, status 0", s.duration_s);
  done.expected = b;
  done.pass = status == 0 && sim_status == 0 && !sim_json.empty() && sim_end >= s.duration_s - 1e-6;
  out.completed = done.pass;
  {
    static const std::regex hash(R"re("state_hash": "([0-9a-f]+)")re");
    std::smatch m;
    if (std::regex_search(sim_json, m, hash)) out.state_hash = m[1];
  }
  if (!done.pass) {
    const std::string launch_log = process::read_text_file(o.out_dir + "/log/launch.log");
    std::istringstream in(launch_log);
    std::string line, tail;
    static const std::regex exited(R"(\] (\S+) \(pid [0-9]+\) exited with status ([0-9]+))");
    std::set<std::string> reported;
    while (std::getline(in, line)) {
      if (line.find("exited") != std::string::npos || line.find("fail") != std::string::npos)
        tail = line;
      // A process that failed by itself (not stopped by the launcher's SIGINT): its last words.
      std::smatch m;
      if (std::regex_search(line, m, exited) && m[2] != "0" && m[2] != "130" &&
          !reported.count(m[1])) {
        reported.insert(m[1]);
        std::istringstream log(process::read_text_file(log_file(m[1].str())));
        std::string l, last;
        while (std::getline(log, l))
          if (!l.empty()) last = l;
        out.errors.push_back(m[1].str() + " exited with status " + m[2].str() + ": " + last);
      }
    }
    if (!tail.empty()) out.errors.push_back("launcher: " + tail);
  }

  RunData run;
  bool have_recording = false;
  try {
    std::vector<std::string> problems;
    run = read_recording(o.out_dir + "/recording.mcap", &problems);
    for (const auto& p : problems) out.errors.push_back("recording: " + p);
    add_drives_safe(run, json_number(sim_json, "drivers_watchdog_safe_at_s"));
    have_recording = true;
  } catch (const std::exception& e) {
    out.errors.push_back(std::string("recording: ") + e.what());
  }
  out.sim_s = run.end_s;
  if (o.keep_data && have_recording) out.data = std::make_shared<const RunData>(run);
  out.results = have_recording ? evaluate(s, run) : std::vector<Result>{};
  if (!have_recording) {
    for (const auto& c : s.criteria) {
      Result r = evaluate(c, RunData{});  // names the bound
      r.pass = false;
      r.measured = "no recording";
      out.results.push_back(r);
    }
  }
  // Lockstep recordings must be whole: a lost sample would make the criteria lie.
  Result lossless{
      .name = "recording complete",
      .why =
          "the recorder lost no sample and has every step (lockstep: reliable QoS between "
          "processes, synchronous delivery within one)",
      .location = s.file};
  const auto lt = run.recorder_summary.find("lost_total");
  if (lt != run.recorder_summary.end()) {
    // Every step from 0 to the last one (stamped one period before the duration), and no
    // sample lost on any topic the criteria and plots read. Heartbeats are wall-clock liveness
    // messages of every process (the runner's too), outside the lockstep loop: a lost one is
    // reported, not counted.
    const bool whole = run.start_s <= 0.0005 && run.end_s >= s.duration_s - 0.0015;
    static const std::regex lost(R"(dds_lost=([0-9]+) seq_gaps=([0-9]+))");
    double counted = run.recorder_summary.count("queue_drops")
                         ? std::stod(run.recorder_summary["queue_drops"])
                         : 0;
    std::string where;
    for (const auto& [k, v] : run.recorder_summary) {
      std::smatch m;
      if (k.rfind("topic.", 0) != 0 || !std::regex_search(v, m, lost) ||
          (m[1] == "0" && m[2] == "0"))
        continue;
      const double n = std::max(std::stod(m[1]), std::stod(m[2]));
      const bool heartbeat = k == "topic.rt/heartbeat";
      if (!heartbeat) counted += n;
      where += "; " + k.substr(6) + (heartbeat ? " (not counted) " : " ") + v;
    }
    lossless.value = counted;
    char span[96];
    std::snprintf(span, sizeof span, " lost of %s, ground truth %.3f to %.3f s",
                  run.recorder_summary["received"].c_str(), run.start_s, run.end_s);
    lossless.measured = std::to_string(static_cast<long long>(counted)) + span + where;
    lossless.pass = counted == 0 && whole;
  } else {
    lossless.value = NAN;
    lossless.measured = rec_json.empty()
                            ? "no recorder summary"
                            : "lost_total " + std::to_string(json_number(rec_json, "lost_total"));
    lossless.pass = false;
  }
  char want[96];
  std::snprintf(want, sizeof want, "0 lost, 0.000 to %.3f s", s.duration_s - 0.001);
  lossless.expected = want;
  out.results.push_back(done);
  out.results.push_back(lossless);

  if (have_recording && o.signals) write_signals(run, o.out_dir + "/signals", out.errors);
  out.evaluate_s = since(evaluating);
  const auto plotting = std::chrono::steady_clock::now();
  if (have_recording) {
    fs::create_directories(o.out_dir + "/plots");
    std::vector<std::string> plot_errors;
    out.plots = write_plots(s, run, o.out_dir + "/plots", plot_errors);
    for (const auto& e : plot_errors) out.errors.push_back(e);
  }
  out.plots_s = since(plotting);
  out.pass = out.errors.empty();
  for (const auto& r : out.results) out.pass = out.pass && r.pass;
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  out.recording = fs::exists(o.out_dir + "/recording.mcap") ? o.out_dir + "/recording.mcap" : "";
  if (out.pass && !o.keep && !out.recording.empty()) {
    fs::remove(out.recording, ec);
    out.recording.clear();
  }
  std::ofstream(o.out_dir + "/report.txt") << text_report(out);
  std::ofstream(o.out_dir + "/report.json") << json_report(out) << "\n";
  std::ofstream(o.out_dir + "/junit.xml") << junit_xml({out});
  return out;
}

}  // namespace ascento::scenario
