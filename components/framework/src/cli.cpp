#include "ascento/framework/cli.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <stdexcept>

namespace ascento::cli {

Parser::Parser(std::string program, std::string summary, std::function<void()> help)
    : program_(std::move(program)), summary_(std::move(summary)), help_(std::move(help)) {}

Parser& Parser::flag(std::initializer_list<const char*> names, OnFlag on) {
  options_.push_back({{names.begin(), names.end()}, {}, std::move(on), {}});
  return *this;
}

Parser& Parser::value(std::initializer_list<const char*> names, std::string what, OnValue on) {
  options_.push_back({{names.begin(), names.end()}, std::move(what), {}, std::move(on)});
  return *this;
}

Parser& Parser::dds_options(DdsOptions& o) {
  return value({"--domain"}, "N",
               [&o](const std::string& v) {
                 o.domain = static_cast<int>(to_integer(v, "--domain", 0, 232));
               })
      .value({"--qos"}, "FILE", [&o](const std::string& v) { o.qos_file = v; })
      .value({"--participant-profile"}, "P",
             [&o](const std::string& v) { o.participant_profile = v; });
}

Parser& Parser::positional(std::string what, OnValue on, int min, int max) {
  positional_what_ = std::move(what);
  on_positional_ = std::move(on);
  min_positional_ = min;
  max_positional_ = max;
  return *this;
}

Parser& Parser::pass_through(OnValue on, std::vector<std::string> valued) {
  on_unknown_ = std::move(on);
  unknown_valued_ = std::move(valued);
  return *this;
}

const Parser::Option* Parser::find(const std::string& arg) const {
  for (const auto& o : options_) {
    if (std::find(o.names.begin(), o.names.end(), arg) != o.names.end()) return &o;
  }
  return nullptr;
}

int Parser::usage_error(const std::string& what) const {
  std::cerr << program_ << ": " << what << " (see --help)\n";
  return kUsageError;
}

int Parser::parse(int argc, char** argv) {
  int positionals = 0;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--summary") {
        std::cout << summary_ << "\n";
        return 0;
      }
      if (a == "-h" || a == "--help") {
        help_();
        return 0;
      }
      if (const Option* o = find(a)) {
        if (o->what.empty()) {
          o->on_flag();
        } else if (i + 1 >= argc) {
          return usage_error(a + " needs a value (" + o->what + ")");
        } else {
          o->on_value(argv[++i]);
        }
      } else if (a.size() > 1 && a[0] == '-') {
        if (!on_unknown_) return usage_error("unknown option '" + a + "'");
        on_unknown_(a);
        const bool valued =
            std::find(unknown_valued_.begin(), unknown_valued_.end(), a) != unknown_valued_.end();
        if (valued && i + 1 < argc) on_unknown_(argv[++i]);
      } else if (on_positional_ && (max_positional_ == 0 || positionals < max_positional_)) {
        on_positional_(a);
        ++positionals;
      } else if (on_positional_) {
        return usage_error(max_positional_ == 1 ? "one " + positional_what_ + " only"
                                                : "too many arguments: '" + a + "'");
      } else {
        return usage_error("unexpected argument '" + a + "'");
      }
    }
  } catch (const std::invalid_argument& e) {
    return usage_error(e.what());
  }
  if (positionals < min_positional_) return usage_error("no " + positional_what_ + " given");
  return -1;
}

long long to_integer(const std::string& text, const std::string& option, long long min,
                     long long max) {
  long long v = 0;
  const auto* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, v);
  if (r.ec != std::errc() || r.ptr != end || v < min || v > max) {
    throw std::invalid_argument(option + " '" + text + "': expected a whole number in [" +
                                std::to_string(min) + ", " + std::to_string(max) + "]");
  }
  return v;
}

double to_number(const std::string& text, const std::string& option) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(v))
    throw std::invalid_argument(option + " '" + text + "': expected a number");
  return v;
}

std::string executable_dir() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : p.parent_path().string();
}

std::vector<char*> c_argv(std::vector<std::string>& args) {
  std::vector<char*> out;
  out.reserve(args.size() + 1);
  for (auto& s : args) out.push_back(s.data());
  out.push_back(nullptr);
  return out;
}

}  // namespace ascento::cli
