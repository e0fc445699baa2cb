// ascento scenario: run sim scenarios (test/scenarios/*.yaml) and report on them.

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "ascento/framework/cli.hpp"
#include "ascento/framework/context.hpp"
#include "ascento/framework/params.hpp"
#include "ascento/framework/process.hpp"
#include "ascento/scenario/faults.hpp"
#include "ascento/scenario/robustness.hpp"
#include "ascento/scenario/runner.hpp"

namespace fs = std::filesystem;
using namespace ascento::scenario;

namespace {

void usage() {
  std::cout << R"(usage: ascento scenario run FILE... [options]
       ascento scenario check FILE...
       ascento scenario envelope FILE [options]
       ascento scenario robustness FILE... [--draws N] [--seed S] [--draw I | --shard K/N]
                                           [--json FILE] [options]
       ascento scenario merge SHARD.json... [--json FILE]
       ascento scenario faults SUITE.yaml [--only PHASE/PROCESS/SIGNAL]... [--json FILE]
                                          [--markdown FILE] [options]

run       launches each scenario's deployment with the simulator in lockstep, plays its timeline,
          records everything to MCAP, evaluates its criteria and writes into OUT/NAME/:
          report.txt (printed), report.json, junit.xml, plots/*.png; the recording and logs
          are kept for a failed run (and with --keep). Exit 0 if every scenario passed, 1 if one
          failed, 2 for a bad scenario file.
check     reads the files and reports the first error of each (file:line: key: reason).
envelope  searches the boundary of the scenario's `envelope:` variable by bisection (each probe a
          run) and prints one JSON object of figures.
robustness  runs each scenario over N draws of the simulated robot around robot.yaml (body
          mass and inertia, centre of mass height, friction, sensor noise, actuator latency, IMU
          bias: sim.model_error), the controllers keeping the nominal model. Draw I depends on
          (S, I) alone: --draw I repeats one, --shard K/N runs every N-th from the K-th (for
          separate jobs; `merge` joins their JSON). Prints the pass rate per scenario (precision
          criteria left out, their spread shown), the worst draw and how to repeat it; runs go
          to OUT/NAME/draw-I. Exit 0 if every draw passed, 1 if one failed.
merge     joins robustness JSON files of one sweep (same seed, draws and ranges) and reports.
faults    the fault-injection suite (test/faults/suite.yaml): each phase's scenario once as it
          is, then with every process of the suite killed (SIGKILL) and stopped (SIGSTOP) before
          the phase's step, each case judged against its expected reaction (safe within its
          steps, or the trajectory unchanged). Prints the outcome table (Markdown; --markdown,
          --json also write it). Exit 0 if every case reacted as expected, 1 if one did not.

  --out DIR        where the runs write (default log/scenarios)
  --seed N         the simulator's seed instead of the file's (robustness: the draws' seed,
                   default 1; the simulator keeps the file's seed)
  --draws N        robustness: draws per scenario (default 20)
  --draw I         robustness: only draw I (0-based)
  --shard K/N      robustness: the draws I with I % N == K - 1
  --json FILE      robustness, merge: also write the sweep as JSON (faults: the outcomes)
  --markdown FILE  faults: also write the outcome table into FILE
  --only ID        faults: only this case (PHASE/PROCESS/SIGNAL; repeatable)
  --set NAME=V     a value for a variable of the file (${NAME})
  --keep           keep the recording and logs of passing runs too
  --signals        also write every signal the criteria read into OUT/NAME/signals/SIGNAL.csv
                   (t_s,value per sample: for fits and plots of one's own)
  --junit FILE     also write every run's results into FILE (JUnit XML)
  --domain N       DDS domain (default $ASCENTO_DOMAIN_ID, else one of 150..229 from the
                   process id: runs side by side on one machine do not hear each other)
  --no-progress    no progress line on stderr
)";
}

std::string shell_quote(const std::string& s) {
  if (!s.empty() && s.find_first_not_of(
                        "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-./=:,") ==
                        std::string::npos)
    return s;
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

struct Args {
  std::string command;
  std::vector<std::string> files, sets;
  std::string out = "log/scenarios", junit, json, markdown;
  std::vector<std::string> only;
  long long seed = -1, draws = 20, draw = -1;
  std::string shard;
  bool keep = false, signals = false, progress = true;
  int domain = -1;
};

// `ascento scenario COMMAND FILE [--set ...] SELECT --out OUT --keep`: how to repeat one run.
std::string repeat_command(const RunOptions& o, const Args& a, const Scenario& s,
                           const std::string& command, const std::string& select) {
  std::string c = shell_quote(o.bin_dir + "/ascento") + " scenario " + command + " " +
                  shell_quote(fs::absolute(s.file).string());
  for (const auto& v : a.sets) c += " --set " + shell_quote(v);
  return c + " " + select + " --out " + shell_quote(fs::absolute(a.out).string()) + " --keep";
}

std::string reproduce_line(const RunOptions& o, const Args& a, const Scenario& s) {
  return repeat_command(o, a, s, "run", "--seed " + std::to_string(s.seed));
}

// What failed in a run, "name measured; ...; error", for the progress lines.
std::string what_failed(const Outcome& r) {
  std::string failed;
  for (const auto& c : r.results)
    if (!c.pass)
      failed += (failed.empty() ? "" : "; ") + std::string(c.precision ? "(precision) " : "") +
                c.name + " " + c.measured;
  for (const auto& err : r.errors) failed += (failed.empty() ? "" : "; ") + err;
  return failed;
}

RunOptions options(const Args& a, const std::string& root) {
  RunOptions o;
  o.source_root = root;
  o.bin_dir = ascento::cli::executable_dir();
  // A run is a closed world (simulator, stack, recorder, operator); a second run or another
  // deployment on the machine's default domain 0 must not join it. ctest's DDS tests use the
  // domains from 1 up.
  o.domain = a.domain >= 0 ? a.domain
                           : ascento::fw::resolve_domain_id(150 + static_cast<int>(getpid() % 80));
  o.keep = a.keep;
  o.signals = a.signals;
  o.progress = a.progress;
  return o;
}

int envelope(const Args& a, const std::string& root) {
  const Scenario first = load_scenario(a.files[0], root, a.sets);
  if (!first.envelope) {
    std::cerr << a.files[0] << ": scenario."
              << "envelope: missing (an envelope search needs one)\n";
    return 2;
  }
  const Envelope e = *first.envelope;
  RunOptions o = options(a, root);
  // Bisection: `good` is the end at which the scenario passes, `bad` the one at which it fails.
  double good = e.passes_low ? e.low : e.high, bad = e.passes_low ? e.high : e.low;
  std::vector<std::pair<double, bool>> probes;
  auto probe = [&](double v) {
    std::vector<std::string> sets = a.sets;
    char b[64];
    std::snprintf(b, sizeof b, "%s=%.6g", e.variable.c_str(), v);
    sets.emplace_back(b);
    Scenario s = load_scenario(a.files[0], root, sets);
    if (a.seed >= 0) s.seed = static_cast<std::uint64_t>(a.seed);
    o.out_dir =
        fs::absolute(a.out).string() + "/" + s.name + "-envelope/" + std::to_string(probes.size());
    Args with = a;
    with.sets = sets;
    o.command_line = reproduce_line(o, with, s);
    const Outcome r = run_scenario(s, o);
    const std::string failed = what_failed(r);
    std::fprintf(stderr, "[%s] %s = %.4g: %s%s\n", s.name.c_str(), e.variable.c_str(), v,
                 r.pass ? "pass" : "fail", failed.empty() ? "" : (" (" + failed + ")").c_str());
    probes.emplace_back(v, r.pass);
    return r.pass;
  };
  const bool good_ok = probe(good);
  const bool bad_ok = good_ok ? probe(bad) : false;
  double found = NAN;
  std::string note;
  if (!good_ok) {
    note = "fails already at the passing end of the interval";
  } else if (bad_ok) {
    found = bad;
    note = "passes over the whole interval: the boundary lies beyond it";
  } else {
    while (std::abs(bad - good) > e.resolution) {
      const double mid = 0.5 * (good + bad);
      (probe(mid) ? good : bad) = mid;
    }
    found = good;
  }
  std::printf(
      "{\"scenario\": \"%s\", \"figure\": \"%s\", \"variable\": \"%s\", \"value\": %s, "
      "\"first_failing\": %s, \"resolution\": %g, \"runs\": %zu, \"note\": \"%s\", \"probes\": [",
      first.name.c_str(), e.figure.c_str(), e.variable.c_str(),
      std::isfinite(found) ? std::to_string(found).c_str() : "null",
      std::isfinite(found) && !bad_ok ? std::to_string(bad).c_str() : "null", e.resolution,
      probes.size(), note.c_str());
  for (std::size_t i = 0; i < probes.size(); ++i)
    std::printf("%s[%g, %s]", i ? ", " : "", probes[i].first, probes[i].second ? "true" : "false");
  std::printf("]}\n");
  return std::isfinite(found) ? 0 : 1;
}

bool write_file(const std::string& file, const std::string& text) {
  std::ofstream f(file);
  f << text;
  if (!f) std::cerr << "ascento scenario: cannot write " << file << "\n";
  return static_cast<bool>(f);
}

int robustness(const Args& a, const std::string& root) {
  std::vector<Scenario> scenarios;
  for (const auto& f : a.files) scenarios.push_back(load_scenario(f, root, a.sets));
  Sweep sw;
  sw.seed = a.seed >= 0 ? static_cast<std::uint64_t>(a.seed) : 1;
  sw.draws = static_cast<std::uint64_t>(a.draws);
  std::vector<std::uint64_t> indices;
  if (a.draw >= 0) {
    if (a.draw >= a.draws) {
      std::cerr << "ascento scenario robustness: --draw " << a.draw << " is not below --draws "
                << a.draws << "\n";
      return 64;
    }
    indices.push_back(static_cast<std::uint64_t>(a.draw));
  } else {
    const auto [k, n] = a.shard.empty() ? std::pair<int, int>{1, 1} : parse_shard(a.shard);
    indices = shard_indices(sw.draws, k, n);
  }
  RunOptions o = options(a, root);
  for (const auto& base : scenarios) {
    for (const std::uint64_t i : indices) {
      const Draw d = draw_model_error(sw.seed, i, sw.ranges);
      Scenario s = base;
      for (const auto& [k, v] : d.sim_params) s.sim_params[k] = v;
      o.out_dir = fs::absolute(a.out).string() + "/" + s.name + "/draw-" + std::to_string(i);
      o.command_line =
          repeat_command(o, a, s, "robustness",
                         "--seed " + std::to_string(sw.seed) + " --draws " +
                             std::to_string(sw.draws) + " --draw " + std::to_string(i));
      const Outcome r = run_scenario(s, o);
      DrawRun run = from_outcome(r, s, d);
      const std::string what = what_failed(r);
      std::fprintf(stderr, "[%s] draw %llu: %s%s (%.1f s)\n", s.name.c_str(),
                   static_cast<unsigned long long>(i), run.pass ? "pass" : "FAIL",
                   what.empty() ? "" : (": " + what).c_str(), r.wall_s);
      sw.runs.push_back(std::move(run));
    }
  }
  std::cout << robustness_report(sw) << std::flush;
  if (!a.json.empty() && !write_file(a.json, write_sweep_json(sw))) return 1;
  return std::all_of(sw.runs.begin(), sw.runs.end(), [](const DrawRun& r) { return r.pass; }) ? 0
                                                                                              : 1;
}

int faults(const Args& a, const std::string& root) {
  const FaultSuite suite = load_fault_suite(a.files[0], root);
  std::vector<FaultCase> cases = expand(suite);
  for (const auto& id : a.only) {
    if (std::none_of(cases.begin(), cases.end(),
                     [&](const FaultCase& c) { return c.id() == id; })) {
      std::cerr << "ascento scenario faults: --only " << id << ": no such case (PHASE/PROCESS/"
                << "SIGNAL of " << a.files[0] << ")\n";
      return 64;
    }
  }
  if (!a.only.empty())
    std::erase_if(cases, [&](const FaultCase& c) {
      return std::find(a.only.begin(), a.only.end(), c.id()) == a.only.end();
    });
  RunOptions o = options(a, root);
  o.keep_data = true;
  const std::string out = fs::absolute(a.out).string() + "/faults";
  std::map<std::string, std::string> healthy;
  std::map<std::string, Scenario> phases;  // read once, each case is one of them with its fault
  bool all = true;
  for (const auto& ph : suite.phases) {
    if (std::none_of(cases.begin(), cases.end(),
                     [&](const FaultCase& c) { return c.phase == ph.name; }))
      continue;
    // The phase without a fault: its own criteria must hold, and its hash is the reference of
    // the cases expected to leave the trajectory unchanged.
    const Scenario& s =
        phases.emplace(ph.name, load_scenario(ph.scenario_file, root)).first->second;
    o.out_dir = out + "/" + s.name;
    o.command_line = reproduce_line(o, a, s);
    const Outcome r = run_scenario(s, o);
    healthy[ph.name] = r.state_hash;
    std::fprintf(stderr, "[faults] %s without a fault: %s (state hash %s, %.1f s)\n",
                 ph.name.c_str(), r.pass ? "pass" : "FAIL", r.state_hash.c_str(), r.wall_s);
    if (!r.pass) {
      std::cout << text_report(r) << std::flush;
      all = false;
    }
  }
  std::vector<FaultOutcome> outcomes;
  for (const auto& c : cases) {
    const Scenario s = case_scenario(phases.at(c.phase), c, suite);
    o.out_dir = out + "/" + s.name;
    o.command_line = shell_quote(o.bin_dir + "/ascento") + " scenario faults " +
                     shell_quote(fs::absolute(a.files[0]).string()) + " --only " +
                     shell_quote(c.id()) + " --out " + shell_quote(fs::absolute(a.out).string()) +
                     " --keep";
    const Outcome r = run_scenario(s, o);
    outcomes.push_back(judge(c, suite, r, healthy[c.phase],
                             ascento::process::read_text_file(o.out_dir + "/log/launch.log")));
    const auto& x = outcomes.back();
    std::fprintf(stderr, "[faults] %s: %s: %s (%.1f s)\n", c.id().c_str(),
                 x.pass ? "as expected" : "NOT AS EXPECTED", x.verdict.c_str(), r.wall_s);
    all = all && x.pass;
  }
  const std::string md = faults_markdown(suite, outcomes, healthy);
  std::cout << md << std::flush;
  if (!a.markdown.empty() && !write_file(a.markdown, md)) return 1;
  if (!a.json.empty() && !write_file(a.json, faults_json(suite, outcomes, healthy))) return 1;
  return all ? 0 : 1;
}

int merge(const Args& a) {
  std::vector<Sweep> shards;
  for (const auto& f : a.files) {
    std::ifstream in(f);
    if (!in) {
      std::cerr << "ascento scenario merge: cannot read " << f << "\n";
      return 2;
    }
    std::stringstream text;
    text << in.rdbuf();
    shards.push_back(read_sweep_json(text.str(), f));
  }
  const Sweep sw = merge_sweeps(shards);
  std::cout << robustness_report(sw) << std::flush;
  if (!a.json.empty() && !write_file(a.json, write_sweep_json(sw))) return 1;
  bool complete = true;
  for (const auto& s : summarize(sw)) complete = complete && s.missing.empty();
  if (!complete) std::cerr << "ascento scenario merge: some draws are missing (see above)\n";
  return complete && std::all_of(sw.runs.begin(), sw.runs.end(),
                                 [](const DrawRun& r) { return r.pass; })
             ? 0
             : 1;
}

}  // namespace

int main(int argc, char** argv) {
  namespace cli = ascento::cli;
  Args a;
  cli::Parser p("ascento scenario", "run sim scenarios in lockstep: criteria, report, plots, JUnit",
                usage);
  p.value({"--out"}, "DIR", [&](const std::string& v) { a.out = v; })
      .value({"--seed"}, "N",
             [&](const std::string& v) { a.seed = cli::to_integer(v, "--seed", 0, INT64_MAX); })
      .value({"--set"}, "KEY=VALUE", [&](const std::string& v) { a.sets.push_back(v); })
      .flag({"--keep"}, [&] { a.keep = true; })
      .flag({"--signals"}, [&] { a.signals = true; })
      .value({"--junit"}, "FILE", [&](const std::string& v) { a.junit = v; })
      .value({"--json"}, "FILE", [&](const std::string& v) { a.json = v; })
      .value({"--markdown"}, "FILE", [&](const std::string& v) { a.markdown = v; })
      .value({"--only"}, "ID", [&](const std::string& v) { a.only.push_back(v); })
      .value({"--draws"}, "N",
             [&](const std::string& v) { a.draws = cli::to_integer(v, "--draws", 1, 1000000); })
      .value({"--draw"}, "I",
             [&](const std::string& v) { a.draw = cli::to_integer(v, "--draw", 0, 999999); })
      .value({"--shard"}, "K/N", [&](const std::string& v) { a.shard = v; })
      .value({"--domain"}, "N",
             [&](const std::string& v) {
               a.domain = static_cast<int>(cli::to_integer(v, "--domain", 0, 232));
             })
      .flag({"--no-progress"}, [&] { a.progress = false; })
      .positional(
          "command",
          [&](const std::string& v) {
            if (a.command.empty()) {
              a.command = v;
            } else {
              a.files.push_back(v);
            }
          },
          0, 0);
  if (const int rc = p.parse(argc, argv); rc >= 0) return rc;
  if (a.command != "run" && a.command != "check" && a.command != "envelope" &&
      a.command != "robustness" && a.command != "merge" && a.command != "faults") {
    std::cerr << "ascento scenario: expected run, check, envelope, robustness, merge or faults "
                 "(see --help)\n";
    return 64;
  }
  if (a.files.empty() ||
      ((a.command == "envelope" || a.command == "faults") && a.files.size() != 1)) {
    std::cerr << "ascento scenario " << a.command << ": expected "
              << (a.command == "envelope" || a.command == "faults" ? "one" : "a")
              << (a.command == "merge"    ? " robustness JSON file\n"
                  : a.command == "faults" ? " fault suite file\n"
                                          : " scenario file\n");
    return 64;
  }
  if (a.draw >= 0 && !a.shard.empty()) {
    std::cerr << "ascento scenario robustness: --draw and --shard exclude each other\n";
    return 64;
  }
  const char* src = std::getenv("ASCENTO_SOURCE_DIR");
  const std::string root = src && *src ? src : ASCENTO_SOURCE_ROOT;
  try {
    if (a.command == "check") {
      int bad = 0;
      for (const auto& f : a.files) {
        try {
          const auto s = load_scenario(f, root, a.sets);
          std::cout << f << ": ok (" << s.name << ", " << s.criteria.size() << " criteria, "
                    << s.duration_s << " s on " << s.deployment_kind << ")\n";
        } catch (const ascento::params::ConfigError& e) {
          std::cerr << e.what() << "\n";
          ++bad;
        }
      }
      return bad ? 2 : 0;
    }
    if (a.command == "envelope") return envelope(a, root);
    if (a.command == "robustness") return robustness(a, root);
    if (a.command == "merge") return merge(a);
    if (a.command == "faults") return faults(a, root);
    // Read every file first: a bad one stops the run before anything starts.
    std::vector<Scenario> scenarios;
    for (const auto& f : a.files) {
      scenarios.push_back(load_scenario(f, root, a.sets));
      if (a.seed >= 0) scenarios.back().seed = static_cast<std::uint64_t>(a.seed);
    }
    RunOptions o = options(a, root);
    std::vector<Outcome> outcomes;
    bool all = true;
    for (const auto& s : scenarios) {
      o.out_dir = fs::absolute(a.out).string() + "/" + s.name;
      o.command_line = reproduce_line(o, a, s);
      outcomes.push_back(run_scenario(s, o));
      std::cout << text_report(outcomes.back()) << std::flush;
      all = all && outcomes.back().pass;
    }
    if (!a.junit.empty()) {
      std::ofstream j(a.junit);
      j << junit_xml(outcomes);
      if (!j) {
        std::cerr << "ascento scenario: cannot write " << a.junit << "\n";
        return 1;
      }
    }
    return all ? 0 : 1;
  } catch (const ascento::params::ConfigError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "ascento scenario: " << e.what() << "\n";
    return 64;
  } catch (const std::exception& e) {
    std::cerr << "ascento scenario: " << e.what() << "\n";
    return 1;
  }
}
