// The command lines of the `ascento` tools (launch, graph, scenario, record, play, info, topic):
// options declared once with what they do, `--help` and `--summary`, positional arguments, and
// usage errors that name the option and end with exit status 64 (sysexits' EX_USAGE). No DDS.
//
//   cli::Parser p("ascento graph", "draw a deployment's processes, nodes and topics", usage);
//   p.value({"-o"}, "FILE", [&](const std::string& v) { out = v; });
//   p.flag({"--quiet"}, [&] { quiet = true; });
//   p.positional("deployment file", [&](const std::string& v) { file = v; });
//   if (const int rc = p.parse(argc, argv); rc >= 0) return rc;
#pragma once

#include <cstdio>
#include <exception>
#include <functional>
#include <initializer_list>
#include <string>
#include <vector>

namespace ascento::cli {

constexpr int kUsageError = 64;

// What a tool that joins the DDS domain takes on its command line (Parser::dds_options).
struct DdsOptions {
  int domain = -1;  // -1: $ASCENTO_DOMAIN_ID, else 0 (fw::resolve_domain_id)
  std::string qos_file;
  std::string participant_profile = "ascento.participant";
};

class Parser {
 public:
  using OnFlag = std::function<void()>;
  using OnValue = std::function<void(const std::string&)>;

  // `help` prints the full usage to stdout; `summary` is the one line `ascento` lists.
  Parser(std::string program, std::string summary, std::function<void()> help);

  Parser& flag(std::initializer_list<const char*> names, OnFlag on);
  // An option followed by its value ("-o FILE"); `what` names the value in errors.
  Parser& value(std::initializer_list<const char*> names, std::string what, OnValue on);
  // --domain N (0..232), --qos FILE, --participant-profile P into `o`.
  Parser& dds_options(DdsOptions& o);
  // Arguments that are not options, in order: at most `max` (0: any number), at least
  // `min`. `what` names them in errors ("one deployment file only", "no FILE given").
  Parser& positional(std::string what, OnValue on, int min = 1, int max = 1);
  // Options the table does not name go to `on` instead of being refused (a tool that passes
  // the framework's options through to the node it runs); the value of those listed in
  // `valued` goes along as the next call.
  Parser& pass_through(OnValue on, std::vector<std::string> valued = {});

  // Reads argv. Returns -1 when the program should go on, otherwise the exit status to end with
  // (0 after --help or --summary, kUsageError after a usage error, already printed to stderr).
  int parse(int argc, char** argv);

  // "PROGRAM: what (see --help)" on stderr; returns kUsageError.
  int usage_error(const std::string& what) const;

 private:
  struct Option {
    std::vector<std::string> names;
    std::string what;  // empty: a flag
    OnFlag on_flag;
    OnValue on_value;
  };
  const Option* find(const std::string& arg) const;

  std::string program_, summary_;
  std::function<void()> help_;
  std::vector<Option> options_;
  std::string positional_what_;
  OnValue on_positional_;
  int min_positional_ = 0, max_positional_ = 0;
  OnValue on_unknown_;
  std::vector<std::string> unknown_valued_;
};

// A whole number from an option's value; throws std::invalid_argument naming `option` (which
// Parser::parse reports as a usage error) when `text` is not one or is out of [min, max].
long long to_integer(const std::string& text, const std::string& option, long long min,
                     long long max);
double to_number(const std::string& text, const std::string& option);

// The folder of the running executable (/proc/self/exe), where its sibling binaries are; "."
// if it cannot be read.
std::string executable_dir();

// `args` as a null-terminated argv (pointing into `args`), for a tool that translates its own
// options into another command line (a node's parameters for fw::run_main).
std::vector<char*> c_argv(std::vector<std::string>& args);

// A program's main(): `return cli::guarded_main("NAME", [&] { return run(argc, argv); });`.
// Returns body()'s exit status; an exception escaping it becomes "NAME: what" on stderr and
// exit status 1, never a std::terminate.
template <class Body>
int guarded_main(const char* program, Body&& body) noexcept {
  try {
    return body();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", program, e.what());
  } catch (...) {
    std::fprintf(stderr, "%s: unknown exception\n", program);
  }
  return 1;
}

}  // namespace ascento::cli
