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
  static const std::vector<std::string> k = {"overview", "stick_hit", "jump", "stand_up",
                                             "navigation"};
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

// The planner's plot: its last map (grey free, black occupied, white unknown), its last path,
// the driven track (ground truth) and the estimator's track, in the map frame, equal axes.
bool write_navigation_plot(const Scenario& s, const RunData& run, const std::string& base,
                           std::vector<std::string>& errors) {
  const MapSnapshot& m = run.map;
  const auto gx = run.signals.find("x"), gy = run.signals.find("y");
  const auto ex = run.signals.find("estimate_x"), ey = run.signals.find("estimate_y");
  if (m.cells.empty()) {
    errors.push_back("plot navigation: no map tiles recorded");
    return false;
  }
  std::ofstream dat(base + ".dat");
  // Block 0: the map as x y value rows, one scan line per block row (gnuplot `with image`).
  for (int j = 0; j < m.height; ++j) {
    for (int i = 0; i < m.width; ++i) {
      const int v = m.cells[static_cast<std::size_t>(j) * m.width + i];
      dat << m.origin_x_m + (i + 0.5) * m.resolution_m << " "
          << m.origin_y_m + (j + 0.5) * m.resolution_m << " "
          << (v < 0    ? 0
              : v == 0 ? 1
                       : 2)
          << "\n";
    }
    dat << "\n";
  }
  dat << "\n";
  auto track = [&](const Series& xs, const Series& ys) {
    for (std::size_t i = 0; i < xs.t.size() && i < ys.t.size(); i += 20)
      dat << xs.x[i] << " " << ys.x[i] << "\n";
    dat << "\n\n";
  };
  for (const auto& p : run.path) dat << p[0] << " " << p[1] << "\n";
  dat << "\n\n";
  int blocks = 2;
  std::ostringstream gp;
  gp << "set terminal pngcairo size 1000,800 font 'sans,10'\n"
     << "set output '" << base << ".png'\nset termoption noenhanced\n"
     << "set title "
     << quoted(s.name + ": the planner's map, path and the driven track (seed " +
               std::to_string(s.seed) + ")")
     << "\nset size ratio -1\nset xlabel 'x [m]'\nset ylabel 'y [m]'\nunset colorbox\n"
     << "set palette defined (0 '#ffffff', 1 '#d0d0d0', 2 '#000000')\nset cbrange [0:2]\n"
     << "set key outside right top\n"
     << "plot '" << base << ".dat' index 0 using 1:2:3 with image notitle, '" << base
     << ".dat' index 1 using 1:2 with linespoints lw 2 pt 7 ps 0.4 lc rgb '#1f77b4' title 'path'";
  if (gx != run.signals.end() && gy != run.signals.end()) {
    track(gx->second, gy->second);
    gp << ", '" << base << ".dat' index " << blocks++
       << " using 1:2 with lines lw 2 lc rgb '#d62728' title 'driven (ground truth)'";
  }
  if (ex != run.signals.end() && ey != run.signals.end()) {
    track(ex->second, ey->second);
    gp << ", '" << base << ".dat' index " << blocks++
       << " using 1:2 with lines lw 1 dt 2 lc rgb '#2ca02c' title 'estimated'";
  }
  gp << "\n";
  dat.close();
  std::ofstream(base + ".gp") << gp.str();
  const std::string cmd = "gnuplot '" + base + ".gp' > '" + base + ".gnuplot.log' 2>&1";
  const int rc = std::system(cmd.c_str());
  if (rc != 0 || !is_png(base + ".png", 100, 100)) {
    errors.push_back("plot navigation: gnuplot failed (see " + base + ".gnuplot.log)");
    return false;
  }
  return true;
}

std::vector<std::string> write_plots(const Scenario& s, const RunData& run, const std::string& dir,
                                     std::vector<std::string>& errors) {
  std::vector<std::string> kinds = {"overview"};
  for (const auto& k : s.plots)
    if (k != "overview") kinds.push_back(k);
  std::vector<std::string> out;
  for (const auto& kind : kinds) {
    if (kind == "navigation") {
      if (write_navigation_plot(s, run, dir + "/" + kind, errors))
        out.push_back(dir + "/" + kind + ".png");
      continue;
    }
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
