// A parser for the subset of OMG IDL 4 the stack's idl/ uses, so tools can decode and encode any
// message from its IDL text alone (`ascento topic echo/pub`, recordings' `omgidl` schemas).
//
// Accepted: `module M { ... };` (nested), `const T NAME = literal;` (integer, float, string or an
// earlier constant), `struct S { ... };` with an optional `@extensibility(FINAL)` (other
// annotations are skipped), members of primitive type (boolean, char, octet, int8..uint64, short,
// long, long long and their unsigned forms, float, double), `string` / `string<N>`, a struct
// defined earlier (by simple or qualified name), each optionally with fixed array dimensions
// (`double x[3]`, `float d[TOF_MAX_SENSORS]`). Preprocessor lines (#include, #ifndef, #define,
// #endif) are ignored: give flattened IDL (ascento::msg::flattened_idl) when a file includes
// others, or every file to parse_files() in dependency order. `//` comments are kept as
// documentation: the one on a member's or constant's line (its unit or constant group), and the
// lines directly above a struct or constant; /* */ comments are skipped.
//
// Not accepted (a clear IdlError): sequences, unions, enums, typedefs, maps, keyed or appendable
// or mutable structs, inheritance.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace ascento::idl {

// "source:line:column: what".
class IdlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Prim {
  kBool,
  kChar,
  kOctet,
  kInt8,
  kUint8,
  kInt16,
  kUint16,
  kInt32,
  kUint32,
  kInt64,
  kUint64,
  kFloat,
  kDouble,
  kString,  // bounded by Field::string_bound (0 = unbounded)
  kStruct,  // Field::nested
};

// Size and CDR alignment of a primitive [bytes]; 0 for kString and kStruct.
std::size_t prim_size(Prim p);
const char* prim_name(Prim p);

struct Struct;

struct Field {
  std::string name;
  Prim type = Prim::kInt32;
  const Struct* nested = nullptr;       // for kStruct
  std::uint32_t string_bound = 0;       // for kString: max characters, 0 = unbounded
  std::vector<std::uint32_t> dims;      // fixed array dimensions, outermost first; empty = scalar
  std::string comment;                  // the `//` comment on the member's line, trimmed
  std::uint64_t element_count() const;  // product of dims (1 for a scalar)
};

struct Struct {
  std::string name;  // qualified: "ascento::msg::Imu"
  std::vector<Field> fields;
  std::string source;  // file (source name) that defines it
  std::string doc;     // `//` lines directly above the struct (or its annotations), joined by \n
};

struct Constant {
  std::string name;  // qualified
  Prim type = Prim::kInt64;
  std::int64_t int_value = 0;  // integer and boolean constants
  double float_value = 0;      // float constants (also set for integers)
  std::string string_value;    // string constants
  std::string source;          // file (source name) that defines it
  int line = 0;                // line of its `const` in that file
  std::string comment;         // the `//` comment on its line
  std::string doc;             // `//` lines directly above it
};

// Every struct and constant of one IDL text. Movable, not copyable (fields point at structs).
class Schema {
 public:
  // Throws IdlError "source:line:col: what" on anything outside the subset, an undefined type or
  // constant, a duplicate definition, or a non-positive array dimension.
  static Schema parse(std::string_view text, std::string_view source_name);
  // Several files into one schema, in the order given (a file may use what an earlier one
  // defines; `#include` lines are ignored). Each pair: (source name, text). Throws as parse().
  static Schema parse_files(const std::vector<std::pair<std::string, std::string>>& files);

  Schema() = default;
  Schema(Schema&&) = default;
  Schema& operator=(Schema&&) = default;
  Schema(const Schema&) = delete;
  Schema& operator=(const Schema&) = delete;

  // By qualified name ("ascento::msg::Imu"); also accepts the ROS 2 DDS form
  // ("ascento::msg::dds_::Imu_"). nullptr if absent.
  const Struct* find(std::string_view name) const;
  // As find(); throws std::out_of_range naming the type.
  const Struct& at(std::string_view name) const;
  const std::deque<Struct>& structs() const { return structs_; }
  const std::map<std::string, Constant>& constants() const { return constants_; }
  // Every constant in declaration order (file order, then line).
  const std::vector<const Constant*>& constants_in_order() const { return constant_order_; }

 private:
  std::deque<Struct> structs_;  // deque: references stay valid as structs are added
  std::map<std::string, const Struct*> by_name_;
  std::map<std::string, Constant> constants_;
  std::vector<const Constant*> constant_order_;  // map nodes stay put as constants are added
  friend class Parser;
};

// Largest CDR body (after the 4-byte encapsulation header) a sample of `s` can take [bytes],
// counting alignment padding from a body offset of 0 and every string at its bound (unbounded
// strings count 0 characters: callers add a margin).
std::size_t max_cdr_size(const Struct& s);

}  // namespace ascento::idl
