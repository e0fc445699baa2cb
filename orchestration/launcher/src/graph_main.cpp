// ascento graph: draws a deployment's processes, nodes and topics (see graph.hpp).
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "ascento/framework/cli.hpp"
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

}  // namespace

int main(int argc, char** argv) {
  std::string file, out;
  GraphOptions options;
  ascento::cli::Parser cli(
      "ascento graph", "draw a deployment's processes, nodes and topics (SVG, PNG or DOT)", usage);
  cli.value({"-o"}, "FILE", [&](const std::string& v) { out = v; })
      .value({"--show"}, "TOPIC", [&](const std::string& v) { options.hide.erase(v); })
      .value({"--hide"}, "TOPIC", [&](const std::string& v) { options.hide.insert(v); })
      .positional("deployment file", [&](const std::string& v) { file = v; });
  if (const int rc = cli.parse(argc, argv); rc >= 0) return rc;
  Deployment d;
  try {
    d = load_deployment(file, ASCENTO_SOURCE_ROOT);
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  std::string dot;
  try {
    dot = to_dot(d.name, describe_deployment(d, ascento::cli::executable_dir()), options);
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
