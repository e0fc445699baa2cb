#include "ascento/scenario/scenario.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "ascento/data/control.hpp"
#include "ascento/data/operator.hpp"
#include "ascento/data/sim.hpp"
#include "ascento/framework/params.hpp"
#include "ascento/operator_script/script.hpp"
#include "ascento/sim/config.hpp"
#include "ascento/sim/disturbances.hpp"

namespace fs = std::filesystem;

namespace ascento::scenario {
namespace {

std::string read_text(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw params::ConfigError(file, "scenario", "cannot read the file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

// A robot mode's name at `key`; an unknown one fails naming the modes.
std::string require_mode(const params::Node& n, const char* key) {
  return std::string(
      data::to_string(operator_script::require_name<data::Mode>(n, key, "robot mode")));
}

std::map<std::string, std::string> string_map(const params::Node& parent, const std::string& key) {
  std::map<std::string, std::string> out;
  if (!parent.has(key)) {
    parent.child(key);
    return out;
  }
  const auto m = parent.require_child(key);
  for (const auto& k : m.keys()) out[k] = m.require<std::string>(k);
  return out;
}

Criterion read_criterion(const params::Node& c) {
  Criterion x;
  x.location = c.location();
  x.name = c.require<std::string>("name");
  x.why = c.get<std::string>("why", "");
  x.from_s = c.get<double>("from_s", 0, params::non_negative());
  x.to_s = c.get<double>("to_s", x.to_s, params::non_negative());
  if (x.to_s <= x.from_s) c.fail("to_s", "must be after from_s");
  x.precision = c.get<bool>("precision", false);
  if (c.has("mode")) {
    x.mode = require_mode(c, "mode");
    static const std::map<std::string, ModeWhen> whens = {{"final", ModeWhen::kFinal},
                                                          {"ever", ModeWhen::kEver},
                                                          {"never", ModeWhen::kNever},
                                                          {"throughout", ModeWhen::kThroughout}};
    const auto w = c.get<std::string>("when", "final");
    if (!whens.count(w))
      c.fail("when", "must be final, ever, never or throughout (got '" + w + "')");
    x.when = whens.at(w);
    c.reject_unknown_keys();
    return x;
  }
  x.signal = c.require<std::string>("signal");
  const auto& names = signal_names();
  if (std::find(names.begin(), names.end(), x.signal) == names.end()) {
    c.fail("signal", "unknown signal '" + x.signal + "' (signals: " + join(names) + ")");
  }
  static const std::map<std::string, Reduce> reduces = {{"max", Reduce::kMax},
                                                        {"min", Reduce::kMin},
                                                        {"max_abs", Reduce::kMaxAbs},
                                                        {"final", Reduce::kFinal},
                                                        {"mean", Reduce::kMean},
                                                        {"delta", Reduce::kDelta},
                                                        {"settle_time", Reduce::kSettleTime},
                                                        {"first_above", Reduce::kFirstAbove},
                                                        {"time_above", Reduce::kTimeAbove}};
  const auto r = c.require<std::string>("reduce");
  if (!reduces.count(r)) {
    c.fail("reduce",
           "must be max, min, max_abs, final, mean, delta, settle_time, first_above or "
           "time_above (got '" +
               r + "')");
  }
  x.reduce = reduces.at(r);
  const bool needs_threshold = x.reduce == Reduce::kSettleTime || x.reduce == Reduce::kFirstAbove ||
                               x.reduce == Reduce::kTimeAbove;
  if (needs_threshold)
    x.threshold = c.require<double>("threshold");
  else if (c.has("threshold"))
    c.fail("threshold", "only settle_time, first_above and time_above take a threshold");
  int given = 0;
  static const std::vector<std::pair<std::string, Compare>> compares = {
      {"below", Compare::kBelow},
      {"above", Compare::kAbove},
      {"at_most", Compare::kAtMost},
      {"at_least", Compare::kAtLeast}};
  for (const auto& [k, v] : compares) {
    if (c.has(k)) {
      x.compare = v;
      x.bound = c.require<double>(k);
      ++given;
    } else {
      c.get<double>(k, 0);
    }
  }
  if (given != 1)
    c.fail("below", "a signal criterion needs exactly one of below, above, at_most, at_least");
  x.unit = c.get<std::string>("unit", "");
  c.reject_unknown_keys();
  return x;
}

}  // namespace

std::optional<int> mode_number(const std::string& name) {
  data::Mode m{};
  if (!data::from_string(name, m)) return std::nullopt;
  return data::to_underlying(m);
}

std::string mode_name(int mode) {
  const auto name = mode >= 0 && mode <= 255 ? data::to_string(static_cast<data::Mode>(mode)) : "";
  return name.empty() ? "mode " + std::to_string(mode) : std::string(name);
}

std::string substitute_variables(const std::string& text, const std::string& file,
                                 const std::map<std::string, std::string>& values) {
  // ${name}, or ${name+c}, ${name-c}, ${name*c} with a number c: bounds that follow a variable.
  static const std::regex var(R"(\$\{([A-Za-z_][A-Za-z0-9_]*)(([-+*])([0-9]*\.?[0-9]+))?\})");
  std::string out;
  std::size_t line = 1, last = 0;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), var); it != std::sregex_iterator();
       ++it) {
    const auto& m = *it;
    line += std::count(text.begin() + last, text.begin() + m.position(0), '\n');
    out.append(text, last, m.position(0) - last);
    const auto v = values.find(m[1].str());
    if (v == values.end()) {
      throw params::ConfigError(file + ":" + std::to_string(line), "${" + m[1].str() + "}",
                                "no such variable in scenario.variables (nor --set)");
    }
    if (m[2].matched) {
      double x = 0;
      try {
        std::size_t used = 0;
        x = std::stod(v->second, &used);
        if (used != v->second.size()) throw std::invalid_argument("");
      } catch (const std::exception&) {
        throw params::ConfigError(
            file + ":" + std::to_string(line), m[0].str(),
            "variable '" + m[1].str() + "' is not a number (got '" + v->second + "')");
      }
      const double c = std::stod(m[4].str());
      const char op = m[3].str()[0];
      x = op == '+' ? x + c : op == '-' ? x - c : x * c;
      char b[40];
      std::snprintf(b, sizeof b, "%.10g", x);
      out += b;
    } else {
      out += v->second;
    }
    last = m.position(0) + m.length(0);
  }
  out.append(text, last, std::string::npos);
  return out;
}

Scenario load_scenario(const std::string& file, const std::string& source_root,
                       const std::vector<std::string>& sets) {
  const std::string raw = read_text(file);
  // First pass: the variables' defaults (every ${...} read as 0 so that the text parses).
  std::map<std::string, std::string> values;
  {
    static const std::regex var(R"(\$\{[A-Za-z_][A-Za-z0-9_]*([-+*][0-9]*\.?[0-9]+)?\})");
    const auto probe = params::Tree::from_string(std::regex_replace(raw, var, "0"), file);
    const auto s = probe.section("scenario");
    if (s.has("variables")) {
      const auto v = s.require_child("variables");
      for (const auto& k : v.keys()) values[k] = v.require<std::string>(k);
    }
  }
  for (const auto& set : sets) {
    const auto eq = set.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw params::ConfigError("command line (--set " + set + ")", set, "expected NAME=VALUE");
    }
    const auto name = set.substr(0, eq);
    if (!values.count(name)) {
      throw params::ConfigError("command line (--set " + set + ")", name,
                                "not a variable of " + file + " (scenario.variables)");
    }
    values[name] = set.substr(eq + 1);
  }
  // ${source_root}: the repository, for files the stack reads (a saved map, planner.map.file).
  if (!values.count("source_root")) values["source_root"] = fs::absolute(source_root).string();
  const auto tree = params::Tree::from_string(substitute_variables(raw, file, values), file);
  const auto s = tree.section("scenario");
  Scenario sc;
  sc.file = file;
  sc.variables = values;
  s.child("variables");  // read in the first pass
  sc.name = s.require<std::string>("name", [](const std::string& v) -> std::optional<std::string> {
    if (v.empty() ||
        v.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_-") != std::string::npos)
      return "lower-case letters, digits, '_' and '-' only";
    return std::nullopt;
  });
  sc.description = s.require<std::string>("description");
  const auto dep = s.get<std::string>("deployment", "composed");
  if (dep == "composed") {
    sc.deployment = "config/deployments/sim-single.yaml";
    sc.deployment_kind = "composed";
  } else if (dep == "container") {
    sc.deployment = "config/deployments/sim-composed.yaml";
    sc.deployment_kind = "container";
  } else if (dep == "split") {
    sc.deployment = "config/deployments/sim.yaml";
    sc.deployment_kind = "split";
  } else {
    sc.deployment = dep;
    sc.deployment_kind = "file";
  }
  {
    const fs::path p = fs::path(sc.deployment).is_absolute()
                           ? fs::path(sc.deployment)
                           : fs::path(source_root) / sc.deployment;
    std::error_code ec;  // a name the file system refuses (too long, say) is not there either
    if (!fs::exists(p, ec)) s.fail("deployment", "no deployment file " + p.string());
  }
  if (s.has("world") && s.yaml()["world"].IsMap()) {
    sc.world_inline = YAML::Clone(s.yaml()["world"]);
    // The simulator's own reader checks it, so its errors name this file's lines.
    sc.world = sim::load_world_config(s.require_child("world"));
  } else {
    const auto name = s.get<std::string>("world", "flat");
    sc.world_file = "sim/worlds/" + name + ".yaml";
    std::error_code ec;  // a name the file system refuses (too long, say) is no world either
    if (name.empty() || name.find('/') != std::string::npos ||
        !fs::exists(fs::path(source_root) / sc.world_file, ec)) {
      std::vector<std::string> have;
      for (const auto& e : fs::directory_iterator(fs::path(source_root) / "sim/worlds"))
        if (e.path().extension() == ".yaml") have.push_back(e.path().stem().string());
      std::sort(have.begin(), have.end());
      s.fail("world", "no world '" + name + "' in sim/worlds (worlds: " + join(have) + ")");
    }
    const params::Tree w = params::Tree::load({(fs::path(source_root) / sc.world_file).string()});
    sc.world = sim::load_world_config(w.section("world"));
  }
  sc.initial_state = s.get<std::string>("initial_state", "standing");
  {
    const auto states =
        YAML::LoadFile((fs::path(source_root) / "sim/initial_states.yaml").string());
    if (!states["initial_states"][sc.initial_state]) {
      std::vector<std::string> have;
      for (const auto& kv : states["initial_states"]) have.push_back(kv.first.as<std::string>());
      s.fail("initial_state", "no initial state '" + sc.initial_state +
                                  "' in sim/initial_states.yaml (states: " + join(have) + ")");
    }
  }
  sc.seed = static_cast<std::uint64_t>(s.require<long long>("seed"));
  sc.duration_s = s.require<double>("duration_s", params::in_range(0.1, 600));
  if (s.has("operator")) {
    const operator_script::Script script =
        operator_script::load_script(s.require_child("operator"));
    for (const auto& entry : script.timeline)
      if (entry.goal) sc.goals.push_back({entry.t_s, *entry.goal});
    sc.operator_section = YAML::Clone(s.yaml()["operator"]);
  } else {
    s.child("operator");
  }
  // The simulator's own loader, so its errors name this file's lines; lockstep runs need every
  // dropout to end.
  sim::load_disturbances(s, {.dropouts_end = true});
  if (s.has("disturbances")) sc.disturbances = YAML::Clone(s.yaml()["disturbances"]);
  sc.stack_params = string_map(s, "stack_params");
  sc.sim_params = string_map(s, "sim_params");
  if (s.has("events")) {
    double last = -1;
    for (const auto& e : s.require_children("events")) {
      Event ev;
      ev.location = e.location();
      ev.t_s = e.require<double>("t", params::non_negative());
      if (ev.t_s < last) e.fail("t", "events must be sorted by t");
      last = ev.t_s;
      if (int{e.has("kill")} + int{e.has("stop")} + int{e.has("jump_params")} != 1)
        e.fail("kill",
               "an event is one of kill: PROCESS, stop: PROCESS (with for_s) or "
               "jump_params: {...}");
      if (e.has("kill")) {
        ev.kill = e.require<std::string>("kill");
        if (ev.kill.empty()) e.fail("kill", "names no process");
        e.child("jump_params");
      } else if (e.has("stop")) {
        ev.stop = e.require<std::string>("stop");
        if (ev.stop.empty()) e.fail("stop", "names no process");
        ev.stop_for_s = e.require<double>("for_s", params::in_range(0.01, 60));
        e.child("jump_params");
      } else {
        e.get<std::string>("kill", "");
        e.get<std::string>("stop", "");
        const auto j = e.require_child("jump_params");
        data::JumpParams jp;
        jp.preset = operator_script::require_name<data::JumpPreset>(j, "preset", "jump preset");
        jp.height_m = j.get<double>("height_m", 0, params::in_range(0, 1));
        jp.forward_velocity_m_s = j.get<double>("forward_velocity_m_s", 0, params::in_range(-3, 3));
        jp.trigger_distance_m = j.get<double>("trigger_distance_m", 0, params::in_range(0, 2));
        j.reject_unknown_keys();
        ev.jump_params = jp;
      }
      e.reject_unknown_keys();
      sc.events.push_back(ev);
    }
  } else {
    s.get<int>("events", 0);
  }
  if (s.has("plots")) {
    sc.plots = s.require_vector<std::string>(
        "plots", 0, [](const std::string& p) -> std::optional<std::string> {
          const auto& k = plot_kinds();
          if (std::find(k.begin(), k.end(), p) == k.end())
            return "unknown plot '" + p + "' (plots: " + join(k) + ")";
          return std::nullopt;
        });
  } else {
    s.get<int>("plots", 0);
  }
  for (const auto& c : s.require_children("criteria")) sc.criteria.push_back(read_criterion(c));
  if (sc.criteria.empty()) s.fail("criteria", "a scenario needs at least one criterion");
  for (const auto& c : sc.criteria) {
    if (c.from_s >= sc.duration_s) {
      throw params::ConfigError(c.location, "scenario.criteria." + c.name,
                                "from_s is not before the end of the run (duration_s)");
    }
  }
  if (s.has("envelope")) {
    const auto e = s.require_child("envelope");
    Envelope en;
    en.variable = e.require<std::string>("variable");
    if (!values.count(en.variable)) e.fail("variable", "not a variable of scenario.variables");
    en.low = e.require<double>("low");
    en.high = e.require<double>("high");
    if (en.high <= en.low) e.fail("high", "must be above low");
    const auto passes = e.require<std::string>("passes");
    if (passes != "low" && passes != "high")
      e.fail("passes", "must be low or high (the end at which the scenario passes)");
    en.passes_low = passes == "low";
    en.resolution = e.require<double>("resolution", params::positive());
    en.figure = e.require<std::string>("figure");
    e.reject_unknown_keys();
    sc.envelope = en;
  } else {
    s.child("envelope");
  }
  s.reject_unknown_keys();
  return sc;
}

}  // namespace ascento::scenario
