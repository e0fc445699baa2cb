// Plots through gnuplot's pngcairo terminal: a data file of index blocks and a script per plot.
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "ascento/scenario/report.hpp"

namespace ascento::scenario {
namespace {

struct Curve {
  std::string signal, title;
};
struct Panel {
  std::string ylabel;
  std::vector<Curve> curves;
};
struct PlotSpec {
  std::string title;
  std::vector<Panel> panels;
  bool side_by_side = false;
};

PlotSpec spec(const std::string& kind) {
  if (kind == "stick_hit")
    return {
        "stick hit: tilt rate and wheel torques",
        {{"theta_dot [rad/s]", {{"theta_dot", "theta dot"}}},
         {"wheel torque [Nm]", {{"wheel_torque_left", "left"}, {"wheel_torque_right", "right"}}}}};
  if (kind == "jump")
    return {"jump: hip torques and the lowest and highest points of the robot",
            {{"hip torque [Nm]", {{"hip_torque_left", "left"}, {"hip_torque_right", "right"}}},
             {"height [m]", {{"lowest_z", "lowest point"}, {"highest_z", "highest point"}}}}};
  if (kind == "stand_up")
    return {
        "stand-up: hip angles and wheel torques",
        {{"hip angle [rad]", {{"hip_angle_left", "left"}, {"hip_angle_right", "right"}}},
         {"wheel torque [Nm]", {{"wheel_torque_left", "left"}, {"wheel_torque_right", "right"}}}},
        true};
  return {"overview",
          {{"tilt [deg]", {{"theta_deg", "theta"}}},
           {"[m/s], [m]", {{"v", "v"}, {"h", "h"}}},
           {"mode (3 balancing, 6 safe stop)", {{"mode", "robot mode (MODE_*)"}}}}};
}

// A gnuplot single-quoted string: a quote inside is doubled.
std::string quoted(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("''") : std::string(1, c);
  return o + "'";
}

}  // namespace

const std::vector<std::string>& plot_kinds() {
  static const std::vector<std::string> k = {"overview", "stick_hit", "jump", "stand_up"};
  return k;
}

bool is_png(const std::string& file, int min_w, int min_h) {
  std::ifstream in(file, std::ios::binary);
  unsigned char b[24] = {};
  if (!in.read(reinterpret_cast<char*>(b), sizeof b)) return false;
  static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  for (int i = 0; i < 8; ++i)
    if (b[i] != sig[i]) return false;
  if (b[12] != 'I' || b[13] != 'H' || b[14] != 'D' || b[15] != 'R') return false;
  const long w = (long(b[16]) << 24) | (b[17] << 16) | (b[18] << 8) | b[19];
  const long h = (long(b[20]) << 24) | (b[21] << 16) | (b[22] << 8) | b[23];
  return w >= min_w && h >= min_h;
}

std::vector<std::string> write_plots(const Scenario& s, const RunData& run, const std::string& dir,
                                     std::vector<std::string>& errors) {
  std::vector<std::string> kinds = {"overview"};
  for (const auto& k : s.plots)
    if (k != "overview") kinds.push_back(k);
  std::vector<std::string> out;
  for (const auto& kind : kinds) {
    const PlotSpec p = spec(kind);
    const std::string base = dir + "/" + kind;
    std::ofstream dat(base + ".dat");
    int index = 0;
    std::ostringstream gp;
    gp << "set terminal pngcairo size " << (p.side_by_side ? 1200 : 900) << ","
       << (p.side_by_side ? 450 : 300 * p.panels.size()) << " font 'sans,10'\n"
       << "set output '" << base << ".png'\n"
       << "set termoption noenhanced\nset grid\nset key top right\n"
       << "set multiplot layout " << (p.side_by_side ? 1 : p.panels.size()) << ","
       << (p.side_by_side ? p.panels.size() : 1) << " title "
       << quoted(s.name + ": " + p.title + " (seed " + std::to_string(s.seed) + ")") << "\n";
    bool any = false;
    for (const auto& panel : p.panels) {
      gp << "set xlabel 'sim time [s]'\nset ylabel '" << panel.ylabel << "'\nplot ";
      bool first = true;
      for (const auto& c : panel.curves) {
        const auto it = run.signals.find(c.signal);
        if (it == run.signals.end() || it->second.t.empty()) {
          errors.push_back("plot " + kind + ": no samples of " + c.signal);
          continue;
        }
        // Every 2 ms is plenty for a figure and keeps the files small.
        const auto& q = it->second;
        double next = -1;
        for (std::size_t i = 0; i < q.t.size(); ++i) {
          if (q.t[i] < next && i + 1 != q.t.size()) continue;
          dat << q.t[i] << " " << q.x[i] << "\n";
          next = q.t[i] + 0.002;
        }
        dat << "\n\n";
        gp << (first ? "" : ", ") << "'" << base << ".dat' index " << index << " using 1:2 with "
           << (c.signal == "mode" ? "steps lw 2" : "lines") << " title '" << c.title << "'";
        ++index;
        first = false;
        any = true;
      }
      if (first) gp << "0 notitle";
      gp << "\n";
    }
    gp << "unset multiplot\n";
    dat.close();
    if (!any) continue;
    std::ofstream(base + ".gp") << gp.str();
    const std::string cmd = "gnuplot '" + base + ".gp' > '" + base + ".gnuplot.log' 2>&1";
    const int rc = std::system(cmd.c_str());
    if (rc != 0 || !is_png(base + ".png", 100, 100)) {
      errors.push_back("plot " + kind + ": gnuplot failed (status " +
                       std::to_string(WEXITSTATUS(rc)) + "; is gnuplot-nox installed? see " + base +
                       ".gnuplot.log)");
      continue;
    }
    out.push_back(base + ".png");
  }
  return out;
}

}  // namespace ascento::scenario
