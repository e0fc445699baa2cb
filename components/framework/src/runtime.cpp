#include "ascento/framework/runtime.hpp"

#include <sys/mman.h>
#include <systemd/sd-daemon.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <any>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <stdexcept>

#include "ascento/framework/context.hpp"
#include "ascento/framework/registry.hpp"
#include "ascento/framework/signals.hpp"
#include "ascento/msg/system.h"

namespace ascento::fw {
namespace {

// With --sim-time, the process's clock follows the `clock` topic (the simulator's or a player's).
class ClockFollower final : public Node {
 public:
  ClockFollower(Context& ctx, std::string name) : Node(ctx, std::move(name)) {
    subscribe(topics::kClock, [this](const data::Clock& c, const SampleMeta&) {
      if (!context().sim_clock()->update(c.header.stamp_ns)) count_rejected_input();
    });
  }
};

// {"process": P, "nodes": [{"name": N, "publishes": [...], "subscribes": [...]}]}: what the
// deployment graph (`ascento graph`) is drawn from.
std::string describe(const std::string& process, const std::vector<std::unique_ptr<Node>>& nodes) {
  auto list = [](const std::vector<std::string>& v) {
    std::string s = "[";
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", \"" : "\"") + v[i] + "\"";
    return s + "]";
  };
  std::string out = "{\"process\": \"" + process + "\", \"nodes\": [";
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    out += std::string(i ? ", " : "") + "{\"name\": \"" + nodes[i]->name() +
           "\", \"publishes\": " + list(nodes[i]->publications()) +
           ", \"subscribes\": " + list(nodes[i]->subscriptions()) + "}";
  }
  return out + "]}";
}

struct Args {
  std::vector<std::pair<std::string, std::string>> nodes;  // (type, name)
  std::vector<std::string> configs;
  std::vector<std::string> overrides;
  ContextOptions ctx;
  bool domain_given = false;
  bool list = false;
  bool describe = false;
  bool help = false;
};

void usage(const char* exe, const std::string& def) {
  std::cout
      << "usage: " << exe << " [options]\n"
      << "Runs node(s) of the Ascento stack (default node type: " << def << ").\n\n"
      << "  --node TYPE[:NAME]        a node to host (repeat to compose several in this process)\n"
      << "  --config FILE             a parameter file (repeatable; sections merge)\n"
      << "  -p SECTION.KEY=VALUE      override one parameter (repeatable)\n"
      << "  --domain N                DDS domain (default: $ASCENTO_DOMAIN_ID or 0)\n"
      << "  --qos FILE                QoS profile XML (default: embedded config/dds_profiles.xml)\n"
      << "  --participant-profile P   participant profile in that XML (discovery, transports)\n"
      << "  --qos-variant V           take <family>.V.reader profiles where they exist (rt)\n"
      << "  --manifest FILE           topic manifest (default: embedded config/topics.yaml)\n"
      << "  --sim-time                follow the `clock` topic\n"
      << "  --name NAME               process (participant) name\n"
      << "  --list-nodes              list the node types this executable hosts\n"
      << "  --describe                configure the nodes, print what each publishes and\n"
      << "                            subscribes to (one JSON line), exit without activating\n"
      << "Exit status: 0 clean shutdown, 1 runtime error, 2 configuration error, 64 usage.\n";
}

}  // namespace

const std::vector<std::string>& options_with_value() {
  static const std::vector<std::string> kValued = {"--node",
                                                   "--config",
                                                   "-p",
                                                   "--param",
                                                   "--domain",
                                                   "--qos",
                                                   "--participant-profile",
                                                   "--qos-variant",
                                                   "--manifest",
                                                   "--name"};
  return kValued;
}

namespace {

// VmLck of this process in kB (/proc/self/status); -1 if it cannot be read.
long locked_kb() {
  std::FILE* f = std::fopen("/proc/self/status", "r");
  if (!f) return -1;
  char line[256];
  long kb = -1;
  while (std::fgets(line, sizeof line, f)) {
    if (std::sscanf(line, "VmLck: %ld kB", &kb) == 1) break;
  }
  std::fclose(f);
  return kb;
}

Args parse(int argc, char** argv, const std::string& def) {
  Args a;
  a.ctx.process_name = def;
  auto need = [&](int& i) -> std::string {
    if (i + 1 >= argc) throw std::invalid_argument(std::string(argv[i]) + " needs a value");
    return argv[++i];
  };
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    if (s == "--help" || s == "-h") {
      a.help = true;
    } else if (s == "--list-nodes") {
      a.list = true;
    } else if (s == "--describe") {
      a.describe = true;
    } else if (s == "--node") {
      const std::string v = need(i);
      const auto c = v.find(':');
      a.nodes.emplace_back(v.substr(0, c),
                           c == std::string::npos ? v.substr(0, c) : v.substr(c + 1));
    } else if (s == "--config") {
      a.configs.push_back(need(i));
    } else if (s == "-p" || s == "--param") {
      a.overrides.push_back(need(i));
    } else if (s == "--domain") {
      const std::string v = need(i);
      char* end = nullptr;
      const long d = std::strtol(v.c_str(), &end, 10);
      if (*end || d < 0 || d > 232)
        throw std::invalid_argument("--domain: expected 0..232, got " + v);
      a.ctx.domain_id = static_cast<int>(d);
      a.domain_given = true;
    } else if (s == "--qos") {
      a.ctx.qos_file = need(i);
    } else if (s == "--participant-profile") {
      a.ctx.participant_profile = need(i);
    } else if (s == "--qos-variant") {
      a.ctx.qos_variant = need(i);
    } else if (s == "--manifest") {
      a.ctx.manifest_file = need(i);
    } else if (s == "--sim-time") {
      a.ctx.use_sim_time = true;
    } else if (s == "--name") {
      a.ctx.process_name = need(i);
    } else {
      throw std::invalid_argument("unknown argument '" + s + "'");
    }
  }
  if (a.nodes.empty()) a.nodes.emplace_back(def, def);
  if (!a.domain_given) a.ctx.domain_id = resolve_domain_id(0);
  if (const char* v = std::getenv("ASCENTO_QOS_VARIANT"); v && a.ctx.qos_variant.empty()) {
    a.ctx.qos_variant = v;
  }
  return a;
}

}  // namespace

int run_main(int argc, char** argv, const std::string& default_node_type) {
  Args args;
  try {
    args = parse(argc, argv, default_node_type);
  } catch (const std::exception& e) {
    std::cerr << argv[0] << ": " << e.what() << " (see --help)\n";
    return kExitUsage;
  }
  if (args.help) {
    usage(argv[0], default_node_type);
    return kExitOk;
  }
  if (args.list) {
    for (const auto* t : NodeRegistry::all()) std::cout << t->type << "\t" << t->summary << "\n";
    return kExitOk;
  }

  // 1. Every parameter of every node, before any thread exists.
  std::vector<std::any> node_params;
  std::vector<const NodeType*> node_types;
  try {
    const auto tree = params::Tree::load(args.configs, args.overrides);
    for (const auto& [type, name] : args.nodes) {
      const NodeType* t = NodeRegistry::find(type);
      if (!t) {
        std::string known;
        for (const auto* k : NodeRegistry::all()) known += " " + k->type;
        std::cerr << argv[0] << ": unknown node type '" << type
                  << "' (this executable hosts:" << known << ")\n";
        return kExitUsage;
      }
      node_types.push_back(t);
      node_params.push_back(t->load(tree, name));
    }
    for (const auto& o : tree.unread_overridden_sections()) {
      std::cerr << "command line (-p " << o << "): no node of this process reads section '"
                << o.substr(0, o.find('.')) << "'\n";
      return kExitConfigError;
    }
  } catch (const params::ConfigError& e) {
    std::cerr << e.what() << "\n";
    return kExitConfigError;
  } catch (const std::exception& e) {
    std::cerr << argv[0] << ": configuration: " << e.what() << "\n";
    return kExitConfigError;
  }

  // 2. Signals blocked before the participant starts its threads, so they inherit the mask and
  //    only the main thread ever takes SIGINT/SIGTERM.
  block_shutdown_signals();
  if (const char* m = std::getenv("ASCENTO_MLOCKALL"); m && std::string(m) == "1") {
    // Asked for by the deployment (real-time settings): reported if refused, never skipped
    // silently.
    if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
      std::fprintf(stderr, "[%s] realtime: mlockall refused: %s\n", args.ctx.process_name.c_str(),
                   std::strerror(errno));
    } else if (locked_kb() == 0) {
      // Accepted yet nothing locked: a sanitizer's runtime makes mlockall a no-op (its shadow
      // memory cannot be locked). Said as a refusal: the deployment asked for locked memory.
      std::fprintf(stderr,
                   "[%s] realtime: mlockall refused: it returned 0 but VmLck is 0 kB (a "
                   "sanitizer build ignores it)\n",
                   args.ctx.process_name.c_str());
    }
  }

  int code = kExitOk;
  try {
    Context ctx(args.ctx);
    std::vector<std::unique_ptr<Node>> nodes;
    if (ctx.sim_clock())
      nodes.push_back(std::make_unique<ClockFollower>(ctx, args.ctx.process_name + "/clock"));
    for (std::size_t i = 0; i < node_types.size(); ++i) {
      nodes.push_back(node_types[i]->create(ctx, args.nodes[i].second, node_params[i]));
    }
    if (args.describe) {
      std::cout << describe(args.ctx.process_name, nodes) << std::endl;
      return kExitOk;
    }
    // A node whose activation was begun is shut down even if a later one fails, so its workers
    // are stopped while it still exists.
    std::size_t begun = 0;
    try {
      for (auto& n : nodes) {
        ++begun;
        n->activate();
      }
    } catch (...) {
      for (std::size_t i = begun; i-- > 0;) nodes[i]->shutdown();
      throw;
    }
    ctx.start_heartbeats();
    // Under systemd (Type=notify): ready now; the heartbeat thread sends WATCHDOG=1.
    sd_notify(0, "READY=1");
    std::fprintf(stderr, "[%s] %zu node(s) active on domain %d (pid %d)\n",
                 args.ctx.process_name.c_str(), nodes.size(), args.ctx.domain_id, getpid());
    while (!ctx.shutdown_requested()) {
      const int sig = wait_for_shutdown_signal(50'000'000);
      if (sig) {
        std::fprintf(stderr, "[%s] signal %d: shutting down\n", args.ctx.process_name.c_str(), sig);
        ctx.request_shutdown(kExitOk);
      }
    }
    code = ctx.exit_code();
    sd_notify(0, "STOPPING=1");
    ctx.stop_heartbeats();
    for (auto it = nodes.rbegin(); it != nodes.rend(); ++it) (*it)->shutdown();
    nodes.clear();
  } catch (const params::ConfigError& e) {
    std::cerr << e.what() << "\n";
    return kExitConfigError;
  } catch (const std::exception& e) {
    std::cerr << argv[0] << ": " << e.what() << "\n";
    return kExitRuntimeError;
  }
  return code;
}

}  // namespace ascento::fw
