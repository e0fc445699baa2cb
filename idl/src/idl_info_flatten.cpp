#include <regex>
#include <set>
#include <stdexcept>

#include "ascento/msg/idl_info.hpp"
#include "ascento/msg/idl_util.hpp"

namespace ascento::msg {
namespace {

std::optional<std::string_view> find_text(std::string_view name) {
  for (const auto& [file, text] : idl_files()) {
    if (file == name) return text;
  }
  return std::nullopt;
}

void flatten_into(std::string_view name, std::set<std::string, std::less<>>& done,
                  std::string& out) {
  if (done.count(name)) return;
  done.emplace(name);
  const auto text = find_text(name);
  if (!text) throw std::invalid_argument("IDL file '" + std::string(name) + "' is not embedded");
  static const std::regex include_re(R"re(^\s*#include\s+"([^"]+)"\s*$)re");
  std::string body;
  std::string_view rest = *text;
  while (!rest.empty()) {
    const auto nl = rest.find('\n');
    const std::string line(rest.substr(0, nl));
    rest = nl == std::string_view::npos ? std::string_view{} : rest.substr(nl + 1);
    std::smatch m;
    if (std::regex_match(line, m, include_re)) {
      // Dependencies first, so the flattened text declares every type before its use.
      flatten_into(m[1].str(), done, out);
    } else if (line.find_first_not_of(" \t") != std::string::npos &&
               line[line.find_first_not_of(" \t")] == '#') {
      // Include guards and other directives: flattening already includes each file once, and
      // omgidl readers (Foxglove's among them) take no preprocessor.
    } else {
      body += line;
      body += '\n';
    }
  }
  out += "// ---- " + std::string(name) + " ----\n" + body;
}

}  // namespace

std::optional<std::string> idl_file_defining(std::string_view qualified_type_name) {
  const auto pos = qualified_type_name.rfind("::");
  const std::string simple(pos == std::string_view::npos ? qualified_type_name
                                                         : qualified_type_name.substr(pos + 2));
  const std::regex def_re("struct\\s+" + simple + "\\s*\\{");
  for (const auto& [file, text] : idl_files()) {
    if (std::regex_search(text.begin(), text.end(), def_re)) return std::string(file);
  }
  return std::nullopt;
}

std::string flattened_idl(std::string_view file_name) {
  std::set<std::string, std::less<>> done;
  std::string out;
  flatten_into(file_name, done, out);
  return out;
}

std::string ros2_type_name(std::string_view qualified_type_name) {
  const auto pos = qualified_type_name.rfind("::");
  if (pos == std::string_view::npos) return std::string(qualified_type_name);
  return std::string(qualified_type_name.substr(0, pos)) +
         "::dds_::" + std::string(qualified_type_name.substr(pos + 2)) + "_";
}

}  // namespace ascento::msg
