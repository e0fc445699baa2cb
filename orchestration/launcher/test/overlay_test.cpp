// A lockstep run's deployment from a base and an overlay (launch/overlay.hpp): what each part of
// the overlay changes in the committed sim deployments, what it leaves, and the errors that name
// who asked for a change the base cannot take. YAML only: nothing is launched.
#include "ascento/launch/overlay.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "ascento/framework/params.hpp"
#include "ascento/launch/deployment.hpp"
#include "ascento/testing/process.hpp"

namespace fs = std::filesystem;
using namespace ascento::launch;
using ascento::params::ConfigError;

namespace {

const std::string kOut = "/run/out";  // the generated configs' folder (nothing is written)

std::string root() { return ascento::testing::source_path(""); }
YAML::Node load_base(const std::string& file) { return YAML::LoadFile(root() + file); }

// The process of `d` named `name`; fails the test if there is none.
YAML::Node process(const OverlaidDeployment& d, const std::string& name) {
  for (const auto& p : d.file["deployment"]["processes"])
    if (p["name"].as<std::string>() == name) return p;
  ADD_FAILURE() << "no process " << name;
  return {};
}
std::vector<std::string> names(const YAML::Node& seq) {
  std::vector<std::string> v;
  for (const auto& n : seq) v.push_back(n.as<std::string>());
  return v;
}
std::vector<std::string> process_names(const OverlaidDeployment& d) {
  std::vector<std::string> v;
  for (const auto& p : d.file["deployment"]["processes"]) v.push_back(p["name"].as<std::string>());
  return v;
}
YAML::Node config(const OverlaidDeployment& d, const std::string& path) {
  for (const auto& c : d.configs)
    if (c.path == path) return c.content;
  ADD_FAILURE() << "no generated config " << path;
  return {};
}

// The ConfigError `f` throws; fails the test if it throws none.
template <class F>
ConfigError error_of(F f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "no ConfigError";
  return ConfigError("", "", "");
}

DeploymentOverlay split_run() {
  DeploymentOverlay o;
  o.base = "config/deployments/sim.yaml";
  o.name = "run-1";
  o.params = {{"supervisor.setpoint.enable_on_start", "true"}, {"jump.max_height_m", "0.4"}};
  o.non_fatal = {{"estimator", {"run.yaml:3", "events.kill"}}};
  o.processes.push_back({YAML::Load("{name: recorder, executable: ascento_recorder}"), true});
  o.processes.push_back({YAML::Load("{name: rogue, executable: rogue, fatal: false}"), false});
  o.operator_script = YAML::Load("{timeline: [{t: 0.0, enable: true}]}");
  auto& sim = o.simulator;
  sim.seed = 7;
  sim.initial_state = "sitting";
  sim.duration_s = 2.5;
  sim.end_linger_s = 1;
  sim.pause_at_s = {1.5, 2.0};
  sim.disturbances =
      YAML::Load("[{kind: force, start_s: 1.0, duration_s: 0.1, vector: [20, 0, 0]}]");
  sim.world_file = "sim/worlds/step_10cm.yaml";
  sim.count_readers["clock"] = {"supervisor", "operator_script"};
  sim.count_readers["tof"] = {"jump"};
  sim.extra_readers = {{"ground_truth", 1}, {"imu", 1}};
  sim.params = {{"simulator.lockstep.answer_timeout_s", "20"}};
  sim.ends_deployment = true;
  return o;
}

}  // namespace

TEST(DeploymentOverlay, SplitBaseTakesTheRunsProcessesAndParameters) {
  const YAML::Node base = load_base("config/deployments/sim.yaml");
  const YAML::Node before = YAML::Clone(base);
  const OverlaidDeployment d = apply_overlay(base, split_run(), root(), kOut);
  const YAML::Node dep = d.file["deployment"];
  EXPECT_EQ(dep["name"].as<std::string>(), "run-1");
  EXPECT_EQ(dep["qos_variant"].as<std::string>(), "reliable");
  EXPECT_FALSE(dep["shutdown"]) << "the overlay gives no shutdown and the base has none";
  // The base's processes in its order, the added ones, the operator, the simulator last.
  EXPECT_EQ(process_names(d),
            (std::vector<std::string>{"estimator", "lqr", "jump", "recovery", "supervisor",
                                      "recorder", "rogue", "operator", "simulator"}));
  // Each parameter on the process hosting its section, beside the base's own.
  const YAML::Node sup = process(d, "supervisor")["params"];
  EXPECT_EQ(sup["supervisor.setpoint.enable_on_start"].as<std::string>(), "true");
  EXPECT_EQ(sup["supervisor.fusion.wait_for_jump"].as<std::string>(), "true");
  // With the scripted operator each lockstep step waits for its command.
  EXPECT_EQ(sup["supervisor.fusion.wait_for_operator"].as<std::string>(), "true");
  EXPECT_FALSE(sup["jump.max_height_m"]);
  EXPECT_EQ(process(d, "jump")["params"]["jump.max_height_m"].as<std::string>(), "0.4");
  EXPECT_FALSE(process(d, "lqr")["params"]);
  EXPECT_FALSE(process(d, "simulator")["params"]["supervisor.setpoint.enable_on_start"]);
  EXPECT_FALSE(process(d, "estimator")["fatal"].as<bool>());
  EXPECT_FALSE(process(d, "lqr")["fatal"]);
  // The operator reads its generated section with sim time.
  const YAML::Node op = process(d, "operator");
  EXPECT_EQ(op["executable"].as<std::string>(), "ascento_operator_script");
  EXPECT_EQ(names(op["args"]), std::vector<std::string>{"--sim-time"});
  EXPECT_EQ(names(op["config"]), std::vector<std::string>{kOut + "/operator.yaml"});
  EXPECT_EQ(
      config(d, kOut + "/operator.yaml")["operator_script"]["timeline"][0]["enable"].as<bool>(),
      true);
  // The input is left as it was.
  EXPECT_EQ(YAML::Dump(base), YAML::Dump(before));
}

TEST(DeploymentOverlay, SimulatorRunsTheRunsSettingsAndWaitsForItsReaders) {
  const OverlaidDeployment d =
      apply_overlay(load_base("config/deployments/sim.yaml"), split_run(), root(), kOut);
  const YAML::Node p = process(d, "simulator");
  // After every process but the one added without simulator_after; it ends the deployment.
  EXPECT_EQ(names(p["after"]), (std::vector<std::string>{"estimator", "lqr", "jump", "recovery",
                                                         "supervisor", "recorder", "operator"}));
  EXPECT_TRUE(p["ends_deployment"].as<bool>());
  // Its settings file and the run's world in place of the base's; the rest made absolute.
  EXPECT_EQ(names(p["config"]),
            (std::vector<std::string>{
                root() + "config/robot.yaml", root() + "config/sim.yaml", kOut + "/simulator.yaml",
                root() + "sim/worlds/step_10cm.yaml", root() + "sim/initial_states.yaml"}));
  EXPECT_EQ(p["params"]["simulator.lockstep.answer_timeout_s"].as<std::string>(), "20");
  const YAML::Node sim = config(d, kOut + "/simulator.yaml")["simulator"];
  EXPECT_EQ(sim["mode"].as<std::string>(), "lockstep");
  EXPECT_EQ(sim["seed"].as<int>(), 7);
  EXPECT_EQ(sim["initial_state"].as<std::string>(), "sitting");
  EXPECT_EQ(sim["duration_s"].as<double>(), 2.5);
  EXPECT_EQ(sim["lockstep"]["end_linger_s"].as<double>(), 1.0);
  EXPECT_EQ(sim["lockstep"]["pause_at_s"].as<std::vector<double>>(),
            (std::vector<double>{1.5, 2.0}));
  EXPECT_EQ(sim["disturbances"][0]["kind"].as<std::string>(), "force");
  // Untouched settings stay those of config/simulator.yaml.
  const YAML::Node file = YAML::LoadFile(root() + "config/simulator.yaml")["simulator"];
  EXPECT_EQ(sim["lockstep"]["ready_timeout_s"].as<double>(),
            file["lockstep"]["ready_timeout_s"].as<double>());
  // Readers: clock = the supervisor and the operator; tof = the jump node; imu = the file's
  // count plus the extra reader; ground_truth = the extra reader alone; the others as filed.
  const YAML::Node er = sim["lockstep"]["expect_readers"];
  EXPECT_EQ(er["clock"].as<int>(), 2);
  EXPECT_EQ(er["tof"].as<int>(), 1);
  EXPECT_EQ(er["imu"].as<int>(), file["lockstep"]["expect_readers"]["imu"].as<int>() + 1);
  EXPECT_EQ(er["ground_truth"].as<int>(), 1);
  EXPECT_EQ(er["wheel_state"].as<int>(),
            file["lockstep"]["expect_readers"]["wheel_state"].as<int>());
}

// A container hosts every node type (and TYPE:NAME name) it lists; a single-node process the
// node of its executable's name.
TEST(DeploymentOverlay, ParametersGoToTheContainerHostingTheirNode) {
  EXPECT_TRUE(
      hosts(YAML::Load("{name: s, executable: ascento_container, nodes: [lqr:balance]}"), "lqr"));
  EXPECT_TRUE(hosts(YAML::Load("{name: s, executable: ascento_container, nodes: [lqr:balance]}"),
                    "balance"));
  EXPECT_FALSE(hosts(YAML::Load("{name: s, executable: ascento_lqr, nodes: [estimator]}"), "lqr"));
  EXPECT_TRUE(hosts(YAML::Load("{name: s, executable: ascento_lqr}"), "lqr"));

  DeploymentOverlay o = split_run();
  o.base = "config/deployments/sim-composed.yaml";
  o.non_fatal.clear();
  o.params = {{"supervisor.setpoint.enable_on_start", "true"}, {"lqr.weights.q_theta", "50"}};
  const OverlaidDeployment d =
      apply_overlay(load_base("config/deployments/sim-composed.yaml"), o, root(), kOut);
  const YAML::Node stack = process(d, "stack")["params"];
  EXPECT_EQ(stack["supervisor.setpoint.enable_on_start"].as<std::string>(), "true");
  EXPECT_EQ(stack["lqr.weights.q_theta"].as<std::string>(), "50");
  EXPECT_EQ(stack["supervisor.fusion.wait_for_recovery"].as<std::string>(), "true");
  EXPECT_EQ(names(process(d, "simulator")["after"]),
            (std::vector<std::string>{"stack", "recorder", "operator"}));
  const YAML::Node er =
      config(d, kOut + "/simulator.yaml")["simulator"]["lockstep"]["expect_readers"];
  EXPECT_EQ(er["tof"].as<int>(), 1) << "the container hosts the jump node";
}

// A base running the simulator in the stack's container (sim-single.yaml): the composable added
// processes (the recorder, the operator) become nodes of it, the others stay processes; the
// base's best-effort variant stays.
TEST(DeploymentOverlay, SingleProcessBaseTakesTheComposableProcessesIn) {
  DeploymentOverlay o = split_run();
  o.base = "config/deployments/sim-single.yaml";
  o.non_fatal.clear();
  o.processes[0].composable = true;  // the recorder
  o.processes[0].entry["params"]["recorder.output"] = "/run/out/recording.mcap";
  o.simulator.ends_deployment = true;
  const OverlaidDeployment d =
      apply_overlay(load_base("config/deployments/sim-single.yaml"), o, root(), kOut);
  EXPECT_FALSE(d.file["deployment"]["qos_variant"]) << "the base sets none";
  EXPECT_EQ(process_names(d), (std::vector<std::string>{"rogue", "simulator"}));
  EXPECT_EQ(d.simulator_process, "simulator");
  EXPECT_EQ(d.host_of.at("recorder"), "simulator");
  EXPECT_EQ(d.host_of.at("operator"), "simulator");
  EXPECT_EQ(d.host_of.at("rogue"), "rogue");
  const YAML::Node p = process(d, "simulator");
  EXPECT_EQ(names(p["nodes"]),
            (std::vector<std::string>{"simulator", "estimator", "lqr", "jump", "recovery",
                                      "supervisor", "recorder", "operator_script"}));
  EXPECT_EQ(names(p["args"]), std::vector<std::string>{"--sim-time"});
  const std::vector<std::string> cfg = names(p["config"]);
  EXPECT_EQ(cfg.back(), kOut + "/operator.yaml");
  EXPECT_EQ(std::count(cfg.begin(), cfg.end(), kOut + "/simulator.yaml"), 1);
  EXPECT_EQ(std::count(cfg.begin(), cfg.end(), root() + "sim/worlds/step_10cm.yaml"), 1);
  EXPECT_EQ(p["params"]["recorder.output"].as<std::string>(), "/run/out/recording.mcap");
  EXPECT_EQ(p["params"]["supervisor.setpoint.enable_on_start"].as<std::string>(), "true");
  EXPECT_EQ(p["params"]["supervisor.fusion.wait_for_jump"].as<std::string>(), "true");
  EXPECT_FALSE(p["after"]) << "nothing it waits for runs beside it (rogue: not simulator_after)";
  EXPECT_TRUE(p["ends_deployment"].as<bool>());
  const YAML::Node er =
      config(d, kOut + "/simulator.yaml")["simulator"]["lockstep"]["expect_readers"];
  EXPECT_EQ(er["tof"].as<int>(), 1) << "the container hosts the jump node";
  EXPECT_GE(er["clock"].as<int>(), 2) << "supervisor and operator";
}

// The run's settings win over the base's simulator params; a count of readers the base sets
// there is raised there; an inline world is written beside the deployment.
TEST(DeploymentOverlay, BaseOverridesOfTheRunsSettingsGiveWay) {
  const YAML::Node base = YAML::Load(R"(
deployment:
  name: b
  shutdown: {sigint_timeout_s: 9, sigterm_timeout_s: 8}
  processes:
    - {name: supervisor, executable: ascento_supervisor}
    - name: simulator
      executable: ascento_sim
      config: [config/simulator.yaml, sim/worlds/flat.yaml]
      params:
        simulator.seed: "3"
        simulator.duration_s: "9"
        simulator.lockstep.expect_readers.imu: "2"
        simulator.lockstep.match_settle_s: "0.5"
)");
  DeploymentOverlay o;
  o.base = "b.yaml";
  o.shutdown = ShutdownTimeouts{.sigint_timeout_s = 3, .sigterm_timeout_s = 1};
  o.simulator.world = YAML::Load("{name: slippery, ground_friction: 0.3}");
  o.simulator.extra_readers = {{"imu", 1}};
  const OverlaidDeployment d = apply_overlay(base, o, root(), kOut);
  EXPECT_EQ(d.file["deployment"]["shutdown"]["sigint_timeout_s"].as<double>(), 9)
      << "the base's own shutdown stays";
  const YAML::Node params = process(d, "simulator")["params"];
  EXPECT_FALSE(params["simulator.seed"]);
  EXPECT_FALSE(params["simulator.duration_s"]);
  EXPECT_EQ(params["simulator.lockstep.match_settle_s"].as<std::string>(), "0.5");
  EXPECT_EQ(params["simulator.lockstep.expect_readers.imu"].as<std::string>(), "3");
  EXPECT_EQ(names(process(d, "simulator")["config"]),
            (std::vector<std::string>{kOut + "/simulator.yaml", kOut + "/world.yaml"}));
  EXPECT_EQ(config(d, kOut + "/world.yaml")["world"]["ground_friction"].as<double>(), 0.3);
  EXPECT_EQ(names(process(d, "simulator")["after"]), std::vector<std::string>{"supervisor"});
  EXPECT_FALSE(process(d, "simulator")["ends_deployment"].as<bool>());
  EXPECT_EQ(process_names(d), (std::vector<std::string>{"supervisor", "simulator"}))
      << "no operator without an operator_script";
  EXPECT_FALSE(process(d, "supervisor")["params"]["supervisor.fusion.wait_for_operator"])
      << "nothing to wait for without an operator";

  YAML::Node unset = YAML::Clone(base);
  unset["deployment"].remove("shutdown");
  const OverlaidDeployment d2 = apply_overlay(unset, o, root(), kOut);
  EXPECT_EQ(d2.file["deployment"]["shutdown"]["sigint_timeout_s"].as<double>(), 3);
  EXPECT_EQ(d2.file["deployment"]["shutdown"]["sigterm_timeout_s"].as<double>(), 1);
}

TEST(DeploymentOverlay, ErrorsNameWhoAskedAndWhatTheBaseLacks) {
  DeploymentOverlay o = split_run();
  o.base = "bases/x.yaml";
  o.base_origin = {"scenario.yaml", "scenario.deployment"};
  auto e = error_of([&] { apply_overlay(YAML::Load("deployment: {name: x}"), o, root(), kOut); });
  EXPECT_EQ(e.location(), "scenario.yaml");
  EXPECT_EQ(e.key(), "scenario.deployment");
  EXPECT_EQ(e.reason(), "bases/x.yaml has no deployment.processes");

  e = error_of([&] {
    apply_overlay(YAML::Load("deployment: {processes: [{name: a, executable: ascento_lqr}]}"), o,
                  root(), kOut);
  });
  EXPECT_EQ(e.location(), "scenario.yaml");
  EXPECT_EQ(e.reason(),
            "bases/x.yaml has no ascento_sim process nor a container hosting node simulator");

  o.non_fatal = {{"estimatr", {"scenario.yaml:12", "scenario.events.kill"}}};
  e = error_of([&] { apply_overlay(load_base("config/deployments/sim.yaml"), o, root(), kOut); });
  EXPECT_EQ(e.location(), "scenario.yaml:12");
  EXPECT_EQ(e.key(), "scenario.events.kill");
  EXPECT_EQ(e.reason(),
            "the deployment bases/x.yaml has no process 'estimatr' (processes: estimator, jump, "
            "lqr, recovery, simulator, supervisor)");

  // Without an origin the errors name the base itself.
  o.base_origin = {};
  e = error_of([&] { write_overlaid_deployment(o, root(), "/nonexistent"); });
  EXPECT_EQ(e.location(), "bases/x.yaml");
  EXPECT_EQ(e.key(), "deployment.processes");
  EXPECT_EQ(e.reason(), "bases/x.yaml cannot be read");
}

// The written deployment is one the launcher takes, with the generated configs beside it.
TEST(DeploymentOverlay, WrittenDeploymentLoadsInTheLauncher) {
  const std::string dir = ascento::testing::make_temp_dir("overlay");
  const DeploymentOverlay o = split_run();
  const WrittenDeployment w = write_overlaid_deployment(o, root(), dir);
  const std::string& file = w.file;
  EXPECT_EQ(file, dir + "/deployment.yaml");
  EXPECT_EQ(w.simulator_process, "simulator");
  EXPECT_EQ(w.log_of("operator"), "operator");
  EXPECT_EQ(w.log_of("estimator"), "estimator");
  for (const char* f : {"deployment.yaml", "simulator.yaml", "operator.yaml"})
    EXPECT_EQ(ascento::testing::read_text_file(dir + "/" + f).rfind("# " + o.note + "\n", 0), 0u)
        << f;
  const auto d = load_deployment(file, root());
  ASSERT_EQ(d.processes.size(), 9u);
  EXPECT_EQ(d.processes.back().name, "simulator");
  EXPECT_EQ(d.qos_variant, "reliable");
  fs::remove_all(dir);
}
