#include "ascento/launch/overlay.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>

#include "ascento/framework/params.hpp"

namespace fs = std::filesystem;

namespace ascento::launch {
namespace {

constexpr const char* kSimulatorSettings = "config/simulator.yaml";
constexpr const char* kReadersParam = "simulator.lockstep.expect_readers.";

std::string absolute(const std::string& root, const std::string& p) {
  return fs::path(p).is_absolute() ? p : (fs::path(root) / p).string();
}

bool is_sim_executable(const YAML::Node& p) {
  return p["executable"] && p["executable"].as<std::string>() == "ascento_sim";
}
// The simulator's own executable, or a container hosting node `simulator`.
bool runs_simulator(const YAML::Node& p) {
  return is_sim_executable(p) || (p["nodes"] && hosts(p, "simulator"));
}

bool has(const YAML::Node& n) { return n.IsDefined() && !n.IsNull(); }

OverlayOrigin base_origin(const DeploymentOverlay& o) {
  if (!o.base_origin.location.empty()) return o.base_origin;
  return {o.base, "deployment.processes"};
}

// The overlay's processes, then the scripted operator with its config file.
std::vector<AddedProcess> added_processes(const DeploymentOverlay& o, const std::string& out_dir,
                                          std::vector<GeneratedFile>& files) {
  std::vector<AddedProcess> added = o.processes;
  if (!has(o.operator_script)) return added;
  YAML::Node section;
  section["operator_script"] = o.operator_script;
  files.push_back({out_dir + "/operator.yaml", section});
  YAML::Node p;
  p["name"] = "operator";
  p["executable"] = "ascento_operator_script";
  p["args"].push_back("--sim-time");
  p["config"].push_back(out_dir + "/operator.yaml");
  added.push_back({.entry = p, .simulator_after = true, .composable = true});
  return added;
}

// Parameters, `fatal: false` and the name check on the base's processes; returns its simulator.
YAML::Node overlay_base_processes(YAML::Node procs, const DeploymentOverlay& o) {
  std::set<std::string> names;
  YAML::Node sim_proc;
  for (std::size_t i = 0; i < procs.size(); ++i) {
    YAML::Node p = procs[i];
    names.insert(p["name"].as<std::string>());
    if (runs_simulator(p)) sim_proc = p;
    if (is_sim_executable(p)) continue;
    for (const auto& [k, v] : o.params)
      if (hosts(p, k.substr(0, k.find('.')))) p["params"][k] = v;
    // The scripted operator publishes on every lockstep step; the supervisor waits for it, so a
    // command acts in the step it was sent for however late the operator's process runs (a
    // stopped or slow operator stalls the loop, it does not move the run by a step). The
    // overlay's own params may still say otherwise.
    constexpr const char* kWait = "supervisor.fusion.wait_for_operator";
    if (has(o.operator_script) && hosts(p, "supervisor") && !p["params"][kWait])
      p["params"][kWait] = "true";
  }
  if (!has(sim_proc)) {
    const OverlayOrigin at = base_origin(o);
    throw params::ConfigError(at.location, at.key,
                              o.base +
                                  " has no ascento_sim process nor a container hosting node "
                                  "simulator");
  }
  for (const auto& named : o.non_fatal) {
    if (!names.count(named.name)) {
      std::string have;
      for (const auto& n : names) have += (have.empty() ? "" : ", ") + n;
      throw params::ConfigError(named.origin.location, named.origin.key,
                                "the deployment " + o.base + " has no process '" + named.name +
                                    "' (processes: " + have + ")");
    }
    for (std::size_t i = 0; i < procs.size(); ++i)
      if (procs[i]["name"].as<std::string>() == named.name) procs[i]["fatal"] = false;
  }
  return sim_proc;
}

// The readers step 0 waits for, into `sim` (the simulator section) or, where the base sets a
// count in the simulator's params, there.
void expect_readers(YAML::Node sim, YAML::Node sim_proc, const LockstepSimulator& run,
                    const YAML::Node& procs, const std::vector<AddedProcess>& added) {
  YAML::Node er = sim["lockstep"]["expect_readers"];
  std::map<std::string, int> expect;
  for (const auto& kv : er) expect[kv.first.as<std::string>()] = kv.second.as<int>();
  for (const auto& [t, n] : run.extra_readers) expect.emplace(t, 0);
  std::map<std::string, int> in_params;
  if (sim_proc["params"]) {
    for (const auto& kv : sim_proc["params"]) {
      const auto k = kv.first.as<std::string>();
      const std::string prefix = kReadersParam;
      if (k.rfind(prefix, 0) == 0)
        in_params[k.substr(prefix.size())] = std::stoi(kv.second.as<std::string>());
    }
  }
  for (const auto& [t, topic_sections] : run.count_readers) {
    const auto& sections = topic_sections;  // a lambda may not capture a structured binding
    int readers = 0;
    auto count = [&](const YAML::Node& p) {
      readers += std::any_of(sections.begin(), sections.end(),
                             [&](const std::string& s) { return hosts(p, s); });
    };
    for (std::size_t i = 0; i < procs.size(); ++i) count(procs[i]);
    for (const auto& a : added) count(a.entry);
    expect[t] = std::max(expect.count(t) ? expect[t] : 0, readers);
  }
  for (auto& [t, n] : expect) {
    const int extra = run.extra_readers.count(t) ? run.extra_readers.at(t) : 0;
    if (in_params.count(t))
      sim_proc["params"][kReadersParam + t] = std::to_string(in_params[t] + extra);
    else
      er[t] = n + extra;
  }
}

// The composable added processes into the simulator's container (if it is one): node, config,
// params and args; the rest stay processes of their own. Fills host_of.
std::vector<AddedProcess> compose_into_simulator(YAML::Node sim_proc,
                                                 const std::vector<AddedProcess>& added,
                                                 std::map<std::string, std::string>& host_of) {
  const auto host = sim_proc["name"].as<std::string>();
  std::vector<AddedProcess> separate;
  const std::string prefix = "ascento_";
  for (const AddedProcess& a : added) {
    const auto name = a.entry["name"].as<std::string>();
    const auto exe = a.entry["executable"] ? a.entry["executable"].as<std::string>() : "";
    if (!sim_proc["nodes"] || !a.composable || exe.rfind(prefix, 0) != 0) {
      host_of[name] = name;
      separate.push_back(a);
      continue;
    }
    host_of[name] = host;
    sim_proc["nodes"].push_back(exe.substr(prefix.size()));
    for (const auto& c : a.entry["config"]) sim_proc["config"].push_back(c.as<std::string>());
    for (const auto& kv : a.entry["params"]) sim_proc["params"][kv.first] = kv.second;
    for (const auto& arg : a.entry["args"]) {
      const auto v = arg.as<std::string>();
      bool have = false;
      for (const auto& x : sim_proc["args"]) have = have || x.as<std::string>() == v;
      if (!have) sim_proc["args"].push_back(v);
    }
  }
  return separate;
}

// The simulator section of the run: config/simulator.yaml with the run's settings.
YAML::Node simulator_section(const std::string& root, const LockstepSimulator& run) {
  YAML::Node simfile = YAML::LoadFile(absolute(root, kSimulatorSettings));
  YAML::Node sim = simfile["simulator"];
  sim["mode"] = "lockstep";
  sim["seed"] = run.seed;
  sim["initial_state"] = run.initial_state;
  sim["duration_s"] = run.duration_s;
  sim["lockstep"]["end_linger_s"] = run.end_linger_s;
  if (!run.pause_at_s.empty()) {
    YAML::Node pauses(YAML::NodeType::Sequence);
    for (const double t : run.pause_at_s) pauses.push_back(t);
    sim["lockstep"]["pause_at_s"] = pauses;
  }
  if (run.disturbances && run.disturbances.IsSequence()) sim["disturbances"] = run.disturbances;
  return sim;
}

// The simulator process's params and config files: the run's settings and world win.
void overlay_simulator(YAML::Node sim_proc, const LockstepSimulator& run, const std::string& root,
                       const std::string& out_dir, std::vector<GeneratedFile>& files) {
  std::string world = absolute(root, run.world_file);
  if (run.world_file.empty() && has(run.world)) {
    YAML::Node w;
    w["world"] = run.world;
    world = out_dir + "/world.yaml";
    files.push_back({world, w});
  }
  if (sim_proc["params"]) {
    for (const char* k :
         {"simulator.seed", "simulator.initial_state", "simulator.duration_s", "simulator.mode"})
      sim_proc["params"].remove(k);
  }
  for (const auto& [k, v] : run.params) sim_proc["params"][k] = v;
  YAML::Node cfg(YAML::NodeType::Sequence);
  for (const auto& c : sim_proc["config"]) {
    const auto path = c.as<std::string>();
    if (path == kSimulatorSettings)
      cfg.push_back(out_dir + "/simulator.yaml");
    else if (path.rfind("sim/worlds/", 0) == 0 && (!run.world_file.empty() || has(run.world)))
      cfg.push_back(world);
    else
      cfg.push_back(absolute(root, path));
  }
  sim_proc["config"] = cfg;
  sim_proc["ends_deployment"] = run.ends_deployment;
}

}  // namespace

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

OverlaidDeployment apply_overlay(const YAML::Node& base_file, const DeploymentOverlay& o,
                                 const std::string& root, const std::string& out_dir) {
  OverlaidDeployment out;
  YAML::Node dep = YAML::Clone(base_file)["deployment"];
  if (!dep || !dep["processes"] || !dep["processes"].IsSequence()) {
    const OverlayOrigin at = base_origin(o);
    throw params::ConfigError(at.location, at.key, o.base + " has no deployment.processes");
  }
  dep["name"] = o.name;
  if (o.qos_variant) dep["qos_variant"] = *o.qos_variant;
  if (!dep["shutdown"] && o.shutdown) {
    dep["shutdown"]["sigint_timeout_s"] = o.shutdown->sigint_timeout_s;
    dep["shutdown"]["sigterm_timeout_s"] = o.shutdown->sigterm_timeout_s;
  }
  YAML::Node procs = dep["processes"];
  YAML::Node sim_proc = overlay_base_processes(procs, o);
  const std::vector<AddedProcess> all_added = added_processes(o, out_dir, out.configs);
  YAML::Node sim = simulator_section(root, o.simulator);
  // Readers are counted per hosting process before composition (a composed one still reads).
  expect_readers(sim, sim_proc, o.simulator, procs, all_added);
  out.simulator_process = sim_proc["name"].as<std::string>();
  const std::vector<AddedProcess> added = compose_into_simulator(sim_proc, all_added, out.host_of);
  overlay_simulator(sim_proc, o.simulator, root, out_dir, out.configs);
  YAML::Node sim_out;
  sim_out["simulator"] = sim;
  out.configs.push_back({out_dir + "/simulator.yaml", sim_out});

  // The base's processes, the added ones, the simulator last (the launcher starts them in
  // dependency order anyway); the simulator after every one it waits for.
  YAML::Node ordered(YAML::NodeType::Sequence), after(YAML::NodeType::Sequence);
  for (std::size_t i = 0; i < procs.size(); ++i) {
    if (runs_simulator(procs[i])) continue;
    ordered.push_back(procs[i]);
    after.push_back(procs[i]["name"].as<std::string>());
  }
  for (const auto& a : added) {
    ordered.push_back(a.entry);
    if (a.simulator_after) after.push_back(a.entry["name"].as<std::string>());
  }
  if (after.size() > 0)
    sim_proc["after"] = after;
  else
    sim_proc.remove("after");
  ordered.push_back(sim_proc);
  dep["processes"] = ordered;
  out.file["deployment"] = dep;
  return out;
}

WrittenDeployment write_overlaid_deployment(const DeploymentOverlay& o, const std::string& root,
                                            const std::string& out_dir) {
  YAML::Node base;
  try {
    base = YAML::LoadFile(absolute(root, o.base));
  } catch (const YAML::BadFile&) {
    const OverlayOrigin at = base_origin(o);
    throw params::ConfigError(at.location, at.key, o.base + " cannot be read");
  }
  const OverlaidDeployment d = apply_overlay(base, o, root, out_dir);
  auto write = [&](const std::string& file, const YAML::Node& n) {
    YAML::Emitter e;
    e << n;
    std::ofstream f(file);
    f << "# " << o.note << "\n" << e.c_str() << "\n";
    if (!f) throw std::runtime_error("cannot write " + file);
  };
  for (const auto& c : d.configs) write(c.path, c.content);
  std::string file = out_dir + "/deployment.yaml";
  write(file, d.file);
  return {.file = file, .simulator_process = d.simulator_process, .host_of = d.host_of};
}

}  // namespace ascento::launch
