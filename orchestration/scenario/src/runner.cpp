#include "ascento/scenario/runner.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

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
#include "ascento/framework/params.hpp"
#include "ascento/framework/process.hpp"
#include "ascento/topics.hpp"

namespace fs = std::filesystem;

namespace ascento::scenario {
namespace {

void write_yaml(const std::string& file, const YAML::Node& n) {
  YAML::Emitter e;
  e << n;
  std::ofstream out(file);
  out << "# Written by `ascento scenario run` for one run; not to be edited.\n"
      << e.c_str() << "\n";
  if (!out) throw std::runtime_error("cannot write " + file);
}

std::string absolute(const std::string& root, const std::string& p) {
  return fs::path(p).is_absolute() ? p : (fs::path(root) / p).string();
}

// The base deployment's processes: the simulator (executable ascento_sim) and the rest.
bool is_simulator(const YAML::Node& p) {
  return p["executable"] && p["executable"].as<std::string>() == "ascento_sim";
}

// Whether process `p` hosts the node whose parameter section is `section` (a container lists its
// node types; a single-node executable is named ascento_<type>).
bool hosts(const YAML::Node& p, const std::string& section) {
  if (p["nodes"]) {
    for (const auto& n : p["nodes"]) {
      const auto v = n.as<std::string>();
      const auto colon = v.find(':');
      if (v.substr(0, colon) == section ||
          (colon != std::string::npos && v.substr(colon + 1) == section))
        return true;
    }
    return false;
  }
  return p["executable"] && p["executable"].as<std::string>() == "ascento_" + section;
}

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

}  // namespace

std::string write_deployment(const Scenario& s, const RunOptions& o) {
  const std::string& root = o.source_root;
  const std::string dir = o.out_dir;
  YAML::Node base = YAML::LoadFile(absolute(root, s.deployment));
  YAML::Node dep = base["deployment"];
  if (!dep || !dep["processes"] || !dep["processes"].IsSequence())
    throw params::ConfigError(s.file, "scenario.deployment",
                              s.deployment + " has no deployment.processes");
  dep["name"] = "scenario-" + s.name;
  dep["qos_variant"] = "reliable";  // lockstep: every sample is a step of the loop
  // A run's processes have nothing to save but the recorder (which ends at once on SIGINT):
  // a process slow to stop costs the suite time, not data.
  if (!dep["shutdown"]) {
    dep["shutdown"]["sigint_timeout_s"] = 3;
    dep["shutdown"]["sigterm_timeout_s"] = 1;
  }

  // The world and the simulator's scenario settings.
  std::string world = absolute(root, s.world_file);
  if (s.world_file.empty()) {
    YAML::Node w;
    w["world"] = s.world_inline;
    world = dir + "/world.yaml";
    write_yaml(world, w);
  }
  YAML::Node simfile = YAML::LoadFile(absolute(root, "config/simulator.yaml"));
  YAML::Node sim = simfile["simulator"];
  sim["mode"] = "lockstep";
  sim["seed"] = s.seed;
  sim["initial_state"] = s.initial_state;
  sim["duration_s"] = s.duration_s;
  // The recorder may be behind at the last step: the simulator's writers stay up for it.
  sim["lockstep"]["end_linger_s"] = 1.0;
  if (s.disturbances && s.disturbances.IsSequence()) sim["disturbances"] = s.disturbances;

  std::set<std::string> names;
  std::vector<std::string> components;
  YAML::Node procs = dep["processes"];
  YAML::Node sim_proc;
  for (std::size_t i = 0; i < procs.size(); ++i) {
    YAML::Node p = procs[i];
    const auto name = p["name"].as<std::string>();
    names.insert(name);
    if (is_simulator(p)) {
      sim_proc = p;
      continue;
    }
    components.push_back(name);
    for (const auto& [k, v] : s.stack_params)
      if (hosts(p, k.substr(0, k.find('.')))) p["params"][k] = v;
    // Without an operator the supervisor enables itself (sim scenarios of the controllers alone).
    if (!s.operator_section && hosts(p, "supervisor"))
      p["params"]["supervisor.setpoint.enable_on_start"] = "true";
  }
  if (!sim_proc)
    throw params::ConfigError(s.file, "scenario.deployment",
                              s.deployment + " has no ascento_sim process");
  for (const auto& e : s.events) {
    if (e.kill.empty()) continue;
    if (!names.count(e.kill)) {
      std::string have;
      for (const auto& n : names) have += (have.empty() ? "" : ", ") + n;
      throw params::ConfigError(e.location, "scenario.events.kill",
                                "the deployment " + s.deployment + " has no process '" + e.kill +
                                    "' (processes: " + have + ")");
    }
    for (std::size_t i = 0; i < procs.size(); ++i)
      if (procs[i]["name"].as<std::string>() == e.kill) procs[i]["fatal"] = false;
  }

  // The recorder is an expected reader of every sensor topic and the ground truth: the
  // simulator does not take step 0 before it has matched, so the recording starts at step 0.
  // Counts the base deployment sets in the simulator's params are raised there.
  YAML::Node er = sim["lockstep"]["expect_readers"];
  std::map<std::string, int> expect;
  for (const auto& kv : er) expect[kv.first.as<std::string>()] = kv.second.as<int>();
  for (const auto t : {topics::kImu.name, topics::kWheelState.name, topics::kHipState.name}) {
    expect.emplace(t, 0);
  }
  expect.emplace(topics::kGroundTruth.name, 0);
  std::map<std::string, int> in_params;
  if (sim_proc["params"]) {
    for (const auto& kv : sim_proc["params"]) {
      const auto k = kv.first.as<std::string>();
      const std::string prefix = "simulator.lockstep.expect_readers.";
      if (k.rfind(prefix, 0) == 0)
        in_params[k.substr(prefix.size())] = std::stoi(kv.second.as<std::string>());
    }
  }
  // The clock's readers: the supervisor (its step ticks), the operator and the recorder; the
  // ToF's: the jump controller and the recorder. Counting them all makes step 0 wait for each.
  int supervisors = 0, jumps = 0;
  for (std::size_t i = 0; i < procs.size(); ++i) {
    supervisors += hosts(procs[i], "supervisor") ? 1 : 0;
    jumps += hosts(procs[i], "jump") ? 1 : 0;
  }
  const std::string clock(topics::kClock.name), tof(topics::kTof.name);
  expect[clock] =
      std::max(expect.count(clock) ? expect[clock] : 0, supervisors + (s.operator_section ? 1 : 0));
  expect[tof] = std::max(expect.count(tof) ? expect[tof] : 0, jumps);
  for (auto& [t, n] : expect) {
    if (in_params.count(t))
      sim_proc["params"]["simulator.lockstep.expect_readers." + t] =
          std::to_string(in_params[t] + 1);
    else
      er[t] = n + 1;
  }
  // The scenario's values win over the base deployment's overrides of the same keys.
  if (sim_proc["params"]) {
    for (const char* k :
         {"simulator.seed", "simulator.initial_state", "simulator.duration_s", "simulator.mode"})
      sim_proc["params"].remove(k);
  }
  for (const auto& [k, v] : s.sim_params) sim_proc["params"][k] = v;
  YAML::Node sim_out;
  sim_out["simulator"] = sim;
  write_yaml(dir + "/simulator.yaml", sim_out);
  YAML::Node cfg(YAML::NodeType::Sequence);
  for (const auto& c : sim_proc["config"]) {
    const auto path = c.as<std::string>();
    if (path == "config/simulator.yaml")
      cfg.push_back(dir + "/simulator.yaml");
    else if (path.rfind("sim/worlds/", 0) == 0)
      cfg.push_back(world);
    else
      cfg.push_back(absolute(root, path));
  }
  sim_proc["config"] = cfg;
  // The simulator does not end the deployment itself: the runner stops it once the recorder
  // has had time to take the last steps (a recorder stopped at once loses the tail in flight).
  sim_proc["ends_deployment"] = false;
  YAML::Node after(YAML::NodeType::Sequence);
  for (const auto& c : components) after.push_back(c);
  after.push_back("recorder");

  // The recorder, and the scripted operator.
  YAML::Node rec;
  rec["name"] = "recorder";
  rec["executable"] = "ascento_recorder";
  rec["params"]["recorder.output"] = dir + "/recording.mcap";
  rec["params"]["recorder.compression"] = "zstd";
  procs.push_back(rec);
  if (s.operator_section) {
    YAML::Node op;
    op["operator_script"] = s.operator_section;
    write_yaml(dir + "/operator.yaml", op);
    YAML::Node p;
    p["name"] = "operator";
    p["executable"] = "ascento_operator_script";
    p["args"].push_back("--sim-time");
    p["config"].push_back(dir + "/operator.yaml");
    procs.push_back(p);
    after.push_back("operator");
  }
  sim_proc["after"] = after;
  // The simulator last: the launcher starts processes in dependency order anyway.
  YAML::Node ordered(YAML::NodeType::Sequence);
  for (std::size_t i = 0; i < procs.size(); ++i)
    if (!is_simulator(procs[i])) ordered.push_back(procs[i]);
  ordered.push_back(sim_proc);
  dep["processes"] = ordered;
  YAML::Node out;
  out["deployment"] = dep;
  std::string file = dir + "/deployment.yaml";
  write_yaml(file, out);
  return file;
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
  std::string deployment;
  try {
    deployment = write_deployment(s, o);
  } catch (const std::exception& e) {
    out.errors.push_back(std::string("deployment: ") + e.what());
    return out;
  }

  fw::ContextOptions co{.process_name = "scenario_runner", .domain_id = o.domain};
  co.qos_variant = "reliable";
  auto ctx = std::make_unique<fw::Context>(co);
  auto watcher = std::make_unique<Watcher>(*ctx);
  watcher->activate();

  const pid_t launcher =
      spawn({o.bin_dir + "/ascento-launch", deployment, "--log-dir", o.out_dir + "/log", "--quiet",
             "--domain", std::to_string(o.domain)},
            o.out_dir + "/launcher.out");
  // Generous: a loaded 2-core machine runs the split stack at about real time.
  const double wall_limit_s = 90 + 20 * s.duration_s;
  std::size_t next_event = 0;
  int status = -1, sim_status = -1;
  std::chrono::steady_clock::time_point sim_exit_seen;
  static const std::regex sim_exit(R"(\] simulator \(pid [0-9]+\) exited with status ([0-9]+))");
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
    while (next_event < s.events.size() && t_ns >= 0 && t >= s.events[next_event].t_s) {
      const auto& e = s.events[next_event++];
      if (e.jump_params) {
        watcher->publish(*e.jump_params, t_ns);
        continue;
      }
      const pid_t victim = pid_in_launch_log(o.out_dir + "/log/launch.log", e.kill);
      if (victim > 0) {
        ::kill(victim, SIGKILL);
        std::fprintf(stderr, "%s[%s] t = %.2f s: killed %s (pid %d)\n", tty ? "\n" : "",
                     s.name.c_str(), t, e.kill.c_str(), victim);
      } else {
        out.errors.push_back("event at " + std::to_string(e.t_s) + " s: no pid of '" + e.kill +
                             "' in the launch log");
      }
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
  watcher->shutdown();
  watcher.reset();
  ctx.reset();

  // What the processes said at the end.
  const std::string sim_json =
      json_line(process::read_text_file(o.out_dir + "/log/simulator.log"), "sim_time_s");
  const std::string rec_json =
      json_line(process::read_text_file(o.out_dir + "/log/recorder.log"), "lost_total");
  out.real_time_factor = json_number(sim_json, "real_time_factor", 0);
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
        std::istringstream log(process::read_text_file(o.out_dir + "/log/" + m[1].str() + ".log"));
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
    have_recording = true;
  } catch (const std::exception& e) {
    out.errors.push_back(std::string("recording: ") + e.what());
  }
  out.sim_s = run.end_s;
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
  Result lossless{.name = "recording complete",
                  .why = "the recorder lost no sample and has every step (lockstep, reliable QoS)",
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

  if (have_recording) {
    fs::create_directories(o.out_dir + "/plots");
    std::vector<std::string> plot_errors;
    out.plots = write_plots(s, run, o.out_dir + "/plots", plot_errors);
    for (const auto& e : plot_errors) out.errors.push_back(e);
  }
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
