#include "ascento/launch/launcher.hpp"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <systemd/sd-daemon.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>

#include "ascento/framework/clock.hpp"
#include "ascento/framework/context.hpp"
#include "ascento/framework/node.hpp"
#include "ascento/framework/process.hpp"
#include "ascento/framework/shm_cleanup.hpp"
#include "ascento/framework/signals.hpp"

extern char** environ;

namespace ascento::launch {
namespace fs = std::filesystem;

namespace {

double now_s() { return static_cast<double>(fw::monotonic_ns()) / 1e9; }

// Local time with milliseconds: start-up and shutdown take fractions of a second.
std::string timestamp() {
  char buf[32];
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  std::tm tm{};
  localtime_r(&ts.tv_sec, &tm);
  const std::size_t n = std::strftime(buf, sizeof(buf), "%H:%M:%S", &tm);
  std::snprintf(buf + n, sizeof(buf) - n, ".%03ld", ts.tv_nsec / 1'000'000);
  return buf;
}

enum class State { kWaiting, kStarting, kReady, kDone, kFailed, kRemote };

struct Beat {
  double time = 0;
  data::NodeState state = data::NodeState::kConfiguring;
  std::uint32_t pid = 0;
};

struct Child {
  ProcessSpec spec;
  bool local = true;
  State state = State::kWaiting;
  pid_t pid = -1;
  pid_t pgid = -1;  // the child leads its own process group: what it forks goes with it
  int out_fd = -1, err_fd = -1;
  std::string out_partial, err_partial;
  int restarts = 0;
  double start_time = 0;
  double earliest_start = 0;
  bool stall_reported = false;
  std::ofstream log;
};

// Heartbeats seen, by node name (written on the DDS thread, read by the loop).
class HeartbeatBoard {
 public:
  void put(const std::string& name, data::NodeState state, std::uint32_t pid) {
    std::lock_guard<std::mutex> l(m_);
    beats_[name] = {now_s(), state, pid};
  }
  std::optional<Beat> get(const std::string& name) {
    std::lock_guard<std::mutex> l(m_);
    auto it = beats_.find(name);
    if (it == beats_.end()) return std::nullopt;
    return it->second;
  }
  // The latest heartbeat of any node of process `pid`, and that node's name.
  std::optional<std::pair<std::string, Beat>> by_pid(std::uint32_t pid) {
    std::lock_guard<std::mutex> l(m_);
    std::optional<std::pair<std::string, Beat>> out;
    for (const auto& [n, b] : beats_) {
      if (b.pid == pid && (!out || b.time > out->second.time)) out = std::make_pair(n, b);
    }
    return out;
  }

 private:
  std::mutex m_;
  std::map<std::string, Beat> beats_;
};

class Watcher final : public fw::Node {
 public:
  Watcher(fw::Context& ctx, HeartbeatBoard& board) : Node(ctx, "launcher"), board_(board) {
    subscribe(topics::kHeartbeat, [this](const data::Heartbeat& hb, const fw::SampleMeta&) {
      board_.put(std::string(hb.name.view()), hb.state, hb.pid);
    });
  }

 private:
  HeartbeatBoard& board_;
};

class Launcher {
 public:
  Launcher(const Deployment& d, const LaunchOptions& o) : d_(d), o_(o) {}
  int run();

 private:
  void say(const std::string& what) {
    std::printf("[launch %s] %s\n", timestamp().c_str(), what.c_str());
    std::fflush(stdout);
    if (launch_log_) launch_log_ << "[" << timestamp() << "] " << what << std::endl;
  }
  bool deps_ready(const Child& c) const;
  bool start(Child& c);
  void pump_output(Child& c, bool final_read);
  void emit_lines(Child& c, std::string& partial, const char* data, std::size_t n, bool is_err);
  void reap();
  void on_exit(Child& c, int status);
  void check_readiness_and_health(HeartbeatBoard& board);
  void bring_down(int code, const std::string& why);
  void shutdown_all();
  Child* by_pid(pid_t pid);
  std::vector<std::string> environment(const Child& c) const;

  const Deployment& d_;
  LaunchOptions o_;
  std::vector<std::unique_ptr<Child>> children_;
  std::ofstream launch_log_;
  bool stopping_ = false;
  int exit_code_ = 0;
  int domain_ = 0;
  bool notified_ready_ = false;
};

std::vector<std::string> Launcher::environment(const Child& c) const {
  std::map<std::string, std::string> env;
  for (char** e = environ; *e; ++e) {
    const std::string s = *e;
    const auto eq = s.find('=');
    if (eq != std::string::npos) env[s.substr(0, eq)] = s.substr(eq + 1);
  }
  // systemd's notification socket belongs to the launcher, not to its children.
  env.erase("NOTIFY_SOCKET");
  env.erase("WATCHDOG_USEC");
  env.erase("WATCHDOG_PID");
  for (const auto& [k, v] : d_.env) env[k] = v;
  env["ASCENTO_DOMAIN_ID"] = std::to_string(domain_);
  env["ASCENTO_PARTICIPANT_PROFILE"] = d_.participant_profile;
  if (!d_.qos_variant.empty()) env["ASCENTO_QOS_VARIANT"] = d_.qos_variant;
  if (!o_.qos_file.empty()) env["ASCENTO_QOS_FILE"] = o_.qos_file;
  if (c.spec.realtime.mlockall) env["ASCENTO_MLOCKALL"] = "1";
  env["ASCENTO_PROCESS_NAME"] = c.spec.name;
  if (!d_.security_dir.empty()) {
    env["ASCENTO_SECURITY_DIR"] = d_.security_dir;
    env["ASCENTO_SECURITY_IDENTITY"] = c.spec.name;
  }
  for (const auto& [k, v] : c.spec.env) env[k] = v;
  std::vector<std::string> out;
  out.reserve(env.size());
  for (const auto& [k, v] : env) out.push_back(k + "=" + v);
  return out;
}

bool Launcher::deps_ready(const Child& c) const {
  for (const auto& a : c.spec.after) {
    for (const auto& o : children_) {
      if (o->spec.name == a && o->state != State::kReady && o->state != State::kDone) return false;
    }
  }
  return true;
}

bool Launcher::start(Child& c) {
  const auto argv = command_line(c.spec, o_.bin_dir);
  process::SpawnSpec spec;
  spec.argv = argv;
  spec.env = environment(c);
  spec.inherit_env = false;
  spec.out = process::Stream::pipe();
  spec.err = process::Stream::pipe();
  spec.stdin_null = true;
  spec.own_group = true;
  spec.die_with_parent = true;
  spec.cpus = c.spec.realtime.cpus;
  spec.fifo_priority = c.spec.realtime.priority;
  const process::Spawned s = process::spawn(spec);
  for (const auto& w : s.warnings) say(c.spec.name + ": " + w);
  if (!s.started()) {
    say(c.spec.name + ": " + s.error);
    return false;
  }
  const pid_t pid = s.pid;
  fcntl(s.out_fd, F_SETFL, O_NONBLOCK);
  fcntl(s.err_fd, F_SETFL, O_NONBLOCK);
  c.pid = pid;
  c.pgid = pid;
  c.out_fd = s.out_fd;
  c.err_fd = s.err_fd;
  c.start_time = now_s();
  c.stall_reported = false;
  c.state = c.spec.ready == Readiness::kStarted ? State::kReady : State::kStarting;
  std::string cmd;
  for (const auto& a : argv) cmd += (cmd.empty() ? "" : " ") + a;
  say("started " + c.spec.name + " (pid " + std::to_string(pid) + "): " + cmd);
  if (c.state == State::kReady) say(c.spec.name + " is ready (started)");
  return true;
}

void Launcher::emit_lines(Child& c, std::string& partial, const char* data, std::size_t n,
                          bool is_err) {
  partial.append(data, n);
  std::size_t pos;
  while ((pos = partial.find('\n')) != std::string::npos) {
    const std::string line = partial.substr(0, pos);
    partial.erase(0, pos + 1);
    if (!o_.quiet) {
      std::printf("[%s] %s\n", c.spec.name.c_str(), line.c_str());
    }
    c.log << (is_err ? "E " : "O ") << line << "\n";
  }
  c.log.flush();
  if (!o_.quiet) std::fflush(stdout);
}

void Launcher::pump_output(Child& c, bool final_read) {
  char buf[4096];
  for (int* fd : {&c.out_fd, &c.err_fd}) {
    if (*fd < 0) continue;
    while (true) {
      const ssize_t n = read(*fd, buf, sizeof(buf));
      if (n > 0) {
        emit_lines(c, fd == &c.out_fd ? c.out_partial : c.err_partial, buf,
                   static_cast<std::size_t>(n), fd == &c.err_fd);
        continue;
      }
      if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR) || final_read) {
        if (n == 0 || final_read) {
          std::string& partial = fd == &c.out_fd ? c.out_partial : c.err_partial;
          if (!partial.empty()) emit_lines(c, partial, "\n", 1, fd == &c.err_fd);
          close(*fd);
          *fd = -1;
        }
      }
      break;
    }
  }
}

Child* Launcher::by_pid(pid_t pid) {
  for (auto& c : children_) {
    if (c->pid == pid) return c.get();
  }
  return nullptr;
}

void Launcher::reap() {
  while (true) {
    int st = 0;
    const pid_t pid = waitpid(-1, &st, WNOHANG);
    if (pid <= 0) return;
    Child* c = by_pid(pid);
    if (!c) continue;
    pump_output(*c, true);
    const int status = process::exit_code(st);
    on_exit(*c, status);
  }
}

void Launcher::on_exit(Child& c, int status) {
  const pid_t pid = c.pid;
  c.pid = -1;
  // Anything the process left running in its group (its own children) goes with it.
  if (c.pgid > 0) kill(-c.pgid, SIGKILL);
  // Data-sharing and shared-memory files of a dead process are nobody else's to remove.
  const auto removed = fw::remove_stale_fastdds_shm({.dir = "/dev/shm", .min_age_s = 0.5});
  std::string what = c.spec.name + " (pid " + std::to_string(pid) + ") exited with status " +
                     std::to_string(status);
  if (status > 128) what += " (signal " + std::to_string(status - 128) + ")";
  if (!removed.empty())
    what += "; removed " + std::to_string(removed.size()) + " stale shared-memory files";
  say(what);
  if (stopping_) {
    c.state = State::kDone;
    return;
  }
  if (c.spec.ends_deployment) {
    c.state = State::kDone;
    bring_down(status, c.spec.name + " ended the deployment");
    return;
  }
  if (status == 0) {
    c.state = State::kDone;
    if (c.spec.ready == Readiness::kExited) say(c.spec.name + " is ready (exited)");
    return;
  }
  if (c.spec.respawn == RespawnPolicy::kOnFailure && c.restarts < c.spec.max_restarts) {
    const double delay = c.spec.backoff_s * std::pow(2.0, c.restarts);
    ++c.restarts;
    c.state = State::kWaiting;
    c.earliest_start = now_s() + delay;
    say("respawning " + c.spec.name + " in " + std::to_string(delay).substr(0, 5) + " s (restart " +
        std::to_string(c.restarts) + " of " + std::to_string(c.spec.max_restarts) + ")");
    return;
  }
  c.state = State::kFailed;
  if (c.spec.fatal) {
    bring_down(1, c.spec.name + " failed" +
                      (c.spec.respawn == RespawnPolicy::kOnFailure
                           ? " after " + std::to_string(c.restarts) + " restarts"
                           : "") +
                      " and is fatal to the deployment");
  } else {
    say(c.spec.name + " failed; not fatal, the deployment goes on without it");
  }
}

void Launcher::bring_down(int code, const std::string& why) {
  if (stopping_) return;
  say("shutting down: " + why);
  exit_code_ = code;
  stopping_ = true;
}

// The nodes whose heartbeats stand for the process: those it lists, or, for a local process that
// lists none, whichever node beats with its pid (a single-node executable names its node itself).
std::vector<std::string> beat_names(const Child& c, HeartbeatBoard& board) {
  if (!c.spec.nodes.empty() || !c.local) return c.spec.heartbeat_names();
  if (c.pid > 0) {
    if (const auto b = board.by_pid(static_cast<std::uint32_t>(c.pid))) return {b->first};
  }
  return {c.spec.name + " (no heartbeat yet)"};
}

void Launcher::check_readiness_and_health(HeartbeatBoard& board) {
  const double t = now_s();
  for (auto& cp : children_) {
    Child& c = *cp;
    if (c.state == State::kStarting ||
        (c.state == State::kRemote && c.spec.ready == Readiness::kHeartbeat)) {
      if (c.spec.ready == Readiness::kExited) {
        // Ready when it exits with status 0 (handled in on_exit); time-out below.
      } else {
        bool all = true;
        for (const auto& n : beat_names(c, board)) {
          const auto b = board.get(n);
          const bool mine =
              c.local ? (b && b->pid == static_cast<std::uint32_t>(c.pid)) : b.has_value();
          if (!mine || b->state != data::NodeState::kActive || b->time < c.start_time) all = false;
        }
        if (all) {
          c.state = State::kReady;
          say(c.spec.name + " is ready (heartbeat" + (c.local ? "" : ", remote") + ")");
          continue;
        }
      }
      if (c.local && t - c.start_time > c.spec.ready_timeout_s) {
        say(c.spec.name + " not ready after " +
            std::to_string(c.spec.ready_timeout_s).substr(0, 5) + " s: killing it");
        if (c.pid > 0) kill(-c.pid, SIGKILL);
        c.start_time = t + 1e9;  // report once; the exit is handled by reap()
      }
    }
    if (c.state == State::kReady && c.local && c.spec.ready == Readiness::kHeartbeat && c.pid > 0) {
      for (const auto& n : beat_names(c, board)) {
        const auto b = board.get(n);
        if (b && t - b->time > c.spec.heartbeat_timeout_s && !c.stall_reported) {
          c.stall_reported = true;
          say(c.spec.name + ": node " + n + " stopped beating (" +
              std::to_string(t - b->time).substr(0, 5) + " s)");
          if (c.spec.respawn == RespawnPolicy::kOnFailure || c.spec.fatal) {
            say("killing " + c.spec.name + " (silent node)");
            kill(-c.pid, SIGKILL);  // its exit is a failure, handled by its policy
          }
        }
      }
    }
  }
}

void Launcher::shutdown_all() {
  auto running = [&] {
    int n = 0;
    for (auto& c : children_) n += c->pid > 0;
    return n;
  };
  auto wait_all = [&](double timeout) {
    const double end = now_s() + timeout;
    while (running() > 0 && now_s() < end) {
      for (auto& c : children_) {
        if (c->pid > 0) pump_output(*c, false);
      }
      reap();
      usleep(10'000);
    }
  };
  // Reverse start order: what depends on others stops first.
  for (auto it = children_.rbegin(); it != children_.rend(); ++it) {
    if ((*it)->pid > 0) kill((*it)->pid, SIGINT);
  }
  wait_all(d_.sigint_timeout_s);
  if (running()) {
    for (auto& c : children_) {
      if (c->pid > 0) {
        say(c->spec.name + " ignored SIGINT for " +
            std::to_string(d_.sigint_timeout_s).substr(0, 4) + " s: SIGTERM");
        kill(c->pid, SIGTERM);
      }
    }
    wait_all(d_.sigterm_timeout_s);
  }
  if (running()) {
    for (auto& c : children_) {
      if (c->pid > 0) {
        say(c->spec.name + " ignored SIGTERM: SIGKILL");
        kill(-c->pid, SIGKILL);
      }
    }
    wait_all(5);
  }
  // Whatever a child left in its process group (grandchildren) goes too.
  for (auto& c : children_) {
    if (c->pgid > 0) kill(-c->pgid, SIGKILL);
  }
}

int Launcher::run() {
  domain_ = o_.domain >= 0 ? o_.domain : (d_.domain >= 0 ? d_.domain : fw::resolve_domain_id(0));
  fs::create_directories(o_.log_dir);
  launch_log_.open(o_.log_dir + "/launch.log");
  for (const auto& spec : d_.processes) {
    auto c = std::make_unique<Child>();
    c->spec = spec;
    c->local = o_.host.empty() || spec.host.empty() || spec.host == o_.host;
    if (!c->local) c->state = spec.ready == Readiness::kHeartbeat ? State::kRemote : State::kReady;
    if (c->local) c->log.open(o_.log_dir + "/" + spec.name + ".log");
    children_.push_back(std::move(c));
  }

  fw::block_shutdown_signals();
  HeartbeatBoard board;
  fw::ContextOptions co;
  co.process_name = "launcher";
  co.domain_id = domain_;
  if (!d_.security_dir.empty()) {  // the launcher's own participant reads the heartbeats
    ::setenv("ASCENTO_SECURITY_DIR", d_.security_dir.c_str(), 1);
    ::setenv("ASCENTO_SECURITY_IDENTITY", "launcher", 1);
  }
  co.qos_file = o_.qos_file;
  co.participant_profile = d_.participant_profile;
  auto ctx = std::make_unique<fw::Context>(co);
  auto watcher = std::make_unique<Watcher>(*ctx, board);
  watcher->activate();
  say("deployment " + d_.name + " (" + d_.file + "), domain " + std::to_string(domain_) + ", " +
      std::to_string(children_.size()) + " processes, logs in " + o_.log_dir);

  double last_watchdog = 0;
  const char* wd = std::getenv("WATCHDOG_USEC");
  const double watchdog_period = wd ? std::atof(wd) / 2e6 : 0;
  while (!stopping_) {
    const int sig = fw::wait_for_shutdown_signal(0);
    if (sig) {
      bring_down(0, "signal " + std::to_string(sig));
      break;
    }
    for (auto& c : children_) {
      if (c->local && c->state == State::kWaiting && now_s() >= c->earliest_start &&
          deps_ready(*c)) {
        if (!start(*c)) {
          c->state = State::kFailed;
          if (c->spec.fatal) bring_down(1, "could not start " + c->spec.name);
        }
      }
    }
    // Wait for output or 20 ms.
    std::vector<pollfd> fds;
    for (auto& c : children_) {
      for (int fd : {c->out_fd, c->err_fd}) {
        if (fd >= 0) fds.push_back({fd, POLLIN, 0});
      }
    }
    poll(fds.data(), fds.size(), 20);
    for (auto& c : children_) {
      if (c->out_fd >= 0 || c->err_fd >= 0) pump_output(*c, false);
    }
    reap();
    check_readiness_and_health(board);
    bool all_ready = true, healthy = true;
    for (auto& c : children_) {
      all_ready = all_ready && (c->state == State::kReady || c->state == State::kDone);
      healthy = healthy && !c->stall_reported && c->state != State::kFailed;
    }
    if (all_ready && !notified_ready_) {
      notified_ready_ = true;
      say("all processes ready");
      sd_notify(0, "READY=1");
    }
    if (watchdog_period > 0 && healthy && now_s() - last_watchdog > watchdog_period) {
      sd_notify(0, "WATCHDOG=1");
      last_watchdog = now_s();
    }
    bool any_local_left = false;
    for (auto& c : children_) {
      any_local_left =
          any_local_left || (c->local && c->state != State::kDone && c->state != State::kFailed);
    }
    if (!any_local_left) bring_down(exit_code_, "no process left to run");
  }
  sd_notify(0, "STOPPING=1");
  shutdown_all();
  watcher->shutdown();
  watcher.reset();
  ctx.reset();
  const auto removed = fw::remove_stale_fastdds_shm({.dir = "/dev/shm", .min_age_s = 0});
  if (!removed.empty())
    say("removed " + std::to_string(removed.size()) + " stale shared-memory files");
  say("deployment " + d_.name + " down, exit status " + std::to_string(exit_code_));
  return exit_code_;
}

}  // namespace

int run_deployment(const Deployment& deployment, const LaunchOptions& options) {
  Launcher l(deployment, options);
  return l.run();
}

}  // namespace ascento::launch
