// Renders every component's parameter table from its declaration (params::describe) and checks
// it against the README's copy between `<!-- params:NAME begin -->` and `<!-- params:NAME end -->`
// (--check: exit 1 naming the README and the first differing line) or rewrites it (--write).
//   param_tables --check|--write SOURCE_DIR
#include <cstdio>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "ascento/estimator/estimator_params.hpp"
#include "ascento/jump/jump_config.hpp"
#include "ascento/lqr/lqr_config.hpp"
#include "ascento/model/robot_params.hpp"
#include "ascento/planner/planner_config.hpp"
#include "ascento/recovery/recovery_config.hpp"
#include "ascento/sim/config.hpp"
#include "ascento/supervisor/supervisor_params.hpp"
#include "ascento/teleop/teleop_config.hpp"
#if ASCENTO_PARAM_TABLES_HARDWARE
#include "ascento/hardware/hips/hip_config.hpp"
#include "ascento/hardware/serial/serial_config.hpp"
#include "ascento/hardware/wheels/epos4_config.hpp"
#endif

namespace {

namespace p = ascento::params;

struct Table {
  std::string readme;  // relative to the source root
  std::string name;    // the marker's
  std::function<std::string()> render;
};

// Ranges bounded by the robot are shown by name; the robot's values do not enter the tables.
const ascento::model::RobotParams kRobot{};

std::vector<Table> tables() {
  using namespace ascento;
  std::vector<Table> out = {
      {"components/estimator/README.md", "estimator",
       [] { return p::markdown_table<estimator::EstimatorParams>(); }},
      {"components/supervisor/README.md", "supervisor",
       [] { return p::markdown_table<supervisor::SupervisorParams>(); }},
      {"components/jump/README.md", "jump",
       [] { return p::markdown_table<jump::JumpConfig>(kRobot); }},
      {"components/recovery/README.md", "recovery",
       [] { return p::markdown_table<recovery::RecoveryConfig>(kRobot); }},
      {"components/lqr/README.md", "lqr", [] { return p::markdown_table<lqr::LqrConfig>(kRobot); }},
      {"components/model/README.md", "robot",
       [] { return p::markdown_table<model::RobotParams>(); }},
      {"sim/README.md", "sim", [] { return p::markdown_table<sim::SimConfig>(); }},
      {"components/teleop/README.md", "teleop",
       [] { return p::markdown_table<teleop::TeleopConfig>(); }},
      {"components/planner/README.md", "planner",
       [] { return p::markdown_table<planner::PlannerConfig>(); }},
  };
#if ASCENTO_PARAM_TABLES_HARDWARE
  namespace hw = ascento::hardware;
  const std::vector<Table> drivers = {
      {"hardware/README.md", "wheels", [] { return p::markdown_table<hw::wheels::Epos4Config>(); }},
      {"hardware/README.md", "hips", [] { return p::markdown_table<hw::hips::HipConfig>(); }},
      {"hardware/README.md", "imu",
       [] { return p::markdown_table<hw::serial::ImuDriverConfig>(); }},
      {"hardware/README.md", "tof",
       [] { return p::markdown_table<hw::serial::TofDriverConfig>(); }},
  };
  out.insert(out.end(), drivers.begin(), drivers.end());
#endif
  return out;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// Checks or rewrites one table; returns false (after saying why) if the README differs.
bool process(const std::string& root, const Table& t, bool write) {
  const std::string path = root + "/" + t.readme;
  std::ifstream in(path);
  if (!in) {
    std::fprintf(stderr, "%s: cannot be read\n", path.c_str());
    return false;
  }
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  const std::string begin = "<!-- params:" + t.name + " begin -->";
  const std::string end = "<!-- params:" + t.name + " end -->";
  std::size_t b = lines.size(), e = lines.size();
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i] == begin && b == lines.size()) b = i;
    if (lines[i] == end && b < i) {
      e = i;
      break;
    }
  }
  if (e == lines.size()) {
    std::fprintf(stderr, "%s: no '%s' ... '%s' lines where the table belongs\n", path.c_str(),
                 begin.c_str(), end.c_str());
    return false;
  }
  const std::vector<std::string> want = lines_of(t.render());
  const std::vector<std::string> have(lines.begin() + b + 1, lines.begin() + e);
  if (have == want) return true;
  if (write) {
    std::vector<std::string> out(lines.begin(), lines.begin() + b + 1);
    out.insert(out.end(), want.begin(), want.end());
    out.insert(out.end(), lines.begin() + e, lines.end());
    std::ofstream o(path);
    for (const auto& l : out) o << l << "\n";
    std::printf("%s: table '%s' rewritten\n", path.c_str(), t.name.c_str());
    return true;
  }
  std::size_t i = 0;
  while (i < have.size() && i < want.size() && have[i] == want[i]) ++i;
  std::fprintf(stderr,
               "%s:%zu: the '%s' parameter table differs from its declaration\n  README: %s\n"
               "  declared: %s\n(cmake --build build --target update_param_tables rewrites it)\n",
               path.c_str(), b + 2 + i, t.name.c_str(),
               i < have.size() ? have[i].c_str() : "<end of table>",
               i < want.size() ? want[i].c_str() : "<end of table>");
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc == 3 ? argv[1] : "";
  if (mode != "--check" && mode != "--write") {
    std::fprintf(stderr, "usage: param_tables --check|--write SOURCE_DIR\n");
    return 2;
  }
  bool ok = true;
  for (const Table& t : tables()) ok = process(argv[2], t, mode == "--write") && ok;
  return ok ? 0 : 1;
}
