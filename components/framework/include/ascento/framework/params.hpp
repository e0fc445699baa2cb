// Parameters: YAML files (yaml-cpp) read into structs with defaults and validation, before any
// thread starts. An error names the file, the line, the key and why:
//   config/robot.yaml:12: robot.mass_kg: must be > 0 (got -1)
// Single values can be overridden from the command line (`-p robot.mass_kg=10.4`).
//
// This library has no DDS dependency: cores and tools use it too.
#pragma once

#include <yaml-cpp/yaml.h>

#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace ascento::params {

// A configuration error. what() is "<file>:<line>: <key>: <reason>".
class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string location, std::string key, std::string reason);
  const std::string& location() const { return location_; }
  const std::string& key() const { return key_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string location_, key_, reason_;
};

// A check of a value: nullopt if fine, else the reason it is not.
template <class T>
using Check = std::function<std::optional<std::string>(const T&)>;

Check<double> positive();                      // > 0
Check<double> non_negative();                  // >= 0
Check<double> in_range(double lo, double hi);  // lo <= x <= hi
Check<int> int_in_range(int lo, int hi);

// A view of one YAML mapping, with the path and file it came from. Reading a key marks it as
// known; `reject_unknown_keys()` then names any key that was never read (a typo in a file must
// not silently leave a default in place).
class Node {
 public:
  Node(YAML::Node node, std::string path, std::shared_ptr<const std::string> file,
       std::shared_ptr<const std::set<std::string>> overridden);

  bool has(std::string_view key) const;
  std::vector<std::string> keys() const;

  // The value of `key`, or `default_value` if the key is absent. Throws ConfigError if the value
  // has the wrong type or fails `check`.
  template <class T>
  T get(std::string_view key, T default_value, const Check<T>& check = {}) const {
    if (!has(key)) {
      mark_read(key);
      return default_value;
    }
    return require<T>(key, check);
  }

  // The value of `key`; a missing key is a ConfigError.
  template <class T>
  T require(std::string_view key, const Check<T>& check = {}) const {
    const YAML::Node v = value_of(key);
    T out{};
    try {
      out = v.as<T>();
    } catch (const YAML::Exception&) {
      fail_at(v, key, std::string("expected ") + type_name<T>() + ", got '" + scalar_text(v) + "'");
    }
    if (check) {
      if (auto why = check(out)) fail_at(v, key, *why);
    }
    return out;
  }

  // A fixed-size sequence of N values, each passing `check`.
  template <class T, std::size_t N>
  std::array<T, N> require_array(std::string_view key, const Check<T>& check = {}) const {
    const YAML::Node v = value_of(key);
    if (!v.IsSequence() || v.size() != N) {
      fail_at(v, key, "expected a sequence of " + std::to_string(N) + " values");
    }
    std::array<T, N> out{};
    for (std::size_t i = 0; i < N; ++i) out[i] = element<T>(v, key, i, check);
    return out;
  }

  // A sequence of any length (at least `min_size`), each value passing `check`.
  template <class T>
  std::vector<T> require_vector(std::string_view key, std::size_t min_size = 0,
                                const Check<T>& check = {}) const {
    const YAML::Node v = value_of(key);
    if (!v.IsSequence() || v.size() < min_size) {
      fail_at(v, key, "expected a sequence of at least " + std::to_string(min_size) + " values");
    }
    std::vector<T> out;
    for (std::size_t i = 0; i < v.size(); ++i) out.push_back(element<T>(v, key, i, check));
    return out;
  }

  // A nested mapping. `require_child` fails if it is absent; `child` gives an empty mapping then.
  Node require_child(std::string_view key) const;
  Node child(std::string_view key) const;
  // The elements of a sequence of mappings.
  std::vector<Node> require_children(std::string_view key) const;

  // Throws ConfigError naming this mapping's first key that no getter has read.
  void reject_unknown_keys() const;

  // Throws ConfigError for `key` of this mapping (location of the key if present, else of the
  // mapping). For cross-field checks after reading.
  [[noreturn]] void fail(std::string_view key, const std::string& reason) const;

  const std::string& path() const { return path_; }
  const std::string& file() const { return *file_; }
  const YAML::Node& yaml() const { return node_; }
  // "file:line" of this mapping.
  std::string location() const;

 private:
  YAML::Node value_of(std::string_view key) const;
  void mark_read(std::string_view key) const;
  std::string key_path(std::string_view key) const;
  std::string location_of(const YAML::Node& n, std::string_view key) const;
  [[noreturn]] void fail_at(const YAML::Node& n, std::string_view key,
                            const std::string& reason) const;
  static std::string scalar_text(const YAML::Node& n);

  template <class T>
  T element(const YAML::Node& seq, std::string_view key, std::size_t i,
            const Check<T>& check) const {
    const std::string k = std::string(key) + "[" + std::to_string(i) + "]";
    T out{};
    try {
      out = seq[i].as<T>();
    } catch (const YAML::Exception&) {
      fail_at(seq[i], k,
              std::string("expected ") + type_name<T>() + ", got '" + scalar_text(seq[i]) + "'");
    }
    if (check) {
      if (auto why = check(out)) fail_at(seq[i], k, *why);
    }
    return out;
  }

  template <class T>
  static const char* type_name() {
    if constexpr (std::is_same_v<T, bool>)
      return "a boolean";
    else if constexpr (std::is_integral_v<T>)
      return "an integer";
    else if constexpr (std::is_floating_point_v<T>)
      return "a number";
    else if constexpr (std::is_same_v<T, std::string>)
      return "a string";
    else
      return "a value";
  }

  YAML::Node node_;
  std::string path_;
  std::shared_ptr<const std::string> file_;
  std::shared_ptr<const std::set<std::string>> overridden_;
  std::shared_ptr<std::set<std::string>> read_;
};

// Parameter files merged into one tree: each file contributes top-level sections (a section in
// two files is an error), then `key.sub=value` overrides are applied.
class Tree {
 public:
  // Throws ConfigError for a missing or malformed file, a duplicate section, or a bad override.
  static Tree load(const std::vector<std::string>& files,
                   const std::vector<std::string>& overrides = {});
  // From YAML text (tests, embedded defaults); `name` stands in for the file name in errors.
  static Tree from_string(const std::string& yaml_text, const std::string& name,
                          const std::vector<std::string>& overrides = {});

  bool has_section(std::string_view name) const;
  // A top-level section; a missing section is a ConfigError naming the files searched.
  Node section(std::string_view name) const;
  // A section, or an empty mapping if no file has it (all defaults apply).
  Node optional_section(std::string_view name) const;
  const std::vector<std::string>& files() const { return files_; }
  // Overrides ("section.key") whose section no section()/optional_section() call has asked for:
  // after every reader ran, these are typos (e.g. -p pnig.count=5).
  std::vector<std::string> unread_overridden_sections() const;

 private:
  void add(const YAML::Node& doc, const std::string& file);
  void apply_override(const std::string& text);

  struct Section {
    YAML::Node node;
    std::shared_ptr<const std::string> file;
  };
  std::vector<std::pair<std::string, Section>> sections_;
  std::vector<std::string> files_;
  std::shared_ptr<std::set<std::string>> overridden_ = std::make_shared<std::set<std::string>>();
  std::shared_ptr<std::set<std::string, std::less<>>> read_sections_ =
      std::make_shared<std::set<std::string, std::less<>>>();
};

}  // namespace ascento::params
