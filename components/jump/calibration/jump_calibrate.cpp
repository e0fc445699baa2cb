// ascento_jump_calibrate: fits the take-off model's calibration (TakeoffCalibration) to jumps
// at fixed torque scales (calibrate.sh runs them) and prints the fit, a table of model against
// measurement, and the lines for config/jump.yaml.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "ascento/framework/cli.hpp"
#include "ascento/framework/params.hpp"
#include "ascento/jump/calibration.hpp"
#include "ascento/model/robot_params.hpp"

using namespace ascento;

namespace {
const char* kSummary = "fit the jump's take-off model to jumps at fixed torque scales";

// One `t_s,value` file as ascento scenario run --signals writes it.
void read_csv(const std::string& file, std::vector<double>& t, std::vector<double>& x) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file + ": cannot be read");
  std::string line;
  std::getline(in, line);  // header
  int n = 1;
  while (std::getline(in, line)) {
    ++n;
    const auto comma = line.find(',');
    char* end = nullptr;
    const double a = std::strtod(line.c_str(), &end);
    const double b = comma == std::string::npos ? NAN : std::strtod(line.c_str() + comma + 1, &end);
    if (comma == std::string::npos || !std::isfinite(a) || !std::isfinite(b))
      throw std::runtime_error(file + ":" + std::to_string(n) + ": expected t_s,value");
    t.push_back(a);
    x.push_back(b);
  }
}

// The series `x` (on times `tx`) at the times `t` (the previous sample: the signals are sampled
// together at the simulator's step, this only guards against a missing one).
std::vector<double> resample(const std::vector<double>& t, const std::vector<double>& tx,
                             const std::vector<double>& x) {
  std::vector<double> out(t.size(), NAN);
  std::size_t j = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    while (j + 1 < tx.size() && tx[j + 1] <= t[i] + 1e-9) ++j;
    if (!tx.empty() && tx[j] <= t[i] + 1e-9) out[i] = x[j];
  }
  return out;
}

jump::JumpSeries read_jump_series(const std::string& dir) {
  jump::JumpSeries s;
  std::vector<double> tz, tl;
  read_csv(dir + "/wheels_on_ground.csv", s.t, s.wheels_on_ground);
  read_csv(dir + "/z.csv", tz, s.z);
  read_csv(dir + "/lowest_z.csv", tl, s.lowest_z);
  s.z = resample(s.t, tz, s.z);
  s.lowest_z = resample(s.t, tl, s.lowest_z);
  return s;
}

void help() {
  std::cout
      << "usage: ascento_jump_calibrate [--config FILE]... [-p KEY=VALUE]... SCALE=DIR...\n"
      << "       ascento_jump_calibrate --heights [--tolerance M] HEIGHT=DIR...\n"
      << kSummary << ".\n\n"
      << "Each SCALE=DIR is one jump on the spot at that extraction torque scale\n"
      << "(jump.extract.calibration_scale), DIR the signals of its run (ascento scenario run\n"
      << "--signals: wheels_on_ground.csv, z.csv, lowest_z.csv). The configs are the robot's and\n"
      << "the jump's (default config/robot.yaml and config/jump.yaml): the fit keeps their "
         "heights\n"
      << "and gains and replaces the five calibration constants.\n"
      << "With --heights each HEIGHT=DIR is a jump that asked for that apex (m) with the model\n"
      << "as configured: prints the apex it reached and the error (the held-out check); with\n"
      << "--tolerance, exit status 1 if an error exceeds M metres.\n"
      << "Exit status: 0, 1 unreadable run or no fit, 64 usage.\n";
}
}  // namespace

int main(int argc, char** argv) {
  return cli::guarded_main("ascento_jump_calibrate", [&] {
    std::vector<std::string> configs, overrides, runs;
    bool heights = false;
    double tolerance = -1;
    cli::Parser p("ascento_jump_calibrate", kSummary, help);
    p.flag({"--heights"}, [&] { heights = true; })
        .value({"--tolerance"}, "M",
               [&](const std::string& v) { tolerance = cli::to_number(v, "--tolerance"); })
        .value({"--config"}, "FILE", [&](const std::string& v) { configs.push_back(v); })
        .value({"-p"}, "KEY=VALUE", [&](const std::string& v) { overrides.push_back(v); })
        .positional(
            "SCALE=DIR", [&](const std::string& v) { runs.push_back(v); }, 1, 0);
    if (const int rc = p.parse(argc, argv); rc >= 0) return rc;
    if (!heights && runs.size() < 3) {
      std::cerr << "ascento_jump_calibrate: a fit needs at least 3 jumps (got " << runs.size()
                << ")\n";
      return 64;
    }
    if (configs.empty()) configs = {"config/robot.yaml", "config/jump.yaml"};
    const auto tree = params::Tree::load(configs, overrides);
    const auto robot = model::load_robot_params(tree.section("robot"));
    const auto config = jump::load_jump_config(tree.section("jump"), robot);
    std::vector<jump::JumpMeasurement> measured;
    for (const auto& r : runs) {
      const auto eq = r.find('=');
      if (eq == std::string::npos) {
        std::cerr << "ascento_jump_calibrate: " << r << ": expected SCALE=DIR\n";
        return 64;
      }
      const double scale = cli::to_number(r.substr(0, eq), heights ? "HEIGHT" : "SCALE");
      const std::string dir = r.substr(eq + 1);
      try {
        measured.push_back(jump::measure_jump(scale, read_jump_series(dir)));
      } catch (const std::exception& e) {
        std::cerr << "ascento_jump_calibrate: " << dir << ": " << e.what() << "\n";
        return 1;
      }
    }
    if (heights) {
      std::printf("| apex asked | reached | error | flight |\n| --- | --- | --- | --- |\n");
      double worst = 0;
      for (const auto& m : measured) {
        std::printf("| %.3f m | %.3f m | %+.3f m | %.3f s |\n", m.scale, m.apex_m,
                    m.apex_m - m.scale, m.flight_time_s);
        worst = std::max(worst, std::abs(m.apex_m - m.scale));
      }
      std::printf("\nworst error over %zu heights: %.3f m\n", measured.size(), worst);
      if (tolerance >= 0 && worst > tolerance) {
        std::printf("FAIL: beyond the tolerance of %.3f m\n", tolerance);
        return 1;
      }
      return 0;
    }
    const jump::CalibrationFit fit = jump::fit_calibration(robot, config, measured);
    const auto before = jump::make_takeoff_model(robot, config, config.calibration());
    const auto after = jump::make_takeoff_model(robot, config, fit.calibration);
    std::printf(
        "| scale | take-off speed measured | calibrated model | apex measured | calibrated model "
        "| error | model as configured |\n| --- | --- | --- | --- | --- | --- | --- |\n");
    for (const auto& m : measured) {
      const double apex = after.apex_for_scale(m.scale);
      std::printf("| %.3f | %.3f m/s | %.3f m/s | %.3f m | %.3f m | %+.3f m | %.3f m |\n", m.scale,
                  m.takeoff_speed_m_s, after.predict_extension(m.scale).takeoff_speed_m_s, m.apex_m,
                  apex, apex - m.apex_m, before.apex_for_scale(m.scale));
    }
    const auto& c = fit.calibration;
    std::printf(
        "\nfit over %zu jumps: take-off speed rms %.3f m/s; apex rms %.3f m, worst %.3f m\n"
        "config/jump.yaml:\n"
        "  extract:\n    torque_efficiency: %.3f\n    torque_offset_nm: %.2f\n"
        "    liftoff_ratio: %.3f\n"
        "  flight:\n    tuck_share: %.3f\n    tuck_time_s: %.3f\n",
        measured.size(), fit.speed_rms_m_s, fit.apex_rms_m, fit.apex_max_m, c.torque_efficiency,
        c.torque_offset_nm, c.liftoff_ratio, c.tuck_share, c.tuck_time_s);
    return 0;
  });
}
