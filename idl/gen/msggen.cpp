// ascento_msggen: the message layer generated from idl/*.idl and config/topics.yaml at build time.
//
//   ascento_msggen --idl-dir DIR --manifest topics.yaml --data-out DIR --wire-out DIR FILE.idl...
//
// Writes, from the IDL the project's own parser reads (ascento/idl/parser.hpp):
//   <data-out>/ascento/data/<file>.hpp  plain C++ structs of every IDL struct (namespace
//       ascento::data, std::array for arrays, BoundedString for string<N>, zero-initialised),
//       typed constant groups, MessageTraits with the field visitor; no DDS, no Fast CDR.
//   <data-out>/ascento/data/all.hpp     every file above.
//   <data-out>/ascento/data/names.cpp   the constant groups' names (to_string / from_string).
//   <data-out>/ascento/topics.hpp       a typed handle per manifest topic (ascento::topics::kImu).
//   <wire-out>/ascento/msg/convert.hpp/.cpp  to_wire/from_wire between ascento::data and the
//       fastddsgen types (ascento::msg), WireOf<> / DataOf<> traits.
//
// Constant groups: a run of constants on consecutive lines of one file, with one type, named by
// their longest common prefix ending in '_' ("MODE_"). A group becomes an `enum class` when some
// member names it as its type in its comment ("uint8 mode; // MODE_*", not "... bits") with the
// group's type; the member then has the enum's type. Every other group becomes a struct of
// constants of the group's type (bit masks, indices, controller-specific phases). A constant on a
// line of its own becomes `inline constexpr T kName`.
//
// Every error names the file and what is wrong, and exits 1 without writing anything.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <iterator>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "ascento/idl/parser.hpp"

namespace fs = std::filesystem;
using ascento::idl::Constant;
using ascento::idl::Field;
using ascento::idl::Prim;
using ascento::idl::Schema;
using ascento::idl::Struct;

namespace {

struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw Error(p.string() + ": cannot be read");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Writes only when the content changed, so an unchanged header does not rebuild its includers.
void write_file(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  if (fs::exists(p) && read_file(p) == text) return;
  std::ofstream out(p, std::ios::binary);
  out << text;
  if (!out) throw Error(p.string() + ": cannot be written");
}

std::string camel(std::string_view upper_snake) {
  std::string out;
  bool up = true;
  for (char c : upper_snake) {
    if (c == '_') {
      up = true;
      continue;
    }
    out += up ? static_cast<char>(std::toupper(static_cast<unsigned char>(c)))
              : static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    up = false;
  }
  return out;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string simple_name(const std::string& qualified) {
  const auto p = qualified.rfind("::");
  return p == std::string::npos ? qualified : qualified.substr(p + 2);
}

std::string literal(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}

// The C++ type of each primitive, indexed by Prim (kBool = 0); none for kString and kStruct.
constexpr const char* kCppPrim[] = {
    "bool",          "char",          "std::uint8_t", "std::int8_t",   "std::uint8_t",
    "std::int16_t",  "std::uint16_t", "std::int32_t", "std::uint32_t", "std::int64_t",
    "std::uint64_t", "float",         "double",       nullptr,         nullptr};
static_assert(std::size(kCppPrim) == static_cast<std::size_t>(Prim::kStruct) + 1);

const char* cpp_prim(Prim p) { return kCppPrim[static_cast<std::size_t>(p)]; }

bool is_integer(Prim p) {
  return p != Prim::kBool && p != Prim::kFloat && p != Prim::kDouble && p != Prim::kString &&
         p != Prim::kStruct && p != Prim::kChar;
}

std::string idl_type_text(const Field& f) {
  std::string t = f.type == Prim::kStruct ? simple_name(f.nested->name)
                  : f.type == Prim::kString
                      ? (f.string_bound ? "string<" + std::to_string(f.string_bound) + ">"
                                        : std::string("string"))
                      : std::string(ascento::idl::prim_name(f.type));
  for (auto d : f.dims) t += "[" + std::to_string(d) + "]";
  return t;
}

// ---- constant groups ----

struct Group {
  std::string prefix;    // "MODE_"
  std::string cpp_name;  // "Mode"
  Prim type = Prim::kUint8;
  std::string source;  // IDL file
  std::vector<const Constant*> members;
  bool is_enum = false;
  std::string doc;
};

struct Model {
  std::vector<std::pair<std::string, std::string>> files;  // (name, text), dependency order
  Schema schema;
  std::vector<Group> groups;
  std::vector<const Constant*> singles;
  std::map<const Field*, const Group*> field_enum;    // members typed by an enum group
  std::map<std::string, const Group*> group_of;       // constant name -> group
  std::map<std::string, std::set<std::string>> sees;  // file -> itself and what it includes
};

// The IDL files `text` includes directly.
std::vector<std::string> includes_of(const std::string& text) {
  static const std::regex inc("#include\\s+\"([^\"]+)\"");
  std::vector<std::string> out;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), inc); it != std::sregex_iterator();
       ++it) {
    out.push_back((*it)[1].str());
  }
  return out;
}

std::string local_name(const std::string& qualified_constant) {
  return simple_name(qualified_constant);
}

void make_groups(Model& m) {
  const auto& order = m.schema.constants_in_order();
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i + 1;
    while (j < order.size() && order[j]->source == order[i]->source &&
           order[j]->line == order[j - 1]->line + 1 && order[j]->type == order[i]->type) {
      ++j;
    }
    if (j - i == 1) {
      m.singles.push_back(order[i]);
    } else {
      Group g;
      std::string prefix = local_name(order[i]->name);
      for (std::size_t k = i + 1; k < j; ++k) {
        const std::string n = local_name(order[k]->name);
        std::size_t l = 0;
        while (l < prefix.size() && l < n.size() && prefix[l] == n[l]) ++l;
        prefix.resize(l);
      }
      const auto us = prefix.rfind('_');
      if (us == std::string::npos) {
        throw Error(order[i]->source + ":" + std::to_string(order[i]->line) +
                    ": constants on lines " + std::to_string(order[i]->line) + "-" +
                    std::to_string(order[j - 1]->line) +
                    " share no prefix ending in '_': put a blank line between groups");
      }
      prefix.resize(us + 1);
      g.prefix = prefix;
      g.type = order[i]->type;
      g.source = order[i]->source;
      g.doc = order[i]->doc;
      g.members.assign(order.begin() + static_cast<std::ptrdiff_t>(i),
                       order.begin() + static_cast<std::ptrdiff_t>(j));
      for (const Constant* c : g.members) {
        if (local_name(c->name) == prefix) {
          throw Error(c->source + ":" + std::to_string(c->line) + ": constant " + c->name +
                      " is only its group's prefix");
        }
      }
      m.groups.push_back(std::move(g));
    }
    i = j;
  }
  // Which groups members name as their type.
  std::set<std::string> struct_names;
  for (const auto& s : m.schema.structs()) struct_names.insert(simple_name(s.name));
  for (auto& g : m.groups) {
    const std::regex named("(^|[^A-Z0-9_])" + g.prefix + "\\*( bits)?");
    const Field* first_field = nullptr;
    const Struct* first_struct = nullptr;
    for (const auto& s : m.schema.structs()) {
      for (const auto& f : s.fields) {
        std::smatch hit;
        if (!std::regex_search(f.comment, hit, named) || hit[2].matched) continue;
        if (f.type != g.type || !is_integer(g.type) || !m.sees[s.source].count(g.source)) continue;
        g.is_enum = true;
        if (!first_field) {
          first_field = &f;
          first_struct = &s;
        }
      }
    }
    g.cpp_name = camel(g.prefix);
    if (struct_names.count(g.cpp_name)) {
      // DISTURBANCE_* beside struct Disturbance: named after the member that uses it.
      g.cpp_name = first_field ? simple_name(first_struct->name) + camel(first_field->name)
                               : g.cpp_name + "Constants";
    }
  }
  for (const auto& g : m.groups) {
    for (const Constant* c : g.members) m.group_of[c->name] = &g;
    if (!g.is_enum) continue;
    const std::regex named("(^|[^A-Z0-9_])" + g.prefix + "\\*( bits)?");
    for (const auto& s : m.schema.structs()) {
      for (const auto& f : s.fields) {
        std::smatch hit;
        // A member takes the enum's type only where its file sees the group's (includes it):
        // actuator.idl's ActuatorCommand.mode stays an integer, control.idl includes actuator.idl.
        if (std::regex_search(f.comment, hit, named) && !hit[2].matched && f.type == g.type &&
            is_integer(g.type) && m.sees[s.source].count(g.source)) {
          m.field_enum[&f] = &g;
        }
      }
    }
  }
}

std::string value_text(const Constant& c) {
  if (c.type == Prim::kString) return literal(c.string_value);
  if (c.type == Prim::kFloat || c.type == Prim::kDouble) {
    std::ostringstream s;
    s.precision(17);
    s << c.float_value;
    std::string t = s.str();
    if (t.find_first_of(".eE") == std::string::npos) t += ".0";
    return c.type == Prim::kFloat ? t + "f" : t;
  }
  if (c.type == Prim::kBool) return c.int_value ? "true" : "false";
  return std::to_string(c.int_value);
}

std::string const_type(Prim p) {
  if (p == Prim::kString) return "std::string_view";
  return cpp_prim(p);
}

std::string comment_lines(const std::string& doc, const std::string& indent) {
  if (doc.empty()) return "";
  std::string out;
  std::istringstream in(doc);
  for (std::string line; std::getline(in, line);) out += indent + "// " + line + "\n";
  return out;
}

// ---- plain structs ----

std::string plain_element_type(const Model& m, const Field& f) {
  if (auto it = m.field_enum.find(&f); it != m.field_enum.end()) return it->second->cpp_name;
  if (f.type == Prim::kStruct) return simple_name(f.nested->name);
  if (f.type == Prim::kString) {
    return f.string_bound ? "BoundedString<" + std::to_string(f.string_bound) + ">"
                          : std::string("std::string");
  }
  return cpp_prim(f.type);
}

std::string plain_type(const Model& m, const Field& f) {
  std::string t = plain_element_type(m, f);
  for (auto d = f.dims.rbegin(); d != f.dims.rend(); ++d) {
    t = "std::array<" + t + ", " + std::to_string(*d) + ">";
  }
  return t;
}

std::string data_header(const Model& m, const std::string& file, const std::string& text) {
  std::ostringstream o;
  const std::string stem = fs::path(file).stem().string();
  o << "// Generated from idl/" << file << " by ascento_msggen. Do not edit.\n"
    << "// Plain data of the IDL's structs and constants, for cores (no DDS). The nodes convert\n"
    << "// with ascento/msg/convert.hpp; field names, units and frames are the IDL's.\n"
    << "#pragma once\n\n#include <array>\n#include <cstdint>\n#include <string>\n"
    << "#include <string_view>\n\n#include \"ascento/data/support.hpp\"\n";
  std::set<std::string> deps;
  for (const auto& i : includes_of(text)) deps.insert(fs::path(i).stem().string());
  for (const auto& d : deps) o << "#include \"ascento/data/" << d << ".hpp\"\n";
  o << "\nnamespace ascento::data {\n";
  for (const auto& g : m.groups) {
    if (g.source != file) continue;
    o << "\n" << comment_lines(g.doc, "");
    const std::string t = cpp_prim(g.type);
    if (g.is_enum) {
      o << "enum class " << g.cpp_name << " : " << t << " {\n";
      for (const Constant* c : g.members) {
        o << "  k" << camel(local_name(c->name).substr(g.prefix.size())) << " = " << c->int_value
          << ",";
        if (!c->comment.empty()) o << "  // " << c->comment;
        o << "\n";
      }
      o << "};\n";
      o << "// The lower-case IDL name after " << g.prefix
        << " (\"\" for a value it does not name).\n"
        << "std::string_view to_string(" << g.cpp_name << " value);\n"
        << "// Sets `value` from such a name; false (value untouched) for any other text.\n"
        << "bool from_string(std::string_view name, " << g.cpp_name << "& value);\n"
        << "template <>\nstruct EnumTraits<" << g.cpp_name << "> {\n"
        << "  static constexpr std::string_view kIdlPrefix = " << literal(g.prefix) << ";\n"
        << "  static constexpr std::array<" << g.cpp_name << ", " << g.members.size()
        << "> kValues{";
      for (std::size_t k = 0; k < g.members.size(); ++k) {
        o << (k ? ", " : "") << g.cpp_name << "::k"
          << camel(local_name(g.members[k]->name).substr(g.prefix.size()));
      }
      o << "};\n};\n";
    } else {
      o << "struct " << g.cpp_name << " {\n";
      for (const Constant* c : g.members) {
        o << "  static constexpr " << t << " k"
          << camel(local_name(c->name).substr(g.prefix.size())) << " = " << value_text(*c) << ";";
        if (!c->comment.empty()) o << "  // " << c->comment;
        o << "\n";
      }
      o << "  // The lower-case IDL name after " << g.prefix << " of `value` (\"\" if none).\n"
        << "  static std::string_view name(" << t << " value);\n};\n";
    }
  }
  for (const Constant* c : m.singles) {
    if (c->source != file) continue;
    o << "\n"
      << comment_lines(c->doc, "") << "inline constexpr " << const_type(c->type) << " k"
      << camel(local_name(c->name)) << " = " << value_text(*c) << ";";
    if (!c->comment.empty()) o << "  // " << c->comment;
    o << "\n";
  }
  for (const auto& s : m.schema.structs()) {
    if (s.source != file) continue;
    const std::string n = simple_name(s.name);
    o << "\n" << comment_lines(s.doc, "") << "struct " << n << " {\n";
    for (const auto& f : s.fields) {
      o << "  " << plain_type(m, f) << " " << f.name << "{};";
      if (!f.comment.empty()) o << "  // " << f.comment;
      o << "\n";
    }
    o << "\n  bool operator==(const " << n << "&) const = default;\n};\n";
  }
  for (const auto& s : m.schema.structs()) {
    if (s.source != file) continue;
    const std::string n = simple_name(s.name);
    o << "\ntemplate <>\nstruct MessageTraits<" << n << "> {\n"
      << "  static constexpr std::string_view kIdlName = " << literal(s.name) << ";\n"
      << "  static constexpr std::string_view kIdlFile = " << literal(file) << ";\n"
      << "  static constexpr std::array<FieldInfo, " << s.fields.size() << "> kFields{{\n";
    for (const auto& f : s.fields) {
      o << "      {" << literal(f.name) << ", " << literal(idl_type_text(f)) << ", "
        << literal(f.comment) << "},\n";
    }
    o << "  }};\n  template <class M, class V>\n  static constexpr void for_each(M& m, V& v) {\n";
    for (std::size_t k = 0; k < s.fields.size(); ++k) {
      o << "    v(kFields[" << k << "], m." << s.fields[k].name << ");\n";
    }
    o << "  }\n};\n";
  }
  o << "\n}  // namespace ascento::data\n";
  (void)stem;
  return o.str();
}

std::string names_source(const Model& m) {
  std::ostringstream o;
  o << "// Generated from idl/*.idl by ascento_msggen. Do not edit.\n"
    << "#include \"ascento/data/all.hpp\"\n\nnamespace ascento::data {\n";
  for (const auto& g : m.groups) {
    const std::string t = cpp_prim(g.type);
    if (g.is_enum) {
      o << "\nstd::string_view to_string(" << g.cpp_name << " value) {\n  switch (value) {\n";
      for (const Constant* c : g.members) {
        const std::string suffix = local_name(c->name).substr(g.prefix.size());
        o << "    case " << g.cpp_name << "::k" << camel(suffix) << ":\n      return "
          << literal(lower(suffix)) << ";\n";
      }
      o << "  }\n  return {};\n}\n\nbool from_string(std::string_view name, " << g.cpp_name
        << "& value) {\n";
      for (const Constant* c : g.members) {
        const std::string suffix = local_name(c->name).substr(g.prefix.size());
        o << "  if (name == " << literal(lower(suffix)) << ") {\n    value = " << g.cpp_name
          << "::k" << camel(suffix) << ";\n    return true;\n  }\n";
      }
      o << "  return false;\n}\n";
    } else {
      o << "\nstd::string_view " << g.cpp_name << "::name(" << t << " value) {\n";
      for (const Constant* c : g.members) {
        const std::string suffix = local_name(c->name).substr(g.prefix.size());
        o << "  if (value == k" << camel(suffix) << ") return " << literal(lower(suffix)) << ";\n";
      }
      o << "  return {};\n}\n";
    }
  }
  o << "\n}  // namespace ascento::data\n";
  return o.str();
}

// ---- conversions ----

// Statements copying `in` (plain) to `out` (wire accessor expression) for one field, and back.
void emit_copy(std::ostringstream& o, const Model& m, const Field& f, bool to_wire) {
  const bool is_enum = m.field_enum.count(&f) > 0;
  const std::string wire = "out." + f.name + "()";
  const std::string plain_in = "in." + f.name;
  const std::string wire_in = "in." + f.name + "()";
  const std::string plain_out = "out." + f.name;
  if (f.dims.empty()) {
    if (f.type == Prim::kStruct) {
      o << "  "
        << (to_wire ? "to_wire(" + plain_in + ", " + wire + ")"
                    : "from_wire(" + wire_in + ", " + plain_out + ")")
        << ";\n";
    } else if (f.type == Prim::kString) {
      if (to_wire) {
        o << "  " << wire << " = " << plain_in << (f.string_bound ? ".c_str()" : "") << ";\n";
      } else {
        o << "  " << plain_out << " = std::string_view(" << wire_in
          << (f.string_bound ? ".c_str()" : "") << ");\n";
      }
    } else if (is_enum) {
      const auto* g = m.field_enum.at(&f);
      if (to_wire) {
        o << "  out." << f.name << "(static_cast<" << cpp_prim(f.type) << ">(" << plain_in
          << "));\n";
      } else {
        o << "  " << plain_out << " = static_cast<data::" << g->cpp_name << ">(" << wire_in
          << ");\n";
      }
    } else {
      if (to_wire) {
        o << "  out." << f.name << "(" << plain_in << ");\n";
      } else {
        o << "  " << plain_out << " = " << wire_in << ";\n";
      }
    }
    return;
  }
  // Arrays: element by element (enum and struct elements convert; others are plain copies).
  std::string idx_in = to_wire ? plain_in : wire_in;
  std::string idx_out = to_wire ? wire : plain_out;
  std::string open, close, index;
  for (std::size_t d = 0; d < f.dims.size(); ++d) {
    const std::string v = "i" + std::to_string(d);
    open += std::string(2 * (d + 1), ' ') + "for (std::size_t " + v + " = 0; " + v + " < " +
            std::to_string(f.dims[d]) + "; ++" + v + ") {\n";
    close = std::string(2 * (d + 1), ' ') + "}\n" + close;
    index += "[" + v + "]";
  }
  const std::string ind(2 * (f.dims.size() + 1), ' ');
  std::string body;
  if (f.type == Prim::kStruct) {
    body = ind + (to_wire ? "to_wire(" : "from_wire(") + idx_in + index + ", " + idx_out + index +
           ");\n";
  } else if (is_enum) {
    const auto* g = m.field_enum.at(&f);
    body = ind + idx_out + index + " = static_cast<" +
           (to_wire ? std::string(cpp_prim(f.type)) : "data::" + g->cpp_name) + ">(" + idx_in +
           index + ");\n";
  } else if (f.type == Prim::kString) {
    body = ind + idx_out + index + " = " +
           (to_wire
                ? idx_in + index + (f.string_bound ? ".c_str()" : "")
                : "std::string_view(" + idx_in + index + (f.string_bound ? ".c_str()" : "") + ")") +
           ";\n";
  } else {
    o << "  " << idx_out << " = " << idx_in << ";\n";
    return;
  }
  o << open << body << close;
}

std::string convert_header(const Model& m) {
  std::ostringstream o;
  o << "// Generated from idl/*.idl by ascento_msggen. Do not edit.\n"
    << "// Conversions between the plain structs (ascento::data, what cores use) and the "
       "fastddsgen\n"
    << "// types (ascento::msg, what DDS writes). Every value is kept, unknown constants too.\n"
    << "#pragma once\n\n#include \"ascento/data/all.hpp\"\n";
  for (const auto& [name, text] : m.files) {
    o << "#include \"ascento/msg/" << fs::path(name).stem().string() << ".h\"\n";
  }
  o << "\nnamespace ascento::msg {\n\n"
    << "// The fastddsgen type of a plain struct, and the other way round.\ntemplate <class T>\n"
    << "struct WireOf;\ntemplate <class T>\nstruct DataOf;\n";
  for (const auto& s : m.schema.structs()) {
    const std::string n = simple_name(s.name);
    o << "\nvoid to_wire(const data::" << n << "& in, " << n << "& out);\n"
      << "void from_wire(const " << n << "& in, data::" << n << "& out);\n"
      << "template <>\nstruct WireOf<data::" << n << "> {\n  using type = " << n << ";\n};\n"
      << "template <>\nstruct DataOf<" << n << "> {\n  using type = data::" << n << ";\n};\n";
  }
  o << "\n// By value, for tests and tools.\ntemplate <class T>\ntypename WireOf<T>::type "
       "to_wire(const T& in) {\n  typename WireOf<T>::type out;\n  to_wire(in, out);\n  return "
       "out;\n}\ntemplate <class W>\ntypename DataOf<W>::type from_wire(const W& in) {\n  "
       "typename DataOf<W>::type out;\n  from_wire(in, out);\n  return out;\n}\n"
    << "\n}  // namespace ascento::msg\n";
  return o.str();
}

std::string convert_source(const Model& m) {
  std::ostringstream o;
  o << "// Generated from idl/*.idl by ascento_msggen. Do not edit.\n"
    << "#include \"ascento/msg/convert.hpp\"\n\n#include <cstddef>\n\nnamespace ascento::msg {\n";
  for (const auto& s : m.schema.structs()) {
    const std::string n = simple_name(s.name);
    o << "\nvoid to_wire(const data::" << n << "& in, " << n << "& out) {\n";
    for (const auto& f : s.fields) emit_copy(o, m, f, true);
    o << "}\n\nvoid from_wire(const " << n << "& in, data::" << n << "& out) {\n";
    for (const auto& f : s.fields) emit_copy(o, m, f, false);
    o << "}\n";
  }
  o << "\n}  // namespace ascento::msg\n";
  return o.str();
}

// ---- topics ----

std::string topics_header(const Model& m, const fs::path& manifest_path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(manifest_path.string());
  } catch (const YAML::Exception& e) {
    throw Error(manifest_path.string() + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  const YAML::Node topics = root["manifest"]["topics"];
  if (!topics || !topics.IsSequence()) {
    throw Error(manifest_path.string() + ": manifest.topics: missing or not a list");
  }
  std::ostringstream o, all;
  std::set<std::string> names, constants;
  const YAML::Node m_node = root["manifest"];
  const std::string dds_prefix =
      m_node["dds_prefix"] ? m_node["dds_prefix"].as<std::string>() : std::string("rt/");
  const std::string tm_prefix = m_node["telemetry_prefix"]
                                    ? m_node["telemetry_prefix"].as<std::string>()
                                    : std::string("tm/");
  std::set<std::string> includes;
  std::size_t count = 0;
  for (const auto& t : topics) {
    const auto where = manifest_path.string() + ":" + std::to_string(t.Mark().line + 1);
    if (!t["name"] || !t["type"]) throw Error(where + ": a topic needs `name` and `type`");
    const std::string name = t["name"].as<std::string>();
    const std::string type = t["type"].as<std::string>();
    const Struct* s = m.schema.find(type);
    if (!s) throw Error(where + ": topic " + name + ": type " + type + " is not an IDL struct");
    if (!names.insert(name).second) throw Error(where + ": topic " + name + " listed twice");
    std::string c = "k";
    bool up = true;
    for (char ch : name) {
      if (!std::isalnum(static_cast<unsigned char>(ch))) {
        up = true;
        continue;
      }
      c += up ? static_cast<char>(std::toupper(static_cast<unsigned char>(ch))) : ch;
      up = false;
    }
    if (!constants.insert(c).second) {
      throw Error(where + ": topic " + name + " gives the constant " + c + " of another topic");
    }
    includes.insert(fs::path(s->source).stem().string());
    const bool telemetry = t["telemetry_hz"] && t["telemetry_hz"].as<double>() > 0;
    o << "inline constexpr data::Topic<data::" << simple_name(s->name) << "> " << c << "{"
      << literal(name) << ", " << literal(dds_prefix + name) << ", "
      << literal(telemetry ? tm_prefix + name : std::string()) << "};\n";
    all << "    {" << literal(name) << ", " << literal(s->name) << "},\n";
    ++count;
  }
  std::ostringstream h;
  h << "// Generated from config/topics.yaml by ascento_msggen. Do not edit.\n"
    << "// Every topic of the manifest, with its message type: code names a topic only through\n"
    << "// these (a manifest given at run time may change rates and QoS, not names or types).\n"
    << "#pragma once\n\n#include <array>\n\n";
  for (const auto& i : includes) h << "#include \"ascento/data/" << i << ".hpp\"\n";
  h << "#include \"ascento/data/support.hpp\"\n\nnamespace ascento::topics {\n\n"
    << o.str() << "\n// (name, IDL type) of every topic above, in manifest order.\n"
    << "inline constexpr std::array<data::TopicEntry, " << count << "> kAll{{\n"
    << all.str() << "}};\n\n}  // namespace ascento::topics\n";
  return h.str();
}

// ---- inputs ----

// The files in dependency order (each after the files it includes).
std::vector<std::pair<std::string, std::string>> load_files(const std::vector<fs::path>& paths) {
  std::map<std::string, std::string> texts;
  for (const auto& p : paths) texts[p.filename().string()] = read_file(p);
  std::vector<std::pair<std::string, std::string>> order;
  std::set<std::string> done, visiting;
  std::function<void(const std::string&, const std::string&)> visit = [&](const std::string& n,
                                                                          const std::string& by) {
    if (done.count(n)) return;
    if (!texts.count(n)) throw Error(by + ": includes " + n + ", which is not among the inputs");
    if (!visiting.insert(n).second) throw Error(n + ": includes itself (through " + by + ")");
    for (const auto& i : includes_of(texts.at(n))) visit(i, n);
    done.insert(n);
    order.emplace_back(n, texts.at(n));
  };
  for (const auto& [n, t] : texts) visit(n, n);
  return order;
}

int run(int argc, char** argv) {
  fs::path manifest, data_out, wire_out;
  std::vector<fs::path> idl;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw Error(a + " needs a value");
      return argv[++i];
    };
    if (a == "--manifest") {
      manifest = value();
    } else if (a == "--data-out") {
      data_out = value();
    } else if (a == "--wire-out") {
      wire_out = value();
    } else if (a.size() > 4 && a.substr(a.size() - 4) == ".idl") {
      idl.emplace_back(a);
    } else {
      throw Error("unknown argument '" + a +
                  "' (usage: ascento_msggen --manifest F --data-out D --wire-out D FILE.idl...)");
    }
  }
  if (idl.empty() || manifest.empty() || data_out.empty() || wire_out.empty()) {
    throw Error("usage: ascento_msggen --manifest F --data-out D --wire-out D FILE.idl...");
  }
  Model m;
  m.files = load_files(idl);
  for (const auto& [name, text] : m.files) {  // dependency order: includes are done first
    auto& seen = m.sees[name];
    seen.insert(name);
    for (const auto& i : includes_of(text)) seen.insert(m.sees[i].begin(), m.sees[i].end());
  }
  m.schema = Schema::parse_files(m.files);
  for (const auto& s : m.schema.structs()) {
    if (s.name.rfind("ascento::msg::", 0) != 0 ||
        simple_name(s.name).size() + 14 != s.name.size()) {
      throw Error(s.source + ": struct " + s.name + " is outside module ascento::msg");
    }
  }
  make_groups(m);

  std::map<fs::path, std::string> out;
  std::string all = "// Generated from idl/*.idl by ascento_msggen. Do not edit.\n#pragma once\n\n";
  for (const auto& [name, text] : m.files) {
    const std::string stem = fs::path(name).stem().string();
    out[data_out / "ascento/data" / (stem + ".hpp")] = data_header(m, name, text);
    all += "#include \"ascento/data/" + stem + ".hpp\"\n";
  }
  all +=
      "\n#include <tuple>\n\nnamespace ascento::data {\n// Every struct of the IDL, in file then "
      "declaration order.\nusing AllMessages = std::tuple<";
  bool first = true;
  for (const auto& [name, text] : m.files) {
    for (const auto& s : m.schema.structs()) {
      if (s.source != name) continue;
      all += std::string(first ? "" : ", ") + simple_name(s.name);
      first = false;
    }
  }
  all += ">;\n}  // namespace ascento::data\n";
  out[data_out / "ascento/data/all.hpp"] = all;
  out[data_out / "ascento/data/names.cpp"] = names_source(m);
  out[data_out / "ascento/topics.hpp"] = topics_header(m, manifest);
  out[wire_out / "ascento/msg/convert.hpp"] = convert_header(m);
  out[wire_out / "ascento/msg/convert.cpp"] = convert_source(m);
  for (const auto& [path, text] : out) write_file(path, text);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const Error& e) {
    std::cerr << "ascento_msggen: " << e.what() << "\n";
  } catch (const ascento::idl::IdlError& e) {
    std::cerr << "ascento_msggen: " << e.what() << "\n";
  } catch (const YAML::Exception& e) {
    std::cerr << "ascento_msggen: " << e.what() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "ascento_msggen: " << e.what() << "\n";
  }
  return 1;
}
