// ascento graph: draws a deployment's processes, nodes and topics (see graph.hpp).
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "ascento/launch/graph.hpp"

namespace fs = std::filesystem;
using namespace ascento::launch;

namespace {
void usage() {
  std::cout << R"(usage: ascento graph DEPLOYMENT.yaml [-o FILE] [--show TOPIC]... [--hide TOPIC]...
Draws the deployment's processes, the nodes each hosts and the topics between them (name, type,
rate), from what every node declares after configuration (each process is run with --describe:
configured, not activated, on DDS domain 232, in a temporary folder).

  -o FILE        FILE.svg or FILE.png (rendered with Graphviz `dot`) or FILE.dot; default: DOT
                 on stdout
  --show TOPIC   draw TOPIC too (heartbeat is left out by default: every node writes it)
  --hide TOPIC   leave TOPIC out
Exit status: 0 drawn, 1 a process could not describe itself or rendering failed, 2 a bad
deployment file, 64 usage.
)";
}

std::string self_dir() {
  std::error_code ec;
  const auto p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : p.parent_path().string();
}
}  // namespace

int main(int argc, char** argv) {
  std::string file, out;
  GraphOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto need = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "ascento graph: " << a << " needs a value\n";
        std::exit(64);
      }
      return argv[++i];
    };
    if (a == "--summary") {
      std::cout << "draw a deployment's processes, nodes and topics (SVG, PNG or DOT)\n";
      return 0;
    } else if (a == "-h" || a == "--help") {
      usage();
      return 0;
    } else if (a == "-o") {
      out = need();
    } else if (a == "--show") {
      options.hide.erase(need());
    } else if (a == "--hide") {
      options.hide.insert(need());
    } else if (!a.empty() && a[0] == '-') {
      std::cerr << "ascento graph: unknown option '" << a << "' (see --help)\n";
      return 64;
    } else if (file.empty()) {
      file = a;
    } else {
      std::cerr << "ascento graph: one deployment file only (see --help)\n";
      return 64;
    }
  }
  if (file.empty()) {
    usage();
    return 64;
  }
  Deployment d;
  try {
    d = load_deployment(file, ASCENTO_SOURCE_ROOT);
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  std::string dot;
  try {
    dot = to_dot(d.name, describe_deployment(d, self_dir()), options);
  } catch (const std::exception& e) {
    std::cerr << "ascento graph: " << e.what() << "\n";
    return 1;
  }
  if (out.empty()) {
    std::cout << dot;
    return 0;
  }
  const std::string ext = fs::path(out).extension().string();
  if (ext == ".dot") {
    std::ofstream(out) << dot;
    return 0;
  }
  if (ext != ".svg" && ext != ".png") {
    std::cerr << "ascento graph: -o " << out << ": the file must end in .svg, .png or .dot\n";
    return 64;
  }
  const std::string cmd = "dot -T" + ext.substr(1) + " -o '" + out + "'";
  FILE* p = popen(cmd.c_str(), "w");
  if (!p) {
    std::cerr << "ascento graph: cannot run Graphviz `dot` (apt install graphviz)\n";
    return 1;
  }
  std::fwrite(dot.data(), 1, dot.size(), p);
  const int rc = pclose(p);
  if (rc != 0) {
    std::cerr << "ascento graph: `" << cmd << "` failed (status " << rc << ")\n";
    return 1;
  }
  std::cerr << "ascento graph: " << d.processes.size() << " processes -> " << out << "\n";
  return 0;
}
