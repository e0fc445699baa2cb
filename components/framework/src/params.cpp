#include "ascento/framework/params.hpp"

#include <cmath>
#include <sstream>

namespace ascento::params {

ConfigError::ConfigError(std::string location, std::string key, std::string reason)
    : std::runtime_error(location + ": " + key + ": " + reason),
      location_(std::move(location)),
      key_(std::move(key)),
      reason_(std::move(reason)) {}

namespace {
std::string fmt(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

// A finite x passing `ok`, else "must be <what> (got x)"; `what` is also the table's range.
Rule<double> rule(const std::string& what, bool (*ok)(double)) {
  return {[what, ok](const double& x) -> std::optional<std::string> {
            if (std::isfinite(x) && ok(x)) return std::nullopt;
            return "must be " + what + " (got " + fmt(x) + ")";
          },
          what};
}
}  // namespace

std::string Bound::text() const { return ref_ ? name_ : fmt(value_); }
std::string Bound::described() const {
  return ref_ ? name_ + " (" + fmt(*ref_) + ")" : fmt(value_);
}

Rule<double> positive() {
  return rule("> 0", [](double x) { return x > 0; });
}
Rule<double> non_negative() {
  return rule(">= 0", [](double x) { return x >= 0; });
}
Rule<double> in_range(Bound lo, Bound hi) {
  std::string range = "[" + lo.text() + ", " + hi.text() + "]";
  return {[lo = std::move(lo), hi = std::move(hi)](const double& x) -> std::optional<std::string> {
            if (std::isfinite(x) && x >= lo.value() && x <= hi.value()) return std::nullopt;
            return "must be in [" + lo.described() + ", " + hi.described() + "] (got " + fmt(x) +
                   ")";
          },
          std::move(range)};
}
Rule<double> up_to(Bound hi) {
  std::string range = "(0, " + hi.text() + "]";
  return {[hi = std::move(hi)](const double& x) -> std::optional<std::string> {
            if (std::isfinite(x) && x > 0 && x <= hi.value()) return std::nullopt;
            return "must be > 0 and <= " + hi.described() + " (got " + fmt(x) + ")";
          },
          std::move(range)};
}
Rule<int> int_in_range(int lo, int hi) {
  return {[lo, hi](const int& x) -> std::optional<std::string> {
            if (x >= lo && x <= hi) return std::nullopt;
            return "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "] (got " +
                   std::to_string(x) + ")";
          },
          "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]"};
}

namespace detail {
std::string number_text(double x) { return fmt(x); }
}  // namespace detail

void fail_path(const Node& node, std::string_view key, const std::string& reason) {
  const auto dot = key.find('.');
  if (dot == std::string_view::npos) node.fail(key, reason);
  fail_path(node.child(key.substr(0, dot)), key.substr(dot + 1), reason);
}

std::string markdown_table(const std::vector<Row>& rows) {
  std::string out = "| key | type | default | range | unit | meaning |\n";
  out += "| --- | --- | --- | --- | --- | --- |\n";
  for (const Row& r : rows) {
    out += "| `" + r.key + "` | " + r.type + " | " + r.default_value + " | " + r.range + " | " +
           r.unit + " | " + r.meaning + " |\n";
  }
  return out;
}

Node::Node(const YAML::Node& node, std::string path, std::shared_ptr<const std::string> file,
           std::shared_ptr<const std::set<std::string>> overridden)
    : node_(node),
      path_(std::move(path)),
      file_(std::move(file)),
      overridden_(std::move(overridden)),
      read_(std::make_shared<std::set<std::string>>()) {}

bool Node::has(std::string_view key) const {
  if (!node_.IsMap()) return false;
  return static_cast<bool>(node_[std::string(key)]);
}

namespace {
// A mapping's key as text; YAML also allows a mapping or a list as a key (`? a: b`), which no
// parameter is: refused at its line.
std::string key_text(const YAML::Node& key, const std::string& file, const std::string& path) {
  if (!key.IsScalar()) {
    throw ConfigError(file + ":" + std::to_string(key.Mark().line + 1),
                      path.empty() ? "<key>" : path,
                      "a key must be a plain name, not a mapping or a list");
  }
  return key.Scalar();
}
}  // namespace

std::vector<std::string> Node::keys() const {
  std::vector<std::string> out;
  if (!node_.IsMap()) return out;
  for (const auto& kv : node_) out.push_back(key_text(kv.first, *file_, path_));
  return out;
}

std::string Node::key_path(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

std::string Node::location_of(const YAML::Node& n, std::string_view key) const {
  const std::string full = key_path(key);
  for (const auto& o : *overridden_) {
    if (full == o || full.rfind(o + ".", 0) == 0 || full.rfind(o + "[", 0) == 0) {
      return "command line (-p " + o + ")";
    }
  }
  // A key that is absent (or a value built in code) has no mark: the mapping's line stands in.
  const YAML::Mark m = n.IsDefined() && n.Mark().line >= 0 ? n.Mark() : node_.Mark();
  if (m.line < 0) return *file_;
  return *file_ + ":" + std::to_string(m.line + 1);
}

std::string Node::location() const {
  const YAML::Mark m = node_.Mark();
  if (m.line < 0) return *file_;
  return *file_ + ":" + std::to_string(m.line + 1);
}

void Node::fail_at(const YAML::Node& n, std::string_view key, const std::string& reason) const {
  throw ConfigError(location_of(n, key), key_path(key), reason);
}

void Node::fail(std::string_view key, const std::string& reason) const {
  YAML::Node n;
  if (has(key)) n = node_[std::string(key)];
  fail_at(n, key, reason);
}

std::string Node::scalar_text(const YAML::Node& n) {
  if (n.IsScalar()) return n.Scalar();
  if (n.IsSequence()) return "<sequence>";
  if (n.IsMap()) return "<mapping>";
  return "<null>";
}

void Node::mark_read(std::string_view key) const { read_->emplace(key); }

YAML::Node Node::value_of(std::string_view key) const {
  mark_read(key);
  if (!has(key)) fail_at(YAML::Node(), key, "missing (required)");
  return node_[std::string(key)];
}

Node Node::require_child(std::string_view key) const {
  const YAML::Node v = value_of(key);
  if (!v.IsMap()) fail_at(v, key, "expected a mapping");
  return Node(v, key_path(key), file_, overridden_);
}

Node Node::child(std::string_view key) const {
  mark_read(key);
  if (!has(key)) return Node(YAML::Node(YAML::NodeType::Map), key_path(key), file_, overridden_);
  return require_child(key);
}

std::vector<Node> Node::require_children(std::string_view key) const {
  const YAML::Node v = value_of(key);
  if (!v.IsSequence()) fail_at(v, key, "expected a sequence of mappings");
  std::vector<Node> out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string k = std::string(key) + "[" + std::to_string(i) + "]";
    if (!v[i].IsMap()) fail_at(v[i], k, "expected a mapping");
    out.emplace_back(v[i], key_path(k), file_, overridden_);
  }
  return out;
}

void Node::reject_unknown_keys() const {
  if (!node_.IsMap()) return;
  for (const auto& kv : node_) {
    const std::string k = key_text(kv.first, *file_, path_);
    if (!read_->count(k)) {
      throw ConfigError(location_of(kv.first, k), key_path(k), "unknown key (misspelt?)");
    }
  }
}

// ---- Tree ----

void Tree::add(const YAML::Node& doc, const std::string& file) {
  auto name = std::make_shared<const std::string>(file);
  if (!doc || doc.IsNull()) return;  // an empty file contributes nothing
  if (!doc.IsMap()) {
    throw ConfigError(file + ":" + std::to_string(doc.Mark().line + 1), "<top level>",
                      "expected a mapping of sections");
  }
  for (const auto& kv : doc) {
    const std::string key = key_text(kv.first, file, "");
    for (const auto& [k, s] : sections_) {
      if (k == key) {
        throw ConfigError(file + ":" + std::to_string(kv.first.Mark().line + 1), key,
                          "section also defined in " + *s.file);
      }
    }
    sections_.emplace_back(key, Section{kv.second, name});
  }
}

namespace {
// The document `load` returns; a syntax error in it is "name:line: <syntax>: message".
template <class Load>
YAML::Node parse(const std::string& name, Load load) {
  try {
    return load();
  } catch (const YAML::ParserException& e) {
    throw ConfigError(name + ":" + std::to_string(e.mark.line + 1), "<syntax>", e.msg);
  }
}
}  // namespace

Tree Tree::load(const std::vector<std::string>& files, const std::vector<std::string>& overrides) {
  Tree t;
  for (const auto& f : files) {
    t.add(parse(f,
                [&] {
                  try {
                    return YAML::LoadFile(f);
                  } catch (const YAML::BadFile&) {
                    throw ConfigError(f, "<file>", "cannot be read");
                  }
                }),
          f);
    t.files_.push_back(f);
  }
  for (const auto& o : overrides) t.apply_override(o);
  return t;
}

Tree Tree::from_string(const std::string& yaml_text, const std::string& name,
                       const std::vector<std::string>& overrides) {
  Tree t;
  t.add(parse(name, [&] { return YAML::Load(yaml_text); }), name);
  t.files_.push_back(name);
  for (const auto& o : overrides) t.apply_override(o);
  return t;
}

void Tree::apply_override(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ConfigError("command line", text, "an override is key.sub=value");
  }
  const std::string path = text.substr(0, eq);
  const std::string value = text.substr(eq + 1);
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const auto dot = path.find('.', start);
    parts.push_back(path.substr(start, dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  if (parts.size() < 2) {
    throw ConfigError("command line", path, "an override names a section and a key (section.key)");
  }
  Section* section = nullptr;
  for (auto& [k, s] : sections_) {
    if (k == parts[0]) section = &s;
  }
  if (!section) {
    // A section no file has: the node's defaults apply with this value. A section nobody reads
    // is reported by unread_overridden_sections().
    sections_.emplace_back(parts[0], Section{YAML::Node(YAML::NodeType::Map),
                                             std::make_shared<const std::string>("command line")});
    section = &sections_.back().second;
  }
  YAML::Node value_node;
  try {
    value_node = YAML::Load(value);
  } catch (const YAML::ParserException& e) {
    throw ConfigError("command line", path, "value is not valid YAML: " + e.msg);
  }
  // Walk to the parent mapping; create nothing that does not exist, so a misspelt path fails here.
  // yaml-cpp: `node = other` assigns the value into the referenced node; reset() rebinds.
  YAML::Node cur;
  cur.reset(section->node);
  for (std::size_t i = 1; i + 1 < parts.size(); ++i) {
    if (!cur.IsMap() || !cur[parts[i]]) {
      throw ConfigError("command line", path, "no key '" + parts[i] + "' to override");
    }
    const YAML::Node next = cur[parts[i]];
    cur.reset(next);
  }
  if (!cur.IsMap()) {
    throw ConfigError("command line", path,
                      "'" + path.substr(0, path.rfind('.')) + "' is not a mapping");
  }
  // A new leaf is allowed (a default the file leaves out); a misspelt one is then caught by the
  // reader's reject_unknown_keys().
  cur[parts.back()] = value_node;
  overridden_->insert(path);
}

bool Tree::has_section(std::string_view name) const {
  for (const auto& [k, s] : sections_) {
    if (k == name) return true;
  }
  return false;
}

std::vector<std::string> Tree::unread_overridden_sections() const {
  std::vector<std::string> out;
  for (const auto& o : *overridden_) {
    const std::string sec = o.substr(0, o.find('.'));
    if (!read_sections_->count(sec)) out.push_back(o);
  }
  return out;
}

Node Tree::section(std::string_view name) const {
  read_sections_->emplace(name);
  for (const auto& [k, s] : sections_) {
    if (k == name) return Node(s.node, k, s.file, overridden_);
  }
  std::string searched;
  for (const auto& f : files_) searched += (searched.empty() ? "" : ", ") + f;
  throw ConfigError(searched.empty() ? "<no parameter files>" : searched, std::string(name),
                    "section missing");
}

Node Tree::optional_section(std::string_view name) const {
  read_sections_->emplace(name);
  if (has_section(name)) return section(name);
  return Node(YAML::Node(YAML::NodeType::Map), std::string(name),
              std::make_shared<const std::string>("<defaults>"), overridden_);
}

}  // namespace ascento::params
