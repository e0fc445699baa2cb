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
#include <tuple>
#include <type_traits>
#include <utility>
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

// A check and the range it admits as a reader sees it ("[0, 1]", "> 0"): the parameter tables
// show the text. Passes wherever a Check does.
template <class T>
struct Rule : Check<T> {
  Rule() = default;
  Rule(Check<T> check, std::string range) : Check<T>(std::move(check)), text(std::move(range)) {}
  std::string text;
};

// A bound of a range: a number, or a value known only when the file is read (a robot limit, a
// key read before) named as the table shows it. `ref` keeps a pointer: the value must outlive
// the load.
class Bound {
 public:
  Bound(double value) : value_(value) {}  // NOLINT(google-explicit-constructor): a plain number
  Bound(const double& value, std::string name) : ref_(&value), name_(std::move(name)) {}
  double value() const { return ref_ ? *ref_ : value_; }
  std::string text() const;       // the table's: the number or the name
  std::string described() const;  // an error's: the number, or the name and its value

 private:
  double value_ = 0;
  const double* ref_ = nullptr;
  std::string name_;
};
inline Bound ref(const double& value, std::string name) { return {value, std::move(name)}; }

Rule<double> positive();                    // > 0
Rule<double> non_negative();                // >= 0
Rule<double> in_range(Bound lo, Bound hi);  // lo <= x <= hi
Rule<double> up_to(Bound hi);               // 0 < x <= hi
Rule<int> int_in_range(int lo, int hi);

// A view of one YAML mapping, with the path and file it came from. Reading a key marks it as
// known; `reject_unknown_keys()` then names any key that was never read (a typo in a file must
// not silently leave a default in place).
class Node {
 public:
  Node(const YAML::Node& node, std::string path, std::shared_ptr<const std::string> file,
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

// ---- Declared parameters ----
//
// A config struct is declared once, next to it, by a `describe` function found by argument-
// dependent lookup: key, member, rule, unit and one line of meaning per field.
//
//   struct NoiseParams { double gyro_rad_s = 0.005; };
//   inline auto describe(params::Tag<NoiseParams>) {
//     return params::fields(params::field("gyro_rad_s", &NoiseParams::gyro_rad_s,
//                                         params::in_range(1e-6, 1), "rad/s", "gyro noise"));
//   }
//
// From it `load(node, out)` reads every key (the type from the member, the default from `out`,
// which starts as the struct's initialisers), refuses unknown keys, and `markdown_table<T>()`
// renders `| key | type | default | range | unit | meaning |`. Items:
//   field(key, member, [rule,] unit, meaning)   a value: number, integer, bool, string, or a
//                                               std::array or fixed Eigen vector of them (each
//                                               element checked)
//   field(key, at(array_member, i), ...)        one element of a std::array member
//   choice(key, member, {{"name", value}...}, meaning)  a name in the file, a value in the struct
//   group(key, items...)                        a nested mapping of the same struct's members
//   section(key, member [, items...])           a nested struct (its own describe, or `items`)
//   section(key, at(array_member, i))           one element of an array of structs
//   list(key, vector_member)                    a sequence of mappings, one struct each
// `.required()` on a field, group, section or list makes the key mandatory (table default:
// "required"); `.if_present(flag)` on a section reads it only if the file has it and sets the
// bool member `flag` of the section's struct then.
// describe may take `const T& self` (ranges bounded by a key read before it: `ref(self.x, "x")`)
// and context arguments passed on from `load(node, out, ctx...)` (e.g. the robot's limits).
// A struct with `std::optional<params::Invalid> validate() const` is checked after its keys are
// read; the key is relative to the struct's mapping ("contact.enter").
template <class T>
struct Tag {};

struct Invalid {
  std::string key;  // dotted path below the struct's own mapping
  std::string reason;
};

// "file:line: <node path>.<key>: reason" for a dotted `key` below `node`.
[[noreturn]] void fail_path(const Node& node, std::string_view key, const std::string& reason);

namespace detail {

template <class M>
struct Traits {
  using Elem = M;
  static constexpr std::size_t kSize = 0;
};
template <class E, std::size_t N>
struct Traits<std::array<E, N>> {
  using Elem = E;
  static constexpr std::size_t kSize = N;
};
// A fixed-size vector type of another library (Eigen::Vector3d: Scalar, SizeAtCompileTime).
template <class M>
requires requires {
  typename M::Scalar;
  M::SizeAtCompileTime;
}
struct Traits<M> {
  using Elem = typename M::Scalar;
  static constexpr std::size_t kSize = static_cast<std::size_t>(M::SizeAtCompileTime);
};

template <class M, class E, std::size_t N>
void assign(M& out, const std::array<E, N>& a) {
  if constexpr (std::is_same_v<M, std::array<E, N>>) {
    out = a;
  } else {
    for (std::size_t i = 0; i < N; ++i) out[i] = a[i];
  }
}

std::string number_text(double x);
template <class V>
std::string text_of(const V& v) {
  if constexpr (std::is_same_v<V, bool>) {
    return v ? "true" : "false";
  } else if constexpr (std::is_integral_v<V>) {
    return std::to_string(v);
  } else if constexpr (std::is_floating_point_v<V>) {
    return number_text(v);
  } else if constexpr (std::is_same_v<V, std::string>) {
    return "`" + v + "`";
  } else {
    std::string out = "[";
    for (std::size_t i = 0; i < Traits<V>::kSize; ++i) out += (i ? ", " : "") + text_of(v[i]);
    return out + "]";
  }
}

template <class M>
std::string type_of() {
  using E = typename Traits<M>::Elem;
  std::string t = std::is_same_v<E, bool>       ? "bool"
                  : std::is_integral_v<E>       ? "integer"
                  : std::is_floating_point_v<E> ? "number"
                                                : "string";
  if constexpr (Traits<M>::kSize > 0) t += "[" + std::to_string(Traits<M>::kSize) + "]";
  return t;
}

}  // namespace detail

// One row of a parameter table.
struct Row {
  std::string key, type, default_value, range, unit, meaning;
};

// `.required()` of every item: a copy with the key (or mapping) mandatory.
template <class Item>
struct Requirable {
  bool mandatory = false;
  Item required() const {
    Item item = static_cast<const Item&>(*this);
    item.mandatory = true;
    return item;
  }
};

// How an item reaches its value inside the owning struct: a member, or one element of an array
// member.
template <class Owner, class M>
struct MemberAt {
  M Owner::*member;
  M& operator()(Owner& o) const { return o.*member; }
  const M& operator()(const Owner& o) const { return o.*member; }
};
template <class Owner, class E, std::size_t N>
struct ElementAt {
  std::array<E, N> Owner::*member;
  std::size_t index;
  E& operator()(Owner& o) const { return (o.*member)[index]; }
  const E& operator()(const Owner& o) const { return (o.*member)[index]; }
};
template <class Owner, class E, std::size_t N>
ElementAt<Owner, E, N> at(std::array<E, N> Owner::*member, std::size_t index) {
  return {member, index};
}

template <class Owner, class M, class Get>
struct Field : Requirable<Field<Owner, M, Get>> {
  using OwnerType = Owner;
  std::string_view key;
  Get get;
  Rule<typename detail::Traits<M>::Elem> rule;
  std::string_view unit, meaning;
  template <class... Ctx>
  void load(const Node& n, Owner& o, const Ctx&...) const {
    using E = typename detail::Traits<M>::Elem;
    constexpr std::size_t kN = detail::Traits<M>::kSize;
    if constexpr (kN > 0) {
      if (this->mandatory || n.has(key)) {
        detail::assign(get(o), n.require_array<E, kN>(key, rule));
      } else {
        (void)n.get<E>(key, E{});  // absent: marks the key as known
      }
    } else if (this->mandatory) {
      get(o) = n.require<M>(key, rule);
    } else {
      get(o) = n.get<M>(key, get(o), rule);
    }
  }
  template <class... Ctx>
  void rows(std::vector<Row>& out, const std::string& prefix, const Owner& d, const Ctx&...) const {
    out.push_back({prefix + std::string(key), detail::type_of<M>(),
                   this->mandatory ? "required" : detail::text_of(get(d)), rule.text,
                   std::string(unit), std::string(meaning)});
  }
};

template <class Owner, class M>
auto field(std::string_view key, M Owner::*member, Rule<typename detail::Traits<M>::Elem> rule,
           std::string_view unit, std::string_view meaning) {
  return Field<Owner, M, MemberAt<Owner, M>>{{}, key, {member}, std::move(rule), unit, meaning};
}
template <class Owner, class M>
auto field(std::string_view key, M Owner::*member, std::string_view unit,
           std::string_view meaning) {
  return Field<Owner, M, MemberAt<Owner, M>>{{}, key, {member}, {}, unit, meaning};
}
template <class Owner, class E, std::size_t N>
auto field(std::string_view key, ElementAt<Owner, E, N> element, Rule<E> rule,
           std::string_view unit, std::string_view meaning) {
  return Field<Owner, E, ElementAt<Owner, E, N>>{{}, key, element, std::move(rule), unit, meaning};
}
template <class Owner, class E, std::size_t N>
auto field(std::string_view key, ElementAt<Owner, E, N> element, std::string_view unit,
           std::string_view meaning) {
  return Field<Owner, E, ElementAt<Owner, E, N>>{{}, key, element, {}, unit, meaning};
}

// A value chosen by name: "must be a, b or c (got 'x')" for any other name.
template <class Owner, class M, std::size_t N>
struct Choice {
  using OwnerType = Owner;
  std::string_view key;
  M Owner::*member;
  std::array<std::pair<std::string_view, M>, N> options;
  std::string_view meaning;

  std::string names(const char* last_separator) const {
    std::string out;
    for (std::size_t i = 0; i < N; ++i) {
      out += (i == 0 ? "" : i + 1 == N ? last_separator : ", ") + std::string(options[i].first);
    }
    return out;
  }
  std::string name_of(const M& v) const {
    for (const auto& [name, value] : options) {
      if (value == v) return std::string(name);
    }
    return {};
  }
  template <class... Ctx>
  void load(const Node& n, Owner& o, const Ctx&...) const {
    const Check<std::string> known = [this](const std::string& s) -> std::optional<std::string> {
      for (const auto& opt : options) {
        if (opt.first == s) return std::nullopt;
      }
      return "must be " + names(" or ") + " (got '" + s + "')";
    };
    const std::string name = n.get<std::string>(key, name_of(o.*member), known);
    for (const auto& [opt, value] : options) {
      if (opt == name) o.*member = value;
    }
  }
  template <class... Ctx>
  void rows(std::vector<Row>& out, const std::string& prefix, const Owner& d, const Ctx&...) const {
    out.push_back({prefix + std::string(key), "string", detail::text_of(name_of(d.*member)),
                   names(", "), "", std::string(meaning)});
  }
};
template <class Owner, class M, std::size_t N>
auto choice(std::string_view key, M Owner::*member,
            const std::pair<std::string_view, M> (&options)[N], std::string_view meaning) {
  Choice<Owner, M, N> c{key, member, {}, meaning};
  for (std::size_t i = 0; i < N; ++i) c.options[i] = options[i];
  return c;
}

template <class... Items>
auto fields(Items... items) {
  return std::tuple<Items...>(std::move(items)...);
}

template <class T, class... Ctx>
auto declaration(const T& self, const Ctx&... ctx) {
  if constexpr (requires { describe(Tag<T>{}, self, ctx...); }) {
    return describe(Tag<T>{}, self, ctx...);
  } else if constexpr (requires { describe(Tag<T>{}, ctx...); }) {
    return describe(Tag<T>{}, ctx...);
  } else if constexpr (requires { describe(Tag<T>{}, self); }) {
    return describe(Tag<T>{}, self);
  } else {
    return describe(Tag<T>{});
  }
}

// Reads `items` of `out` from `n`, refuses keys no item read, then runs out.validate().
template <class T, class Items, class... Ctx>
void load_items(const Node& n, T& out, const Items& items, const Ctx&... ctx) {
  std::apply([&](const auto&... item) { (item.load(n, out, ctx...), ...); }, items);
  n.reject_unknown_keys();
  if constexpr (requires { out.validate(); }) {
    if (const std::optional<Invalid> bad = out.validate()) fail_path(n, bad->key, bad->reason);
  }
}

// Reads `out` (its current values are the defaults) from the mapping `n` as its describe
// declares. Throws ConfigError "file:line: key: reason".
template <class T, class... Ctx>
void load(const Node& n, T& out, const Ctx&... ctx) {
  load_items(n, out, declaration(out, ctx...), ctx...);
}
template <class T, class... Ctx>
T load(const Node& n, const Ctx&... ctx) {
  T out{};
  load(n, out, ctx...);
  return out;
}

template <class T, class Items, class... Ctx>
void rows_of(std::vector<Row>& out, const std::string& prefix, const T& d, const Items& items,
             const Ctx&... ctx) {
  std::apply([&](const auto&... item) { (item.rows(out, prefix, d, ctx...), ...); }, items);
}

// A nested mapping of the owner's own members.
template <class Owner, class... Items>
struct Group : Requirable<Group<Owner, Items...>> {
  using OwnerType = Owner;
  std::string_view key;
  std::tuple<Items...> items;

  template <class... Ctx>
  void load(const Node& n, Owner& o, const Ctx&... ctx) const {
    const Node g = this->mandatory ? n.require_child(key) : n.child(key);
    std::apply([&](const auto&... item) { (item.load(g, o, ctx...), ...); }, items);
    g.reject_unknown_keys();
  }
  template <class... Ctx>
  void rows(std::vector<Row>& out, const std::string& prefix, const Owner& d,
            const Ctx&... ctx) const {
    rows_of(out, prefix + std::string(key) + ".", d, items, ctx...);
  }
};
template <class First, class... Items>
auto group(std::string_view key, First first, Items... items) {
  using Owner = typename std::remove_cvref_t<decltype(first)>::OwnerType;
  return Group<Owner, First, Items...>{{}, key, {std::move(first), std::move(items)...}};
}

// A nested struct: read with its own declaration, or with `items` given here.
template <class Owner, class Sub, class Get, class Items = void>
struct Section : Requirable<Section<Owner, Sub, Get, Items>> {
  using OwnerType = Owner;
  std::string_view key;
  Get get;
  bool Sub::*present_flag = nullptr;
  std::conditional_t<std::is_void_v<Items>, std::tuple<>, Items> items{};

  Section if_present(bool Sub::*flag) const {
    Section s = *this;
    s.present_flag = flag;
    return s;
  }
  template <class... Ctx>
  auto declared(const Sub& self, const Ctx&... ctx) const {
    if constexpr (std::is_void_v<Items>) {
      return declaration(self, ctx...);
    } else {
      return items;
    }
  }
  template <class... Ctx>
  void load(const Node& n, Owner& o, const Ctx&... ctx) const {
    if (present_flag && !n.has(key)) return;
    const Node s = this->mandatory || present_flag ? n.require_child(key) : n.child(key);
    Sub& sub = get(o);
    if (present_flag) sub.*present_flag = true;
    load_items(s, sub, declared(sub, ctx...), ctx...);
  }
  template <class... Ctx>
  void rows(std::vector<Row>& out, const std::string& prefix, const Owner& d,
            const Ctx&... ctx) const {
    const Sub& sub = get(d);
    rows_of(out, prefix + std::string(key) + ".", sub, declared(sub, ctx...), ctx...);
  }
};
template <class Owner, class Sub>
auto section(std::string_view key, Sub Owner::*member) {
  return Section<Owner, Sub, MemberAt<Owner, Sub>>{{}, key, {member}};
}
template <class Owner, class Sub, std::size_t N>
auto section(std::string_view key, ElementAt<Owner, Sub, N> element) {
  return Section<Owner, Sub, ElementAt<Owner, Sub, N>>{{}, key, element};
}
template <class Owner, class Sub, std::size_t N, class... Items>
auto section(std::string_view key, ElementAt<Owner, Sub, N> element, std::tuple<Items...> items) {
  return Section<Owner, Sub, ElementAt<Owner, Sub, N>, std::tuple<Items...>>{
      {}, key, element, nullptr, std::move(items)};
}
template <class Owner, class Sub, class... Items>
auto section(std::string_view key, Sub Owner::*member, std::tuple<Items...> items) {
  return Section<Owner, Sub, MemberAt<Owner, Sub>, std::tuple<Items...>>{
      {}, key, {member}, nullptr, std::move(items)};
}

// A sequence of mappings, each read into a default `Sub` with Sub's declaration. Absent (unless
// required): the member keeps its default.
template <class Owner, class Sub>
struct List : Requirable<List<Owner, Sub>> {
  using OwnerType = Owner;
  std::string_view key;
  std::vector<Sub> Owner::*member;

  template <class... Ctx>
  void load(const Node& n, Owner& o, const Ctx&... ctx) const {
    if (!this->mandatory && !n.has(key)) return;
    std::vector<Sub> out;
    for (const Node& e : n.require_children(key)) {
      Sub sub{};
      load_items(e, sub, declaration(sub, ctx...), ctx...);
      out.push_back(std::move(sub));
    }
    o.*member = std::move(out);
  }
  template <class... Ctx>
  void rows(std::vector<Row>& out, const std::string& prefix, const Owner&,
            const Ctx&... ctx) const {
    const Sub d{};
    rows_of(out, prefix + std::string(key) + "[].", d, declaration(d, ctx...), ctx...);
  }
};
template <class Owner, class Sub>
auto list(std::string_view key, std::vector<Sub> Owner::*member) {
  return List<Owner, Sub>{{}, key, member};
}

// The parameter table of T (defaults: T's initialisers), one row per key, nested keys dotted.
template <class T, class... Ctx>
std::vector<Row> table_rows(const Ctx&... ctx) {
  const T d{};
  std::vector<Row> out;
  rows_of(out, "", d, declaration(d, ctx...), ctx...);
  return out;
}
std::string markdown_table(const std::vector<Row>& rows);
template <class T, class... Ctx>
std::string markdown_table(const Ctx&... ctx) {
  return markdown_table(table_rows<T>(ctx...));
}

}  // namespace ascento::params
