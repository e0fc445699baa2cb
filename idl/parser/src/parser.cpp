#include "ascento/idl/parser.hpp"

#include <cctype>
#include <charconv>
#include <cstdlib>
#include <iterator>

namespace ascento::idl {

// Size and CDR alignment of each primitive [bytes], indexed by Prim (kBool = 0).
constexpr std::size_t kPrimSizes[] = {1, 1, 1, 1, 1, 2, 2, 4, 4, 8, 8, 4, 8, 0, 0};
static_assert(std::size(kPrimSizes) == static_cast<std::size_t>(Prim::kStruct) + 1);

std::size_t prim_size(Prim p) {
  const auto i = static_cast<std::size_t>(p);
  return i < std::size(kPrimSizes) ? kPrimSizes[i] : 0;
}

// The IDL spelling of each primitive, indexed by Prim (kBool = 0).
constexpr const char* kPrimNames[] = {"boolean", "char",   "octet",  "int8",   "uint8",
                                      "int16",   "uint16", "int32",  "uint32", "int64",
                                      "uint64",  "float",  "double", "string", "struct"};
static_assert(std::size(kPrimNames) == static_cast<std::size_t>(Prim::kStruct) + 1);

const char* prim_name(Prim p) {
  const auto i = static_cast<std::size_t>(p);
  return i < std::size(kPrimNames) ? kPrimNames[i] : "?";
}

std::uint64_t Field::element_count() const {
  std::uint64_t n = 1;
  for (auto d : dims) n *= d;
  return n;
}

namespace {

struct Token {
  enum Kind { kIdent, kNumber, kString, kPunct, kEnd } kind = kEnd;
  std::string text;
  int line = 1, col = 1;
  std::string leading;   // `//` lines directly above this token's line
  std::string trailing;  // the `//` comment after this token on its line
};

std::string trimmed(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return std::string(s.substr(b, e - b));
}

// Splits the text into identifiers, numbers, string literals and punctuation; drops whitespace,
// preprocessor lines and /* */ comments, and keeps `//` comments on the tokens they document.
std::vector<Token> tokenize(std::string_view s, std::string_view source) {
  std::vector<Token> out;
  int line = 1, col = 1;
  std::size_t i = 0;
  bool line_start = true;
  std::string pending;   // comment lines waiting for the next token
  int pending_line = 0;  // line of the last of them
  auto advance = [&](std::size_t n) {
    for (std::size_t k = 0; k < n && i < s.size(); ++k, ++i) {
      if (s[i] == '\n') {
        ++line;
        col = 1;
        line_start = true;
      } else {
        ++col;
      }
    }
  };
  while (i < s.size()) {
    const char c = s[i];
    if (c == '\n' || std::isspace(static_cast<unsigned char>(c))) {
      const bool nl = c == '\n';
      advance(1);
      if (!nl && line_start) continue;
      continue;
    }
    if (c == '#' && line_start) {
      while (i < s.size() && s[i] != '\n') advance(1);
      continue;
    }
    const bool first_on_line = line_start;
    line_start = false;
    if (c == '/' && i + 1 < s.size() && s[i + 1] == '/') {
      const std::size_t from = i + 2;
      while (i < s.size() && s[i] != '\n') advance(1);
      const std::string text = trimmed(s.substr(from, i - from));
      if (!first_on_line && !out.empty() && out.back().line == line) {
        out.back().trailing = text;
      } else {
        // A blank line between comment lines starts a new block.
        if (!pending.empty() && pending_line != line - 1) pending.clear();
        pending += (pending.empty() ? "" : "\n") + text;
        pending_line = line;
      }
      continue;
    }
    if (c == '/' && i + 1 < s.size() && s[i + 1] == '*') {
      const int l0 = line, c0 = col;
      advance(2);
      while (i + 1 < s.size() && !(s[i] == '*' && s[i + 1] == '/')) advance(1);
      if (i + 1 >= s.size()) {
        throw IdlError(std::string(source) + ":" + std::to_string(l0) + ":" + std::to_string(c0) +
                       ": unterminated comment");
      }
      advance(2);
      continue;
    }
    Token t;
    t.line = line;
    t.col = col;
    if (!pending.empty() && pending_line == line - 1) t.leading = std::move(pending);
    pending.clear();
    const std::size_t start = i;
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      while (i < s.size() && (std::isalnum(static_cast<unsigned char>(s[i])) || s[i] == '_'))
        advance(1);
      t.kind = Token::kIdent;
    } else if (std::isdigit(static_cast<unsigned char>(c)) ||
               (c == '.' && i + 1 < s.size() &&
                std::isdigit(static_cast<unsigned char>(s[i + 1])))) {
      while (i < s.size() &&
             (std::isalnum(static_cast<unsigned char>(s[i])) || s[i] == '.' ||
              ((s[i] == '+' || s[i] == '-') && (s[i - 1] == 'e' || s[i - 1] == 'E')))) {
        advance(1);
      }
      t.kind = Token::kNumber;
    } else if (c == '"') {
      advance(1);
      while (i < s.size() && s[i] != '"' && s[i] != '\n') advance(1);
      if (i >= s.size() || s[i] != '"') {
        throw IdlError(std::string(source) + ":" + std::to_string(t.line) + ":" +
                       std::to_string(t.col) + ": unterminated string literal");
      }
      advance(1);
      t.kind = Token::kString;
      t.text = std::string(s.substr(start + 1, i - start - 2));
      out.push_back(std::move(t));
      continue;
    } else if (c == ':' && i + 1 < s.size() && s[i + 1] == ':') {
      advance(2);
      t.kind = Token::kPunct;
    } else {
      advance(1);
      t.kind = Token::kPunct;
    }
    t.text = std::string(s.substr(start, i - start));
    out.push_back(std::move(t));
  }
  Token end;
  end.line = line;
  end.col = col;
  out.push_back(end);
  return out;
}

}  // namespace

class Parser {
 public:
  Parser(std::string_view text, std::string_view source, Schema base = {})
      : source_(source), tokens_(tokenize(text, source)), schema_(std::move(base)) {}

  Schema run() {
    definitions(/*top=*/true);
    return std::move(schema_);
  }

 private:
  [[noreturn]] void fail(const Token& t, const std::string& what) const {
    throw IdlError(source_ + ":" + std::to_string(t.line) + ":" + std::to_string(t.col) + ": " +
                   what);
  }
  const Token& peek(std::size_t ahead = 0) const {
    return tokens_[std::min(pos_ + ahead, tokens_.size() - 1)];
  }
  const Token& take() {
    const Token& t = peek();
    if (pos_ < tokens_.size() - 1) ++pos_;
    return t;
  }
  bool is(const char* text) const { return peek().kind != Token::kEnd && peek().text == text; }
  void expect(const char* text) {
    if (!is(text)) {
      fail(peek(), std::string("expected '") + text + "', got " + describe(peek()));
    }
    take();
  }
  static std::string describe(const Token& t) {
    return t.kind == Token::kEnd ? "end of input" : "'" + t.text + "'";
  }
  std::string ident() {
    if (peek().kind != Token::kIdent) fail(peek(), "expected a name, got " + describe(peek()));
    return take().text;
  }
  std::string prefix() const {
    std::string p;
    for (const auto& m : modules_) p += m + "::";
    return p;
  }

  void definitions(bool top) {
    while (true) {
      if (peek().kind == Token::kEnd) {
        if (!top) fail(peek(), "missing '}' closing module '" + modules_.back() + "'");
        return;
      }
      if (is("}")) {
        if (top) fail(peek(), "unexpected '}'");
        return;
      }
      const std::string doc = peek().leading;
      annotations();
      if (is("module")) {
        take();
        modules_.push_back(ident());
        expect("{");
        definitions(false);
        expect("}");
        expect(";");
        modules_.pop_back();
      } else if (is("const")) {
        constant(doc);
      } else if (is("struct")) {
        structure(doc);
      } else if (is(";")) {
        take();
      } else {
        fail(peek(), "unsupported IDL construct " + describe(peek()) +
                         " (supported: module, const, struct)");
      }
    }
  }

  // Skips annotations; only @extensibility(FINAL) is meaningful here, and others are rejected
  // where they change the wire format.
  void annotations() {
    while (is("@")) {
      const Token& at = take();
      const std::string name = ident();
      std::string arg;
      if (is("(")) {
        take();
        while (!is(")")) {
          if (peek().kind == Token::kEnd) fail(at, "unterminated annotation");
          arg += take().text;
        }
        take();
      }
      if (name == "extensibility" && arg != "FINAL") {
        fail(at, "@extensibility(" + arg + ") is not supported (only FINAL)");
      }
      if (name == "mutable" || name == "appendable" || name == "key") {
        fail(at, "@" + name + " is not supported");
      }
    }
  }

  // A type specification: primitive, string, or struct name. Sets field.type/nested/bound.
  void type_spec(Field& f) {
    const Token& t = peek();
    std::string w = ident();
    auto set = [&](Prim p) { f.type = p; };
    if (w == "unsigned") {
      std::string w2 = ident();
      if (w2 == "short") return set(Prim::kUint16);
      if (w2 == "long") {
        if (is("long")) {
          take();
          return set(Prim::kUint64);
        }
        return set(Prim::kUint32);
      }
      fail(t, "unknown type 'unsigned " + w2 + "'");
    }
    if (w == "long") {
      if (is("long")) {
        take();
        return set(Prim::kInt64);
      }
      if (is("double")) fail(t, "long double is not supported");
      return set(Prim::kInt32);
    }
    static const std::map<std::string, Prim> kPrims = {
        {"boolean", Prim::kBool},  {"char", Prim::kChar},     {"octet", Prim::kOctet},
        {"int8", Prim::kInt8},     {"uint8", Prim::kUint8},   {"int16", Prim::kInt16},
        {"uint16", Prim::kUint16}, {"int32", Prim::kInt32},   {"uint32", Prim::kUint32},
        {"int64", Prim::kInt64},   {"uint64", Prim::kUint64}, {"short", Prim::kInt16},
        {"float", Prim::kFloat},   {"double", Prim::kDouble}};
    if (auto it = kPrims.find(w); it != kPrims.end()) return set(it->second);
    if (w == "string") {
      f.type = Prim::kString;
      if (is("<")) {
        take();
        f.string_bound = static_cast<std::uint32_t>(positive_integer("string bound"));
        expect(">");
      }
      return;
    }
    if (w == "sequence" || w == "map" || w == "wstring" || w == "wchar" || w == "any") {
      fail(t, "type '" + w + "' is not supported");
    }
    // A struct by (possibly qualified) name.
    std::string name = w;
    while (is("::")) {
      take();
      name += "::" + ident();
    }
    const Struct* s = resolve_struct(name);
    if (!s) fail(t, "unknown type '" + name + "' (structs must be defined before use)");
    f.type = Prim::kStruct;
    f.nested = s;
  }

  const Struct* resolve_struct(const std::string& name) const {
    // Innermost scope first, as IDL name lookup does.
    for (std::size_t depth = modules_.size() + 1; depth-- > 0;) {
      std::string q;
      for (std::size_t i = 0; i < depth; ++i) q += modules_[i] + "::";
      q += name;
      if (auto it = schema_.by_name_.find(q); it != schema_.by_name_.end()) return it->second;
    }
    return nullptr;
  }
  const Constant* resolve_constant(const std::string& name) const {
    for (std::size_t depth = modules_.size() + 1; depth-- > 0;) {
      std::string q;
      for (std::size_t i = 0; i < depth; ++i) q += modules_[i] + "::";
      q += name;
      if (auto it = schema_.constants_.find(q); it != schema_.constants_.end()) return &it->second;
    }
    return nullptr;
  }

  // An integer literal or integer constant, > 0.
  std::int64_t positive_integer(const char* what) {
    const Token& t = peek();
    std::int64_t v = 0;
    if (t.kind == Token::kNumber) {
      take();
      char* end = nullptr;
      v = std::strtoll(t.text.c_str(), &end, 0);
      if (*end != '\0') fail(t, std::string(what) + ": '" + t.text + "' is not an integer");
    } else if (t.kind == Token::kIdent) {
      std::string name = ident();
      while (is("::")) {
        take();
        name += "::" + ident();
      }
      const Constant* c = resolve_constant(name);
      if (!c || c->type == Prim::kString || c->type == Prim::kFloat || c->type == Prim::kDouble) {
        fail(t, std::string(what) + ": '" + name + "' is not an integer constant");
      }
      v = c->int_value;
    } else {
      fail(t, std::string(what) + ": expected an integer, got " + describe(t));
    }
    if (v <= 0) fail(t, std::string(what) + " must be positive (got " + std::to_string(v) + ")");
    return v;
  }

  void constant(const std::string& doc) {
    const int line = take().line;  // const
    Field type;
    const Token& tt = peek();
    type_spec(type);
    if (type.type == Prim::kStruct) fail(tt, "a constant must have a primitive or string type");
    Constant c;
    const Token& nt = peek();
    c.name = prefix() + ident();
    c.type = type.type;
    c.source = source_;
    c.line = line;
    c.doc = doc;
    expect("=");
    bool negative = false;
    if (is("-")) {
      take();
      negative = true;
    }
    const Token& v = take();
    if (v.kind == Token::kString) {
      if (c.type != Prim::kString) fail(v, "string literal for a non-string constant");
      c.string_value = v.text;
    } else if (v.kind == Token::kNumber) {
      const bool is_float_type = c.type == Prim::kFloat || c.type == Prim::kDouble;
      const bool looks_float = v.text.find_first_of(".eE") != std::string::npos &&
                               v.text.rfind("0x", 0) != 0 && v.text.rfind("0X", 0) != 0;
      char* end = nullptr;
      if (is_float_type || looks_float) {
        c.float_value = std::strtod(v.text.c_str(), &end);
        c.int_value = static_cast<std::int64_t>(c.float_value);
      } else {
        c.int_value = std::strtoll(v.text.c_str(), &end, 0);
        c.float_value = static_cast<double>(c.int_value);
      }
      if (*end != '\0') fail(v, "bad number '" + v.text + "'");
      if (negative) {
        c.int_value = -c.int_value;
        c.float_value = -c.float_value;
      }
    } else if (v.kind == Token::kIdent && (v.text == "TRUE" || v.text == "FALSE")) {
      c.int_value = v.text == "TRUE";
      c.float_value = static_cast<double>(c.int_value);
    } else if (v.kind == Token::kIdent) {
      const Constant* other = resolve_constant(v.text);
      if (!other) fail(v, "unknown constant '" + v.text + "'");
      c.int_value = negative ? -other->int_value : other->int_value;
      c.float_value = negative ? -other->float_value : other->float_value;
      c.string_value = other->string_value;
    } else {
      fail(v, "expected a literal, got " + describe(v));
    }
    c.comment = peek().trailing;
    expect(";");
    if (schema_.constants_.count(c.name)) fail(nt, "constant '" + c.name + "' defined twice");
    const auto it = schema_.constants_.emplace(c.name, std::move(c)).first;
    schema_.constant_order_.push_back(&it->second);
  }

  void structure(const std::string& doc) {
    take();  // struct
    const Token& nt = peek();
    Struct s;
    s.name = prefix() + ident();
    s.source = source_;
    s.doc = doc;
    if (is(":")) fail(peek(), "struct inheritance is not supported");
    if (is(";")) fail(peek(), "forward declarations are not supported");
    if (schema_.by_name_.count(s.name)) fail(nt, "struct '" + s.name + "' defined twice");
    expect("{");
    while (!is("}")) {
      if (peek().kind == Token::kEnd) fail(nt, "missing '}' closing struct '" + s.name + "'");
      annotations();
      Field proto;
      type_spec(proto);
      const std::size_t first = s.fields.size();
      // One or more declarators: `double a[3], b;`
      while (true) {
        const Token& ft = peek();
        Field f = proto;
        f.name = ident();
        while (is("[")) {
          take();
          f.dims.push_back(static_cast<std::uint32_t>(positive_integer("array dimension")));
          expect("]");
        }
        for (const auto& other : s.fields) {
          if (other.name == f.name) fail(ft, "member '" + f.name + "' declared twice in " + s.name);
        }
        s.fields.push_back(std::move(f));
        if (is(",")) {
          take();
          continue;
        }
        break;
      }
      // The comment on the declaration's line documents every declarator of it.
      for (std::size_t k = first; k < s.fields.size(); ++k) s.fields[k].comment = peek().trailing;
      expect(";");
    }
    take();  // }
    expect(";");
    if (s.fields.empty()) fail(nt, "struct '" + s.name + "' has no members");
    schema_.structs_.push_back(std::move(s));
    schema_.by_name_[schema_.structs_.back().name] = &schema_.structs_.back();
  }

  std::string source_;
  std::vector<Token> tokens_;
  std::size_t pos_ = 0;
  std::vector<std::string> modules_;
  Schema schema_;
};

Schema Schema::parse(std::string_view text, std::string_view source_name) {
  return Parser(text, source_name).run();
}

Schema Schema::parse_files(const std::vector<std::pair<std::string, std::string>>& files) {
  Schema schema;
  for (const auto& [name, text] : files) schema = Parser(text, name, std::move(schema)).run();
  return schema;
}

const Struct* Schema::find(std::string_view name) const {
  if (auto it = by_name_.find(std::string(name)); it != by_name_.end()) return it->second;
  // ROS 2 DDS form: a::b::dds_::Name_ -> a::b::Name
  const std::string n(name);
  const auto pos = n.rfind("::dds_::");
  if (pos != std::string::npos && !n.empty() && n.back() == '_') {
    const std::string plain = n.substr(0, pos) + "::" + n.substr(pos + 8, n.size() - pos - 9);
    if (auto it = by_name_.find(plain); it != by_name_.end()) return it->second;
  }
  return nullptr;
}

const Struct& Schema::at(std::string_view name) const {
  if (const Struct* s = find(name)) return *s;
  std::string known;
  for (const auto& s : structs_) known += (known.empty() ? "" : ", ") + s.name;
  throw std::out_of_range("IDL type '" + std::string(name) + "' is not defined (defined: " + known +
                          ")");
}

namespace {
std::size_t align_to(std::size_t offset, std::size_t a) { return (offset + a - 1) / a * a; }

std::size_t max_size_at(const Struct& s, std::size_t offset) {
  for (const auto& f : s.fields) {
    const std::uint64_t n = f.element_count();
    for (std::uint64_t k = 0; k < n; ++k) {
      if (f.type == Prim::kStruct) {
        offset = max_size_at(*f.nested, offset);
      } else if (f.type == Prim::kString) {
        offset = align_to(offset, 4) + 4 + f.string_bound + 1;
      } else {
        const std::size_t sz = prim_size(f.type);
        offset = align_to(offset, sz) + sz;
      }
    }
  }
  return offset;
}
}  // namespace

std::size_t max_cdr_size(const Struct& s) { return max_size_at(s, 0); }

}  // namespace ascento::idl
