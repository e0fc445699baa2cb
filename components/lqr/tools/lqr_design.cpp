// ascento_lqr_design: designs the gain schedule from config/robot.yaml and
// config/controllers.yaml and writes, per design height, A, B (continuous), F, G (discrete),
// Q, R, S, K (and K_position with integral action) and the closed-loop eigenvalues as YAML, so
// other tools can check the design.
//
// Usage: ascento_lqr_design [--config-dir DIR] [--out FILE] [-p section.key=value ...]
//   DIR defaults to $ASCENTO_CONFIG_DIR, else ./config; FILE defaults to stdout.
// Exit status: 0 on success, 1 for a configuration or design error (message on stderr).
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "ascento/framework/params.hpp"
#include "ascento/lqr/gain_schedule.hpp"
#include "ascento/lqr/lqr_config.hpp"

namespace {

template <class M>
void emit_matrix(YAML::Emitter& out, const char* key, const M& m) {
  out << YAML::Key << key << YAML::Value << YAML::BeginSeq;
  for (int i = 0; i < m.rows(); ++i) {
    out << YAML::Flow << YAML::BeginSeq;
    for (int j = 0; j < m.cols(); ++j) out << m(i, j);
    out << YAML::EndSeq;
  }
  out << YAML::EndSeq;
}

}  // namespace

int main(int argc, char** argv) {
  const char* env = std::getenv("ASCENTO_CONFIG_DIR");
  std::string dir = env ? env : "config";
  std::string out_path;
  std::vector<std::string> overrides;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--config-dir" && i + 1 < argc) {
      dir = argv[++i];
    } else if (a == "--out" && i + 1 < argc) {
      out_path = argv[++i];
    } else if (a == "-p" && i + 1 < argc) {
      overrides.emplace_back(argv[++i]);
    } else {
      std::fprintf(stderr,
                   "usage: ascento_lqr_design [--config-dir DIR] [--out FILE] [-p key=value]\n");
      return 2;
    }
  }
  try {
    const auto tree =
        ascento::params::Tree::load({dir + "/robot.yaml", dir + "/controllers.yaml"}, overrides);
    const auto robot = ascento::model::load_robot_params(tree.section("robot"));
    const auto config = ascento::lqr::load_lqr_config(tree.section("lqr"), robot);
    const auto legs = ascento::model::make_leg_kinematics(robot);
    const auto schedule = ascento::lqr::GainSchedule::design(robot, legs, config);

    YAML::Emitter out;
    out.SetDoublePrecision(12);
    out << YAML::BeginMap;
    out << YAML::Key << "lqr_design" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "state" << YAML::Value << YAML::Flow << YAML::BeginSeq
        << "theta - theta_eq [rad]"
        << "theta_dot [rad/s]"
        << "v [m/s]"
        << "omega [rad/s]";
    if (schedule.has_integral()) out << "p = integral of (v - v_ref) dt [m]";
    out << YAML::EndSeq;
    out << YAML::Key << "input" << YAML::Value << YAML::Flow << YAML::BeginSeq
        << "wheel torque left [Nm]"
        << "wheel torque right [Nm]" << YAML::EndSeq;
    out << YAML::Key << "law" << YAML::Value
        << (schedule.has_integral() ? "u = -K x - K_position p" : "u = -K x");
    out << YAML::Key << "period_s" << YAML::Value << config.period_s;
    out << YAML::Key << "torque_limit_nm" << YAML::Value << config.torque_limit_nm;
    out << YAML::Key << "heights" << YAML::Value << YAML::BeginSeq;
    for (const auto& g : schedule.points()) {
      out << YAML::BeginMap;
      out << YAML::Key << "height_m" << YAML::Value << g.height_m;
      out << YAML::Key << "theta_eq_rad" << YAML::Value << g.theta_eq_rad;
      emit_matrix(out, "A", g.continuous.A);
      emit_matrix(out, "B", g.continuous.B);
      emit_matrix(out, "F", g.discrete.F);
      emit_matrix(out, "G", g.discrete.G);
      emit_matrix(out, "Q", g.Q);
      emit_matrix(out, "R", g.R);
      emit_matrix(out, "S", g.S);
      emit_matrix(out, "K", g.K);
      if (schedule.has_integral()) {
        out << YAML::Key << "q_position" << YAML::Value << g.q_position;
        emit_matrix(out, "K_position", g.K_position);
      }
      out << YAML::Key << "closed_loop_eigenvalues" << YAML::Value << YAML::BeginSeq;
      for (int i = 0; i < g.closed_loop_eigenvalues.size(); ++i) {
        out << YAML::Flow << YAML::BeginSeq << g.closed_loop_eigenvalues(i).real()
            << g.closed_loop_eigenvalues(i).imag() << YAML::EndSeq;
      }
      out << YAML::EndSeq;
      out << YAML::Key << "spectral_radius" << YAML::Value
          << g.closed_loop_eigenvalues.cwiseAbs().maxCoeff();
      out << YAML::Key << "dare_residual_rel" << YAML::Value << g.dare_residual_rel;
      out << YAML::Key << "dare_iterations" << YAML::Value << g.dare_iterations;
      out << YAML::EndMap;
    }
    out << YAML::EndSeq << YAML::EndMap << YAML::EndMap;
    if (out_path.empty()) {
      std::cout << out.c_str() << "\n";
    } else {
      std::ofstream f(out_path);
      f << out.c_str() << "\n";
      if (!f) {
        std::fprintf(stderr, "ascento_lqr_design: cannot write %s\n", out_path.c_str());
        return 1;
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ascento_lqr_design: %s\n", e.what());
    return 1;
  }
  return 0;
}
