#include "ascento/launch/deployment.hpp"

#include <algorithm>
#include <filesystem>
#include <functional>
#include <set>

namespace ascento::launch {
namespace fs = std::filesystem;
using params::ConfigError;

std::vector<std::string> ProcessSpec::heartbeat_names() const {
  if (nodes.empty()) return {name};
  std::vector<std::string> out;
  for (const auto& n : nodes) {
    const auto c = n.find(':');
    out.push_back(c == std::string::npos ? n : n.substr(c + 1));
  }
  return out;
}

namespace {

std::map<std::string, std::string> string_map(const params::Node& parent, const std::string& key) {
  std::map<std::string, std::string> out;
  if (!parent.has(key)) {
    parent.child(key);  // marks it read
    return out;
  }
  const auto m = parent.require_child(key);
  for (const auto& k : m.keys()) out[k] = m.require<std::string>(k);
  return out;
}

std::vector<std::string> strings(const params::Node& n, const std::string& key) {
  if (!n.has(key)) {
    n.get<int>(key, 0);  // marks it read
    return {};
  }
  return n.require_vector<std::string>(key);
}

ProcessSpec read_process(const params::Node& p, const std::string& root) {
  ProcessSpec s;
  s.location = p.location();
  s.name = p.require<std::string>("name", [](const std::string& v) -> std::optional<std::string> {
    if (v.empty() || v.find_first_of(" /\t") != std::string::npos)
      return "a name without spaces or '/'";
    return std::nullopt;
  });
  s.executable = p.require<std::string>("executable");
  s.args = strings(p, "args");
  for (const auto& c : strings(p, "config")) {
    const fs::path path = fs::path(c).is_absolute() ? fs::path(c) : fs::path(root) / c;
    std::error_code ec;  // a name the file system refuses (too long, say) is no file either
    if (!fs::exists(path, ec)) p.fail("config", "no file " + path.string());
    s.config.push_back(path.string());
  }
  for (const auto& [k, v] : string_map(p, "params")) s.params.emplace_back(k, v);
  s.nodes = strings(p, "nodes");
  s.env = string_map(p, "env");
  s.after = strings(p, "after");
  const auto ready = p.get<std::string>("ready", "heartbeat");
  if (ready == "heartbeat")
    s.ready = Readiness::kHeartbeat;
  else if (ready == "started")
    s.ready = Readiness::kStarted;
  else if (ready == "exited")
    s.ready = Readiness::kExited;
  else
    p.fail("ready", "must be heartbeat, started or exited (got '" + ready + "')");
  s.ready_timeout_s = p.get<double>("ready_timeout_s", s.ready_timeout_s, params::positive());
  const auto r = p.child("respawn");
  const auto pol = r.get<std::string>("policy", "never");
  if (pol == "never")
    s.respawn = RespawnPolicy::kNever;
  else if (pol == "on_failure")
    s.respawn = RespawnPolicy::kOnFailure;
  else
    r.fail("policy", "must be never or on_failure (got '" + pol + "')");
  s.max_restarts = r.get<int>("max_restarts", s.max_restarts, params::int_in_range(0, 1000));
  s.backoff_s = r.get<double>("backoff_s", s.backoff_s, params::non_negative());
  r.reject_unknown_keys();
  s.fatal = p.get<bool>("fatal", s.fatal);
  s.ends_deployment = p.get<bool>("ends_deployment", s.ends_deployment);
  s.heartbeat_timeout_s =
      p.get<double>("heartbeat_timeout_s", s.heartbeat_timeout_s, params::positive());
  const auto rt = p.child("realtime");
  s.realtime.priority = rt.get<int>("priority", 0, params::int_in_range(0, 99));
  if (rt.has("cpus"))
    s.realtime.cpus = rt.require_vector<int>("cpus", 1, params::int_in_range(0, 1023));
  else
    rt.get<int>("cpus", 0);
  s.realtime.mlockall = rt.get<bool>("mlockall", false);
  rt.reject_unknown_keys();
  s.host = p.get<std::string>("host", "");
  p.reject_unknown_keys();
  return s;
}

}  // namespace

Deployment load_deployment(const std::string& file, const std::string& root,
                           const std::vector<std::string>& overrides) {
  const auto tree = params::Tree::load({file}, overrides);
  const auto d = tree.section("deployment");
  Deployment out;
  out.file = file;
  out.name = d.require<std::string>("name");
  out.domain = d.get<int>("domain", -1, params::int_in_range(-1, 232));
  out.participant_profile = d.get<std::string>("participant_profile", out.participant_profile);
  out.qos_variant = d.get<std::string>("qos_variant", "");
  if (d.has("security")) {
    // Every process runs with DDS Security as the identity named like it.
    const fs::path dir = d.require<std::string>("security");
    const fs::path abs = dir.is_absolute() ? dir : fs::path(root) / dir;
    std::error_code ec;
    if (!fs::is_directory(abs, ec))
      d.fail("security", "no folder " + abs.string() + " (ascento security init makes it)");
    out.security_dir = abs.string();
    // Fast DDS's data-sharing bypasses the security plugins.
    if (out.qos_variant == "ds")
      d.fail("security", "DDS Security does not work with the ds (data-sharing) QoS variant");
  }
  const auto disc = d.child("discovery");
  const auto mode = disc.get<std::string>("mode", "multicast");
  if (mode == "multicast") {
    out.discovery.mode = DiscoveryMode::kMulticast;
  } else if (mode == "initial_peers") {
    out.discovery.mode = DiscoveryMode::kInitialPeers;
    out.discovery.peers = disc.require_vector<std::string>("peers", 1);
  } else if (mode == "server") {
    out.discovery.mode = DiscoveryMode::kServer;
    out.discovery.server = disc.require<std::string>("server");
    if (out.discovery.server.find(':') == std::string::npos)
      disc.fail("server", "expected address:port");
  } else {
    disc.fail("mode", "must be multicast, initial_peers or server (got '" + mode + "')");
  }
  disc.reject_unknown_keys();
  out.env = string_map(d, "environment");
  const auto sd = d.child("shutdown");
  out.sigint_timeout_s =
      sd.get<double>("sigint_timeout_s", out.sigint_timeout_s, params::positive());
  out.sigterm_timeout_s =
      sd.get<double>("sigterm_timeout_s", out.sigterm_timeout_s, params::positive());
  sd.reject_unknown_keys();

  const auto procs = d.require_children("processes");
  std::vector<ProcessSpec> specs;
  std::set<std::string> names;
  for (std::size_t i = 0; i < procs.size(); ++i) {
    auto s = read_process(procs[i], root);
    if (!names.insert(s.name).second) procs[i].fail("name", "duplicate process '" + s.name + "'");
    specs.push_back(std::move(s));
  }
  for (std::size_t i = 0; i < specs.size(); ++i) {
    for (const auto& a : specs[i].after) {
      if (!names.count(a))
        procs[i].fail("after", "names no process of this deployment: '" + a + "'");
      if (a == specs[i].name) procs[i].fail("after", "a process cannot wait for itself");
    }
  }
  d.reject_unknown_keys();

  // Start order: dependencies first, file order otherwise (Kahn's algorithm, stable).
  std::vector<bool> placed(specs.size(), false);
  std::set<std::string> done;
  while (out.processes.size() < specs.size()) {
    bool progress = false;
    for (std::size_t i = 0; i < specs.size(); ++i) {
      if (placed[i]) continue;
      if (std::all_of(specs[i].after.begin(), specs[i].after.end(),
                      [&](const std::string& a) { return done.count(a) > 0; })) {
        placed[i] = true;
        done.insert(specs[i].name);
        out.processes.push_back(specs[i]);
        progress = true;
      }
    }
    if (!progress) {
      for (std::size_t i = 0; i < specs.size(); ++i) {
        if (!placed[i]) procs[i].fail("after", "dependency cycle through '" + specs[i].name + "'");
      }
    }
  }
  return out;
}

std::vector<std::string> command_line(const ProcessSpec& p, const std::string& bin_dir) {
  std::vector<std::string> argv;
  argv.push_back(p.executable.find('/') == std::string::npos ? bin_dir + "/" + p.executable
                                                             : p.executable);
  for (const auto& n : p.nodes) {
    argv.emplace_back("--node");
    argv.push_back(n);
  }
  for (const auto& c : p.config) {
    argv.emplace_back("--config");
    argv.push_back(c);
  }
  for (const auto& [k, v] : p.params) {
    argv.emplace_back("-p");
    argv.push_back(k + "=" + v);
  }
  argv.insert(argv.end(), p.args.begin(), p.args.end());
  return argv;
}

}  // namespace ascento::launch
