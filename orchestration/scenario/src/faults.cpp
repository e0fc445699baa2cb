#include "ascento/scenario/faults.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "ascento/framework/params.hpp"

namespace ascento::scenario {
namespace {

const char* reaction_name(Reaction r) { return r == Reaction::kSafe ? "safe" : "unchanged"; }

std::string fixed(double x, int digits) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, x);
  return b;
}

// Index of the first sample at or after t.
std::size_t first_at(const Series& s, double t) {
  return static_cast<std::size_t>(std::lower_bound(s.t.begin(), s.t.end(), t - 1e-7) - s.t.begin());
}

}  // namespace

std::string FaultCase::id() const { return phase + "/" + process + "/" + signal; }

FaultSuite load_fault_suite(const std::string& file, const std::string& source_root) {
  const auto tree = params::Tree::load({file});
  const auto f = tree.section("faults");
  FaultSuite suite;
  suite.file = file;
  suite.description = f.require<std::string>("description");
  suite.stop_for_s = f.get<double>("stop_for_s", 3, params::in_range(0.01, 60));
  suite.max_travel_m = f.get<double>("max_travel_m", 0.5, params::in_range(0, 100));
  suite.rest_speed_m_s = f.get<double>("rest_speed_m_s", 0.05, params::in_range(0, 10));
  suite.max_tilt_deg = f.get<double>("max_tilt_deg", 120, params::in_range(0, 360));
  std::set<std::string> phase_names;
  for (const auto& p : f.require_children("phases")) {
    FaultPhase ph;
    ph.name = p.require<std::string>("name");
    if (!phase_names.insert(ph.name).second) p.fail("name", "phase '" + ph.name + "' twice");
    ph.scenario_file = p.require<std::string>("scenario");
    ph.at_s = p.require<double>("at_s", params::non_negative());
    // The phase's scenario must load, and the fault must fall inside it.
    const std::string path =
        ph.scenario_file.front() == '/' ? ph.scenario_file : source_root + "/" + ph.scenario_file;
    const Scenario s = load_scenario(path, source_root);
    if (ph.at_s >= s.duration_s)
      p.fail("at_s",
             "after the end of " + ph.scenario_file + " (" + fixed(s.duration_s, 2) + " s)");
    ph.scenario_file = path;
    p.reject_unknown_keys();
    suite.phases.push_back(ph);
  }
  for (const auto& sig : f.require_vector<std::string>("signals", 1)) {
    if (sig != "kill" && sig != "stop") f.fail("signals", "kill or stop, not '" + sig + "'");
    suite.signals.push_back(sig);
  }
  for (const auto& p : f.require_children("processes")) {
    FaultProcess fp;
    fp.name = p.require<std::string>("name");
    fp.why = p.require<std::string>("why");
    fp.safe_within_steps = p.get<int>("safe_within_steps", 10, params::int_in_range(0, 10000));
    const auto ex = p.require_child("expect");
    auto reaction = [](const params::Node& n, std::string_view key) {
      const auto r = n.require<std::string>(key);
      if (r != "safe" && r != "unchanged") n.fail(key, "safe or unchanged, not '" + r + "'");
      return r == "safe" ? Reaction::kSafe : Reaction::kUnchanged;
    };
    for (const auto& k : ex.keys()) {
      if (!phase_names.count(k)) ex.fail(k, "not a phase of the suite");
      FaultExpectation e{.safe_within_steps = fp.safe_within_steps};
      if (ex.yaml()[k].IsMap()) {
        const auto m = ex.require_child(k);
        e.reaction = reaction(m, "reaction");
        e.safe_within_steps =
            m.get<int>("within_steps", fp.safe_within_steps, params::int_in_range(0, 100000));
        e.why = m.require<std::string>("why");
        m.reject_unknown_keys();
      } else {
        e.reaction = reaction(ex, k);
      }
      fp.expect[k] = e;
    }
    for (const auto& ph : suite.phases)
      if (!fp.expect.count(ph.name)) p.fail("expect", "no reaction for phase '" + ph.name + "'");
    p.reject_unknown_keys();
    suite.processes.push_back(fp);
  }
  f.reject_unknown_keys();
  return suite;
}

std::vector<FaultCase> expand(const FaultSuite& suite) {
  std::vector<FaultCase> out;
  for (const auto& ph : suite.phases)
    for (const auto& p : suite.processes)
      for (const auto& sig : suite.signals)
        out.push_back({.phase = ph.name,
                       .process = p.name,
                       .signal = sig,
                       .at_s = ph.at_s,
                       .expect = p.expect.at(ph.name).reaction,
                       .safe_within_steps = p.expect.at(ph.name).safe_within_steps,
                       .why = p.expect.at(ph.name).why.empty() ? p.why : p.expect.at(ph.name).why});
  return out;
}

Scenario case_scenario(const Scenario& phase, const FaultCase& c, const FaultSuite& suite) {
  Scenario s = phase;
  s.name = phase.name + "-" + c.process + "-" + c.signal;
  Event e;
  e.t_s = c.at_s;
  e.location = suite.file;
  (c.signal == "kill" ? e.kill : e.stop) = c.process;
  if (c.signal == "stop") e.stop_for_s = suite.stop_for_s;
  s.events.push_back(e);
  std::stable_sort(s.events.begin(), s.events.end(),
                   [](const Event& a, const Event& b) { return a.t_s < b.t_s; });
  s.criteria.clear();
  s.plots.clear();
  return s;
}

FaultOutcome judge(const FaultCase& c, const FaultSuite& suite, const Outcome& run,
                   const std::string& healthy_hash, const std::string& launch_log) {
  FaultOutcome o;
  o.c = c;
  o.ran = run.completed;
  o.state_hash = run.state_hash;
  o.healthy_hash = healthy_hash;
  o.reproduce = run.reproduce;
  o.wall_s = run.wall_s;
  o.respawned = launch_log.find("respawning " + c.process + " ") != std::string::npos;
  if (run.data) {
    const RunData& d = *run.data;
    auto signal = [&](const char* name) -> const Series* {
      const auto it = d.signals.find(name);
      return it == d.signals.end() || it->second.t.empty() ? nullptr : &it->second;
    };
    if (const Series* safe = signal("drives_safe")) {
      // The step after the last unsafe one, counted from the fault.
      std::size_t from = first_at(*safe, c.at_s), last_unsafe = safe->t.size();
      for (std::size_t i = from; i < safe->t.size(); ++i)
        if (safe->x[i] < 0.5) last_unsafe = i;
      double safe_from_s = -1;
      if (last_unsafe == safe->t.size()) {
        o.safe_after_steps = 0;
        safe_from_s = c.at_s;
      } else if (last_unsafe + 1 < safe->t.size()) {
        safe_from_s = safe->t[last_unsafe + 1];
        o.safe_after_steps = std::round((safe_from_s - c.at_s) * 1000);
      }
      // The motion nothing drives: from the first step of the safe state on.
      const Series* dist = signal("distance");
      if (dist && safe_from_s >= 0) {
        const std::size_t i = std::min(first_at(*dist, safe_from_s), dist->t.size() - 1);
        o.travel_after_m = dist->x.back() - dist->x[i];
      }
    }
    if (const Series* v = signal("v")) {
      double m = 0;
      for (std::size_t i = first_at(*v, v->t.back() - 0.3); i < v->t.size(); ++i)
        m = std::max(m, std::abs(v->x[i]));
      o.final_speed_m_s = m;
    }
    if (const Series* th = signal("theta_deg")) {
      double m = 0;
      for (std::size_t i = first_at(*th, c.at_s); i < th->t.size(); ++i)
        m = std::max(m, std::abs(th->x[i]));
      o.max_tilt_deg = m;
    }
    if (const Series* b = signal("body_contact"))
      for (std::size_t i = first_at(*b, c.at_s); i < b->t.size(); ++i)
        o.body_contact = o.body_contact || b->x[i] > 0.5;
    if (!d.modes.empty()) {
      o.final_mode = mode_name(d.modes.back().mode);
      o.last_mode_s = d.modes.back().t_s;
    }
  }
  std::string why;
  if (!o.ran) {
    why = "the run did not complete";
    for (const auto& e : run.errors) why += "; " + e;
  } else if (c.expect == Reaction::kUnchanged) {
    o.pass = !o.state_hash.empty() && o.state_hash == healthy_hash;
    why = o.pass ? "the same trajectory as without the fault (state hash " + o.state_hash + ")"
                 : "the trajectory changed: state hash " + o.state_hash + ", without the fault " +
                       healthy_hash;
  } else if (!run.data) {
    why = "no recording to judge";
    for (const auto& e : run.errors) why += "; " + e;
  } else {
    std::vector<std::string> bad;
    if (o.safe_after_steps < 0)
      bad.emplace_back("the drives never stayed safe");
    else if (o.safe_after_steps > c.safe_within_steps)
      bad.emplace_back("safe only " + fixed(o.safe_after_steps, 0) +
                       " steps after the fault (bound " + std::to_string(c.safe_within_steps) +
                       ")");
    if (o.travel_after_m > suite.max_travel_m)
      bad.emplace_back("the axle travelled " + fixed(o.travel_after_m, 2) +
                       " m in the safe state (bound " + fixed(suite.max_travel_m, 2) + " m)");
    if (o.max_tilt_deg > suite.max_tilt_deg)
      bad.emplace_back("rolled over: |theta| reached " + fixed(o.max_tilt_deg, 0) + " deg (bound " +
                       fixed(suite.max_tilt_deg, 0) + " deg)");
    if (o.final_speed_m_s > suite.rest_speed_m_s)
      bad.emplace_back("still moving at the end (" + fixed(o.final_speed_m_s, 3) + " m/s)");
    o.pass = bad.empty();
    if (o.pass) {
      why = "safe " + fixed(o.safe_after_steps, 0) + " steps after the fault (bound " +
            std::to_string(c.safe_within_steps) + "), at rest after " + fixed(o.travel_after_m, 2) +
            " m, |theta| at most " + fixed(o.max_tilt_deg, 0) + " deg";
    } else {
      for (const auto& b : bad) why += (why.empty() ? "" : "; ") + b;
    }
  }
  o.verdict = why;
  return o;
}

namespace {

std::string md_cell(std::string s) {
  for (std::size_t i = 0; (i = s.find('|', i)) != std::string::npos; i += 2) s.replace(i, 1, "\\|");
  for (char& ch : s)
    if (ch == '\n') ch = ' ';
  return s;
}

}  // namespace

std::string faults_markdown(const FaultSuite& suite, const std::vector<FaultOutcome>& outcomes,
                            const std::map<std::string, std::string>& healthy_hashes) {
  std::ostringstream m;
  const auto passed =
      std::count_if(outcomes.begin(), outcomes.end(), [](const FaultOutcome& o) { return o.pass; });
  // The suite as the repository names it (test/faults/suite.yaml), not this machine's path.
  const auto at = suite.file.rfind("test/");
  const std::string suite_name = at == std::string::npos ? suite.file : suite.file.substr(at);
  m << "# Fault-injection outcomes\n\n"
    << md_cell(suite.description) << "\n\n"
    << "Written by `ascento scenario faults " << suite_name << "`: " << passed << " of "
    << outcomes.size() << " cases as expected. "
    << "The hazards, how each is detected and what the robot does: [hazards.md](hazards.md).\n\n";
  m << "Reactions: **safe**: from the fault's step plus the process's bound on, every step's "
       "drives execute a safe command (zero wheel torque or damped wheels, hips damped or "
       "disabled) to the end, the axle travels at most "
    << fixed(suite.max_travel_m, 2) << " m from then on, |theta| stays within "
    << fixed(suite.max_tilt_deg, 0)
    << " deg (a fall onto the body, not a roll-over) and the robot is at rest (under "
    << fixed(suite.rest_speed_m_s, 2)
    << " m/s) at the end; **unchanged**: the simulator's "
       "trajectory hash is the one of the phase without the fault.\n\n";
  m << "| phase | fault at | healthy run's hash |\n| --- | --- | --- |\n";
  for (const auto& ph : suite.phases) {
    const auto h = healthy_hashes.find(ph.name);
    m << "| " << ph.name << " | " << fixed(ph.at_s, 3) << " s | "
      << (h == healthy_hashes.end() ? "" : h->second) << " |\n";
  }
  m << "\n| phase | process | signal | expected | safe after (steps) | travel when safe (m) | "
       "max tilt (deg) | final mode | body touched | respawned | state hash | result |\n"
    << "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const auto& o : outcomes) {
    m << "| " << o.c.phase << " | " << o.c.process << " | " << o.c.signal << " | "
      << reaction_name(o.c.expect)
      << (o.c.expect == Reaction::kSafe ? " (<= " + std::to_string(o.c.safe_within_steps) + ")"
                                        : std::string())
      << " | ";
    // The safe state's figures mean something only where one is expected.
    if (o.c.expect == Reaction::kSafe) {
      m << (o.safe_after_steps < 0 ? "never" : fixed(o.safe_after_steps, 0)) << " | "
        << (o.travel_after_m < 0 ? "-" : fixed(o.travel_after_m, 2)) << " | "
        << (o.max_tilt_deg < 0 ? "-" : fixed(o.max_tilt_deg, 0)) << " | ";
    } else {
      m << "- | - | " << (o.max_tilt_deg < 0 ? "-" : fixed(o.max_tilt_deg, 0)) << " | ";
    }
    m << (o.final_mode.empty() ? "-" : o.final_mode)
      << (o.final_mode.empty() ? "" : " (" + fixed(o.last_mode_s, 3) + " s)") << " | "
      << (o.body_contact ? "yes" : "no") << " | " << (o.respawned ? "yes" : "no") << " | "
      << o.state_hash << " | " << (o.pass ? "as expected: " : "**NOT as expected**: ")
      << md_cell(o.verdict) << " |\n";
  }
  m << "\nWhy each process is expected to react so:\n\n";
  for (const auto& p : suite.processes) {
    m << "- **" << p.name << "**: " << md_cell(p.why) << "\n";
    for (const auto& [phase, e] : p.expect)
      if (!e.why.empty()) m << "  - " << phase << ": " << md_cell(e.why) << "\n";
  }
  m << "\nThe final mode is the last `robot_mode` recorded and its stamp (a dead supervisor's, or "
       "a killed recorder's, is its last). Repeat one case: `ascento scenario faults "
    << suite_name << " --only 'PHASE/PROCESS/SIGNAL' --keep` (its recording and logs are kept).\n";
  return m.str();
}

std::string faults_json(const FaultSuite& suite, const std::vector<FaultOutcome>& outcomes,
                        const std::map<std::string, std::string>& healthy_hashes) {
  nlohmann::ordered_json j;
  j["suite"] = suite.file;
  j["stop_for_s"] = suite.stop_for_s;
  j["max_travel_m"] = suite.max_travel_m;
  j["rest_speed_m_s"] = suite.rest_speed_m_s;
  j["max_tilt_deg"] = suite.max_tilt_deg;
  for (const auto& ph : suite.phases) {
    nlohmann::ordered_json p;
    p["name"] = ph.name;
    p["scenario"] = ph.scenario_file;
    p["at_s"] = ph.at_s;
    const auto h = healthy_hashes.find(ph.name);
    p["healthy_state_hash"] = h == healthy_hashes.end() ? "" : h->second;
    j["phases"].push_back(p);
  }
  j["cases"] = nlohmann::ordered_json::array();
  // A figure that could not be measured (-1) is null.
  const auto figure = [](double x) {
    return x < 0 ? nlohmann::ordered_json() : nlohmann::ordered_json(x);
  };
  for (const auto& o : outcomes) {
    nlohmann::ordered_json c;
    c["id"] = o.c.id();
    c["phase"] = o.c.phase;
    c["process"] = o.c.process;
    c["signal"] = o.c.signal;
    c["at_s"] = o.c.at_s;
    c["expect"] = reaction_name(o.c.expect);
    c["safe_within_steps"] = o.c.safe_within_steps;
    c["completed"] = o.ran;
    c["safe_after_steps"] = figure(o.safe_after_steps);
    c["travel_after_m"] = figure(o.travel_after_m);
    c["final_speed_m_s"] = figure(o.final_speed_m_s);
    c["max_tilt_deg"] = figure(o.max_tilt_deg);
    c["body_contact"] = o.body_contact;
    c["final_mode"] = o.final_mode;
    c["last_mode_s"] = o.last_mode_s;
    c["respawned"] = o.respawned;
    c["state_hash"] = o.state_hash;
    c["pass"] = o.pass;
    c["verdict"] = o.verdict;
    c["reproduce"] = o.reproduce;
    c["wall_s"] = o.wall_s;
    j["cases"].push_back(c);
  }
  return j.dump(2) + "\n";
}

}  // namespace ascento::scenario
